// Regressions of issue 14: crafted files that crashed, hung, blew up memory or were accepted as
// data. Each must now fail fast with one rasor::Error naming the file; the writers must report
// a failure instead of success.
#include <algorithm>
#include <sys/stat.h>
#include <unistd.h>

#include <QElapsedTimer>
#include <QtTest>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "common/testdata.h"
#include "core/common/atomic_file.h"
#include "core/common/build_info.h"
#include "core/common/error.h"
#include "core/common/json.h"
#include "core/experiments/definition.h"
#include "core/io/scan.h"
#include "core/io/scan_check.h"
#include "core/recognition/model.h"
#include "core/params/schema.h"
#include "core/segmentation/segmenter.h"
#include "core/selection/selector.h"
#include "core/synth/virtual_kinect.h"

namespace fs = std::filesystem;
using namespace rasor;
using nlohmann::json;

namespace {

std::string path(const std::string& name) { return test::outputPath(QString::fromStdString("hardening_" + name)); }

std::string write(const std::string& name, const std::string& bytes) {
  const std::string p = path(name);
  fs::remove(p);
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

std::string pcdHeader(const std::string& fields, const std::string& size, const std::string& type, const std::string& count,
                      long long w, long long h, const std::string& points, const std::string& data) {
  return "VERSION 0.7\nFIELDS " + fields + "\nSIZE " + size + "\nTYPE " + type + "\nCOUNT " + count + "\nWIDTH " +
         std::to_string(w) + "\nHEIGHT " + std::to_string(h) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + points + "\nDATA " + data + "\n";
}

std::string asciiRows(int n, const std::string& row) {
  std::string s;
  for (int i = 0; i < n; ++i) s += row + "\n";
  return s;
}

/// Runs `f`, which must throw a rasor::Error whose one-line message names `file` and contains
/// `mentions`, within `max_ms`.
template <typename F>
void expectError(F&& f, const std::string& file, const std::string& mentions, int max_ms = 2000) {
  QElapsedTimer t;
  t.start();
  try {
    f();
  } catch (const Error& e) {
    const std::string msg = e.what();
    QVERIFY2(msg.find(fs::path(file).filename().string()) != std::string::npos, msg.c_str());
    QVERIFY2(msg.find(mentions) != std::string::npos, msg.c_str());
    QVERIFY2(msg.find('\n') == std::string::npos, msg.c_str());
    // Instrumented builds (make sanitize) run several times slower: they scale the bound.
    const double scale = std::max(1.0, qEnvironmentVariable("RASOR_TEST_TIME_SCALE").toDouble());
    QVERIFY2(t.elapsed() < max_ms * scale, qPrintable(QString("took %1 ms: %2").arg(t.elapsed()).arg(msg.c_str())));
    return;
  }
  QFAIL(("accepted: " + file).c_str());
}

}  // namespace

class TestHardening : public QObject {
  Q_OBJECT
 private slots:
  /// A key or value quoted from a file may hold control characters: the message stays one line.
  void errorsAreOneLine() {
    const FormatError e("a.json", "crop_x_mi\nn", std::string("unknown key\r\t\x01 here"));
    const std::string msg = e.what();
    QCOMPARE(msg, std::string("a.json: crop_x_mi\\nn: unknown key\\r\\t\\x01 here"));
    // The fuzz input that found it: a parameter key with an escaped newline.
    try {
      (void)loadParameterSetFile(rasor::sourceDir() + "/tests/fuzz/corpus/params/key-with-newline.json");
      QFAIL("the file with a broken key was accepted");
    } catch (const Error& err) {
      const std::string m = err.what();
      QVERIFY2(m.find('\n') == std::string::npos && m.find("key-with-newline.json") != std::string::npos, m.c_str());
    }
  }

  void pcdHeaderArithmetic() {
    const std::string body = asciiRows(4, "0 0 1 4278190080");
    auto p = write("count.pcd", pcdHeader("x y z rgba", "4 4 4 4", "F F F U", "1 1 1 4611686018427387904", 4, 1, "4", "ascii") + body);
    expectError([&] { loadScan(p); }, p, "COUNT");
    p = write("negpoints.pcd", pcdHeader("x y z rgba", "4 4 4 4", "F F F U", "1 1 1 1", 4, 1, "-5", "ascii") + body);
    expectError([&] { loadScan(p); }, p, "POINTS");
    p = write("whoverflow.pcd", pcdHeader("x y z rgba", "4 4 4 4", "F F F U", "1 1 1 1", 4294967296LL, 4294967296LL, "0", "binary"));
    expectError([&] { loadScan(p); }, p, "overflows");
    p = write("toomany.pcd", pcdHeader("x y z", "4 4 4", "F F F", "1 1 1", 100000000, 1, "100000000", "binary"));
    expectError([&] { loadScan(p); }, p, "points, more than");
  }

  void compressedBlockCannotLie() {
    // 239 bytes claiming 357,913,941 points of 12 bytes (took 18 s and 4.3 GB): refused at once
    // by the points ceiling; below the ceiling, by what the compressed block can expand to.
    for (const long long n : {357913941LL, 40000000LL}) {
      std::string h = pcdHeader("x y z", "4 4 4", "F F F", "1 1 1", n, 1, std::to_string(n), "binary_compressed");
      std::uint32_t sz[2] = {static_cast<std::uint32_t>(239 - h.size() - 8), static_cast<std::uint32_t>(n * 12)};
      std::string bytes = h + std::string(reinterpret_cast<const char*>(sz), 8);
      bytes.resize(239, '\x1f');
      const auto p = write("cmp239_" + std::to_string(n) + ".pcd", bytes);
      expectError([&] { loadScan(p); }, p, n > 50000000 ? "points, more than" : "cannot hold", 500);
    }
  }

  void fieldTypesChecked() {
    const std::string body = asciiRows(4, "0 0 1 4278190080");
    auto p = write("typex.pcd", pcdHeader("x y z rgba", "4 4 4 4", "X F F U", "1 1 1 1", 4, 1, "4", "ascii") + body);
    expectError([&] { loadScan(p); }, p, "unknown type");
    p = write("intx.pcd", pcdHeader("x y z rgba", "4 4 4 4", "I F F U", "1 1 1 1", 4, 1, "4", "ascii") + body);
    expectError([&] { loadScan(p); }, p, "float32");
    p = write("size2f.pcd", pcdHeader("x y z rgba", "2 4 4 4", "F F F U", "1 1 1 1", 4, 1, "4", "ascii") + body);
    expectError([&] { loadScan(p); }, p, "size 2");
  }

  void asciiValuesChecked() {
    auto p = write("nonnum.pcd", pcdHeader("x y z rgba", "4 4 4 4", "F F F U", "1 1 1 1", 4, 1, "4", "ascii") +
                                     asciiRows(3, "0 0 1 4278190080") + "a b c d\n");
    expectError([&] { loadScan(p); }, p, "row 4");
    p = write("neglabel.pcd", pcdHeader("x y z label", "4 4 4 4", "F F F U", "1 1 1 1", 4, 1, "4", "ascii") +
                                  asciiRows(3, "0 0 1 5") + "0 0 1 -5\n");
    expectError([&] { loadScan(p); }, p, "non-negative");
    p = write("neglabeli.pcd", pcdHeader("x y z label", "4 4 4 4", "F F F I", "1 1 1 1", 4, 1, "4", "ascii") +
                                   asciiRows(3, "0 0 1 5") + "0 0 1 -5\n");
    expectError([&] { loadScan(p); }, p, "-5");
    // The same rows with valid values load.
    p = write("fine.pcd", pcdHeader("x y z label", "4 4 4 4", "F F F U", "1 1 1 1", 4, 1, "4", "ascii") + asciiRows(3, "0.1 0.2 1 5") + "nan nan nan 0\n");
    QCOMPARE(loadScan(p).gt_labels.size(), std::size_t(4));
  }

  void plyNeedsFloatXyz() {
    auto p = write("onlyx.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nend_header\n1\n2\n");
    expectError([&] { loadScan(p); }, p, "x, y and z");
    p = write("doublex.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty double x\nproperty float y\nproperty float z\nend_header\n1 2 3\n");
    expectError([&] { loadScan(p); }, p, "float");
    p = write("hugeply.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 4611686018427387904\nproperty float x\n"
                             "property float y\nproperty float z\nend_header\n");
    expectError([&] { loadScan(p); }, p, "element vertex");
  }

  void onlyRegularFiles() {
    const std::string fifo = path("fifo.pcd");
    fs::remove(fifo);
    QCOMPARE(::mkfifo(fifo.c_str(), 0600), 0);
    expectError([&] { loadScan(fifo); }, fifo, "FIFO", 500);  // did block forever
    const std::string a = path("loop_a.pcd"), b = path("loop_b.pcd");
    fs::remove(a);
    fs::remove(b);
    fs::create_symlink(b, a);
    fs::create_symlink(a, b);
    expectError([&] { loadScan(a); }, a, "symbolic link loop");
    expectError([&] { checkScanFile(a); }, a, "symbolic link loop");
  }

  void jsonNumbersOutOfRange() {
    const auto p = write("p1e400.json", R"({"algorithm": "euclidean", "params": {"cluster_tolerance": 1e400}})");
    expectError([&] { loadParameterSetFile(p); }, p, "invalid JSON");
    const auto d = write("sweepname.json", R"({"name": 7, "algorithm": "euclidean", "scenes": ["x.pcd"]})");
    expectError([&] { loadExperimentDefinition(d); }, d, "name");
    const auto u = write("sweepalg.json", R"({"algorithm": "nope", "scenes": ["x.pcd"]})");
    expectError([&] { loadExperimentDefinition(u); }, u, "unknown algorithm 'nope'");
  }

  void selectorDimensionsChecked() {
    const int nf = static_cast<int>(SceneFeatures::names().size());
    auto selector = [&](const json& classifier) {
      return json{{"format", "rasor-selector"},
                  {"version", 1},
                  {"score", "overlap_f"},
                  {"features", SceneFeatures::names()},
                  {"candidates", json::array({{{"algorithm", "euclidean"}, {"name", "a"}, {"params", json::object()}},
                                              {{"algorithm", "euclidean"}, {"name", "b"}, {"params", json::object()}}})},
                  {"classifier", classifier}};
    };
    const json knn = {{"kind", "knn"},
                      {"k", 1},
                      {"standardize", {{"mean", std::vector<double>(nf, 0.0)}, {"sigma", std::vector<double>(nf, 1.0)}}},
                      {"rows", {std::vector<double>(nf, 0.0), std::vector<double>(nf, 1.0)}},
                      {"profiles", {{1.0, 0.5}, {0.2, 0.9}}},
                      {"fallback", 0}};
    const auto good = write("sel_good.json", selector(knn).dump());
    SceneFeatures f;
    f.values.assign(nf, 0.1);
    QCOMPARE(AlgorithmSelector::load(good).choose(f).name(), std::string("a"));

    json bad = knn;
    bad["rows"] = {{0.0, 1.0}, {1.0, 0.0}};
    auto p = write("sel_rows.json", selector(bad).dump());
    expectError([&] { AlgorithmSelector::load(p); }, p, "classifier.rows[0]");
    bad = knn;
    bad["standardize"]["sigma"] = {1.0, 1.0};
    p = write("sel_sigma.json", selector(bad).dump());
    expectError([&] { AlgorithmSelector::load(p); }, p, "sigma");
    for (const json& k : {json(0), json(-3), json(1e9), json(2.5)}) {
      bad = knn;
      bad["k"] = k;
      p = write("sel_k.json", selector(bad).dump());
      expectError([&] { AlgorithmSelector::load(p); }, p, "classifier.k");
    }
    p = write("sel_choice.json", selector({{"kind", "single"}, {"candidates", 2}, {"features", nf}, {"choice", 5}}).dump());
    expectError([&] { AlgorithmSelector::load(p); }, p, "choice");
    p = write("sel_features.json", selector({{"kind", "single"}, {"candidates", 2}, {"features", 3}, {"choice", 0}}).dump());
    expectError([&] { AlgorithmSelector::load(p); }, p, "scene features");
  }

  void sceneDescriptionsBounded() {
    json j = readJsonFile(sourceDir() + "/scenes/tabletop/default.json");
    json many = j;
    many["furniture"] = json::array();
    for (int i = 0; i < 15000; ++i) many["furniture"].push_back(j["furniture"][1]);
    const auto p = write("furniture.json", many.dump());
    expectError([&] { synth::loadSceneDescription(p); }, p, "at most 1000", 3000);
    json escape = j;
    escape["objects"] = json::array({{{"model", "../../../../etc/passwd"}}});
    const auto e = write("escape.json", escape.dump());
    expectError([&] { synth::loadSceneDescription(e); }, e, "inside the scene description's folder");
    escape["objects"] = json::array({{{"model", "/etc/passwd"}}});
    const auto a = write("absolute.json", escape.dump());
    expectError([&] { synth::loadSceneDescription(a); }, a, "inside the scene description's folder");
  }

  void atomicWriteReportsFailure() {
    // A missing folder and a target that is a folder: IoError naming the file, no .part left.
    const std::string missing = path("no_such_dir") + "/x.json";
    expectError([&] { writeFileAtomic(missing, "{}"); }, missing, "does not exist");
    const std::string dir = path("target_is_dir");
    fs::create_directories(dir);
    expectError([&] { writeFileAtomic(dir, "{}"); }, dir, "cannot move finished file into place");
    QVERIFY(!fs::exists(dir + ".part"));
    const std::string ok = path("ok.json");
    writeFileAtomic(ok, "{\"a\": 1}\n");
    QCOMPARE(fs::file_size(ok), std::uintmax_t(9));
    QVERIFY(!fs::exists(ok + ".part"));
  }

  /// Model files with a valid checksum but values recognition cannot work with (issue 14, 1 and
  /// 6: NaN histograms crashed recognize / score / segment --refine) are refused on load.
  void checksumValidModelsRangeChecked() {
    const VfhModel good = VfhModel::load(rasor::sourceDir() + "/resources/models/default.vfh");
    QVERIFY(good.size() > 0);
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    const std::vector<std::pair<const char*, void (*)(VfhModel&, float, float)>> cases = {
        {"histogram nan", [](VfhModel& m, float n, float) { m.histograms[5] = n; }},
        {"mu0 nan", [](VfhModel& m, float n, float) { m.views[0].mu0 = n; }},
        {"sigma0 inf", [](VfhModel& m, float, float i) { m.views[0].sigma0 = i; }},
        {"sigma0 0", [](VfhModel& m, float, float) { m.views[0].sigma0 = 0.f; }},
        {"mu 1e38", [](VfhModel& m, float, float) { m.mu = 1e38f; }},
        {"leaf 0", [](VfhModel& m, float, float) { m.descriptor.leaf = 0.f; }},
        {"leaf -1", [](VfhModel& m, float, float) { m.descriptor.leaf = -1.f; }},
        {"normal_k 0", [](VfhModel& m, float, float) { m.descriptor.normal_k = 0; }},
        {"normal_k 1e9", [](VfhModel& m, float, float) { m.descriptor.normal_k = 1000000000; }},
        {"object index out", [](VfhModel& m, float, float) { m.views[0].object = static_cast<int>(m.objects.size()) + 3; }},
    };
    for (const auto& [what, spoil] : cases) {
      VfhModel m = good;
      spoil(m, nan, inf);
      const std::string p = path(std::string("model_") + what + ".vfh");
      try {
        m.save(p);  // the writer checksums whatever it is given
      } catch (const Error&) {
        continue;  // refusing to write it is as good
      }
      try {
        VfhModel::load(p);
        QFAIL((std::string("accepted a model with ") + what).c_str());
      } catch (const FormatError& e) {
        QVERIFY2(e.field() != "checksum", e.what());
        QVERIFY2(std::string(e.what()).find(fs::path(p).filename().string()) != std::string::npos, e.what());
      }
    }
  }
};

QTEST_GUILESS_MAIN(TestHardening)
#include "tst_hardening.moc"
