// rasor-cli bench end to end: every algorithm and PCL baseline on one small synthetic scan with
// ground truth (JSON report: times, stages, ratios, quality), a real mOSD scan for the category
// means, and one-line errors for unknown algorithms and missing input.
#include <QProcess>
#include <QtTest>

#include <cmath>
#include <map>

#include "common/cli_runner.h"
#include "common/testdata.h"
#include "core/common/build_info.h"
#include "core/common/json.h"
#include "core/io/scan.h"

namespace {
using rasor::test::Run;
using rasor::test::cli;

rasor::PointT pt(float x, float y, float z, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  rasor::PointT p;
  p.x = x; p.y = y; p.z = z; p.r = r; p.g = g; p.b = b; p.a = 255;
  return p;
}

/// A table (sensor y = 0.3, i.e. 30 cm below the sensor) with two boxes 20 cm apart, sampled every
/// 5 mm, with mOSD-style ground truth: 1 = table, 20 / 30 = the two boxes.
std::string writeSyntheticScan() {
  rasor::Cloud c;
  std::vector<std::uint32_t> label;
  for (float x = -0.3f; x <= 0.3f; x += 0.005f)
    for (float z = 0.8f; z <= 1.25f; z += 0.005f) {
      if (z > 0.94f && z < 1.06f && (std::abs(x + 0.12f) < 0.05f || std::abs(x - 0.12f) < 0.05f)) continue;  // under a box
      c.push_back(pt(x, 0.3f, z, 170, 130, 90));
      label.push_back(1);
    }
  for (int b = 0; b < 2; ++b) {
    const float cx = b ? 0.12f : -0.12f;
    const std::uint8_t red = b ? 30 : 220;
    for (float x = cx - 0.05f; x <= cx + 0.05f; x += 0.005f)
      for (float y = 0.18f; y < 0.3f; y += 0.005f) {  // front face
        c.push_back(pt(x, y, 0.94f, red, 60, 200));
        label.push_back(b ? 30 : 20);
      }
    for (float x = cx - 0.05f; x <= cx + 0.05f; x += 0.005f)
      for (float z = 0.94f; z <= 1.06f; z += 0.005f) {  // top face
        c.push_back(pt(x, 0.18f, z, red, 60, 200));
        label.push_back(b ? 30 : 20);
      }
  }
  c.width = static_cast<std::uint32_t>(c.size());
  c.height = 1;
  const std::string path = rasor::test::outputPath("bench_synthetic.pcd");
  rasor::saveLabelledPcd(path, c, {{"label", &label}});
  return path;
}

bool finitePositive(const nlohmann::json& v) { return v.is_number() && std::isfinite(v.get<double>()) && v.get<double>() > 0; }
}  // namespace

class TestBench : public QObject {
  Q_OBJECT
 private slots:
  void allAlgorithmsAndBaselinesJson() {
    const std::string scan = writeSyntheticScan();
    const Run r = cli({"bench", "--input", QString::fromStdString(scan), "--repeat", "2", "--json"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.err.contains("bench:"), "progress goes to stderr");
    const auto j = rasor::parseJson(r.out.toStdString(), "stdout");
    QCOMPARE(j["repeat"].get<int>(), 2);
    QCOMPARE(j["inputs"].size(), std::size_t(1));
    // The io section: loadScan and saveLabelledPcd per scan.
    QCOMPARE(j["io"]["scans"].get<std::size_t>(), std::size_t(1));
    QCOMPARE(j["io"]["saves"].get<std::size_t>(), std::size_t(1));
    QVERIFY(finitePositive(j["io"]["load_median_ms"]));
    QVERIFY(finitePositive(j["io"]["save_median_ms"]));
    QVERIFY(j["io"]["median_points"].get<std::size_t>() > 0);

    // The registry's algorithms (as `rasor-cli algorithms` lists them) plus the four baselines.
    const Run list = cli({"algorithms"});
    QCOMPARE(list.code, 0);
    std::vector<std::string> registry;
    for (const auto& a : rasor::parseJson(list.out.toStdString(), "stdout")) registry.push_back(a["name"]);
    const std::vector<std::string> baselines{"pcl-euclidean", "pcl-rgrgb", "pcl-rgrgb-full", "pcl-lccp"};
    QCOMPARE(j["baselines"].get<std::vector<std::string>>(), baselines);
    QCOMPARE(j["algorithms"].size(), registry.size() + baselines.size());

    std::map<std::string, nlohmann::json> by_name;
    for (const auto& a : j["algorithms"]) {
      const std::string name = a["name"];
      by_name[name] = a;
      QVERIFY2(finitePositive(a["median_ms"]) && finitePositive(a["min_ms"]), name.c_str());
      QVERIFY2(a["min_ms"].get<double>() <= a["median_ms"].get<double>() + 1e-9, name.c_str());
      QCOMPARE(a["scans"].get<int>(), 1);
      QVERIFY2(!a["stages"].empty(), name.c_str());
      double stage_sum = 0;
      for (const auto& s : a["stages"]) {
        QVERIFY2(s["median_ms"].is_number() && std::isfinite(s["median_ms"].get<double>()) && s["median_ms"] >= 0,
                 name.c_str());
        stage_sum += s["median_ms"].get<double>();
      }
      // Stage timings account for the wall time, give or take scheduling noise.
      QVERIFY2(stage_sum <= a["median_ms"].get<double>() * 1.5 + 1.0, name.c_str());
      QCOMPARE(a["quality_scans"].get<int>(), 1);
      const double f = a["quality"]["overlap_f"];
      QVERIFY2(f >= 0 && f <= 1, name.c_str());
    }
    for (const auto& n : registry) QVERIFY2(by_name.count(n) && !by_name[n]["baseline"].get<bool>(), n.c_str());
    for (const auto& n : baselines) QVERIFY2(by_name.count(n) && by_name[n]["baseline"].get<bool>(), n.c_str());

    // Two well separated boxes on a table: the plain pipeline finds both, in RASOR and in PCL.
    QVERIFY(by_name["euclidean"]["quality"]["overlap_f"].get<double>() > 0.9);
    QVERIFY(by_name["pcl-euclidean"]["quality"]["overlap_f"].get<double>() > 0.9);
    QCOMPARE(by_name["pcl-euclidean"]["quality"]["predicted_objects"].get<double>(), 2.0);
    // PCL's supervoxels + LCCP cut the two convex boxes apart from each other and from the table.
    QVERIFY2(by_name["pcl-lccp"]["quality"]["overlap_f"].get<double>() > 0.9,
             by_name["pcl-lccp"]["quality"].dump().c_str());

    // One ratio per RASOR algorithm and baseline, consistent with the medians.
    QCOMPARE(j["ratios"].size(), registry.size() * baselines.size());
    for (const auto& x : j["ratios"]) {
      QVERIFY(finitePositive(x["speedup"]));
      const double expect = x["baseline_median_ms"].get<double>() / x["algorithm_median_ms"].get<double>();
      QVERIFY(std::abs(x["speedup"].get<double>() - expect) < 1e-9 * expect + 1e-12);
      QVERIFY(std::abs(by_name[x["baseline"]]["median_ms"].get<double>() - x["baseline_median_ms"].get<double>()) < 1e-9);
      const std::string text = x["text"];
      QVERIFY2(text.find(" vs ") != std::string::npos &&
                   (text.find("faster") != std::string::npos || text.find("slower") != std::string::npos),
               text.c_str());
    }
  }

  void tableWithCategoriesOnRealScan() {
    RASOR_REQUIRE_DATA("mosd/learn/learn0.pcd");
    const QString scan = QString::fromStdString(rasor::test::dataFile("mosd/learn/learn0.pcd"));
    const Run r = cli({"bench", "--input", scan, "--algorithms", "euclidean,pcl-euclidean", "--repeat", "1", "-q"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.err.isEmpty(), qPrintable(r.err));  // --quiet
    QVERIFY(r.out.contains("euclidean vs pcl-euclidean:"));
    QVERIFY(r.out.contains("per-stage medians"));
    QVERIFY(r.out.contains("io, median per scan"));
    QVERIFY(r.out.contains("boxes"));  // learn0 is in the mOSD "boxes" category
    QVERIFY(!r.out.contains("pcl-rgrgb"));  // only what was asked for
  }

  /// --model: each RASOR algorithm's result is recognised too (the live pipeline); baselines are not.
  void livePipelineWithModel() {
    const std::string scan = writeSyntheticScan();
    const QString model = QString::fromStdString(rasor::sourceDir() + "/resources/models/default.vfh");
    const Run r = cli({"bench", "--input", QString::fromStdString(scan), "-a", "cbs,pcl-euclidean", "--repeat", "1", "-q",
                       "--model", model, "--json"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const auto j = rasor::parseJson(r.out.toStdString(), "stdout");
    for (const auto& a : j["algorithms"]) {
      if (a["name"] == "pcl-euclidean") {
        QVERIFY(!a.contains("live_pipeline"));
        continue;
      }
      QVERIFY(a.contains("live_pipeline"));
      const auto& live = a["live_pipeline"];
      QVERIFY(finitePositive(live["recognition_median_ms"]));
      // One scan, one run: the pipeline is that run's segmentation plus its recognition.
      QCOMPARE(live["pipeline_median_ms"].get<double>(), a["median_ms"].get<double>() + live["recognition_median_ms"].get<double>());
      QCOMPARE(live["candidates_median"].get<double>(), 2.0);  // the two boxes
    }
    const Run table = cli({"bench", "--input", QString::fromStdString(scan), "-a", "cbs", "-r", "1", "-q", "--model", model});
    QVERIFY2(table.code == 0 && table.out.contains("live pipeline") && table.out.contains("candidates)"), qPrintable(table.out));
    const Run missing = cli({"bench", "--input", QString::fromStdString(scan), "-a", "cbs", "--model", "/nonexistent/m.vfh"});
    QCOMPARE(missing.code, 1);
    QVERIFY2(missing.err.contains("/nonexistent/m.vfh"), qPrintable(missing.err));
  }

  void paramsDirIsUsedAndValidated() {
    const std::string scan = writeSyntheticScan();
    const QString dir = QString::fromStdString(rasor::test::outputPath("bench_params"));
    QDir(dir).removeRecursively();
    QVERIFY(QDir().mkpath(dir));
    auto write = [&](const char* text) {
      QFile f(dir + "/euclidean.json");
      QVERIFY(f.open(QIODevice::WriteOnly | QIODevice::Truncate));
      f.write(text);
    };
    // Without plane removal the table is clustered as one more object: quality must drop.
    write(R"({"algorithm": "euclidean", "name": "no-plane", "params": {"remove_plane": false}})");
    Run r = cli({"bench", "--input", QString::fromStdString(scan), "--algorithms", "euclidean,pcl-euclidean", "--repeat",
                 "1", "--params-dir", dir, "--json", "-q"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const auto j = rasor::parseJson(r.out.toStdString(), "stdout");
    const auto& e = j["algorithms"][0];
    QCOMPARE(e["name"].get<std::string>(), std::string("euclidean"));
    QVERIFY(QString::fromStdString(e["params"].get<std::string>()).endsWith("euclidean.json"));
    QVERIFY(e["quality"]["overlap_f"].get<double>() < 0.8);
    QCOMPARE(j["algorithms"][1]["params"].get<std::string>(), std::string("built-in"));

    write(R"({"algorithm": "euclidean", "params": {"cluster_tolerance": 7}})");
    r = cli({"bench", "--input", QString::fromStdString(scan), "--algorithms", "euclidean", "--params-dir", dir});
    QVERIFY(r.code > 0);
    const QStringList lines = r.err.trimmed().split('\n');
    QCOMPARE(lines.size(), 1);
    QVERIFY2(lines[0].contains("euclidean.json") && lines[0].contains("cluster_tolerance"), qPrintable(lines[0]));
  }

  void setAppliesToEveryAlgorithmWithTheKey() {
    const std::string scan = writeSyntheticScan();
    // Without plane removal the table is one more object (as with the parameter-set file above);
    // cbs has no such key and keeps its defaults.
    Run r = cli({"bench", "--input", QString::fromStdString(scan), "--algorithms", "euclidean,cbs", "--repeat", "1",
                 "--set", "remove_plane=false", "--json", "-q"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const auto j = rasor::parseJson(r.out.toStdString(), "stdout");
    QCOMPARE(j["algorithms"][0]["params"].get<std::string>(), std::string("defaults + remove_plane=false"));
    QVERIFY(j["algorithms"][0]["quality"]["overlap_f"].get<double>() < 0.8);
    QCOMPARE(j["algorithms"][1]["params"].get<std::string>(), std::string("defaults"));

    r = cli({"bench", "--input", QString::fromStdString(scan), "--algorithms", "cbs", "--set", "remove_plane=false"});
    QVERIFY(r.code > 0);
    QVERIFY2(r.err.contains("remove_plane") && r.err.trimmed().split('\n').size() == 1, qPrintable(r.err));
    r = cli({"bench", "--input", QString::fromStdString(scan), "--algorithms", "euclidean", "--set", "leaf_size=7"});
    QVERIFY(r.code > 0);
    QVERIFY2(r.err.contains("leaf_size"), qPrintable(r.err));
  }

  void scalingFitsExponentsOnTheVirtualKinect() {
    const QString scene = QString::fromStdString(rasor::sourceDir() + "/scenes/tabletop/default.json");
    Run r = cli({"bench", "--scaling", scene, "--algorithms", "euclidean", "--widths", "80,160,320", "--leaves", "0.02,0.01",
                 "--scaling-scans", "1", "--repeat", "1", "--json", "-q"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const auto j = rasor::parseJson(r.out.toStdString(), "stdout");
    QCOMPARE(j["series"].size(), std::size_t(2));
    const auto& px = j["series"][0];
    QCOMPARE(px["axis"].get<std::string>(), std::string("pixels"));
    QCOMPARE(px["points"].size(), std::size_t(3));
    QCOMPARE(px["points"][1]["setting"].get<std::string>(), std::string("160x120"));
    // Each doubling of the width gives about four times the valid points: the same view, sampled finer.
    for (int k = 1; k < 3; ++k) {
      const double ratio = px["points"][k]["points"].get<double>() / px["points"][k - 1]["points"].get<double>();
      QVERIFY2(ratio > 3.3 && ratio < 4.7, qPrintable(QString("points ratio %1").arg(ratio)));
    }
    QVERIFY(std::isfinite(px["exponent"].get<double>()));
    QVERIFY(px["stage_exponents"].contains("preprocess"));
    const auto& leaf = j["series"][1];
    QCOMPARE(leaf["axis"].get<std::string>(), std::string("leaf"));
    // Half the voxel edge: three to four times the voxels of a surface.
    const double vr = leaf["points"][1]["voxels"].get<double>() / leaf["points"][0]["voxels"].get<double>();
    QVERIFY2(vr > 2.5 && vr < 4.5, qPrintable(QString("voxel ratio %1").arg(vr)));
    QVERIFY(finitePositive(leaf["points"][1]["median_ms"]));

    r = cli({"bench", "--scaling", scene, "--algorithms", "euclidean", "--widths", "8"});
    QVERIFY(r.code > 0);
    QVERIFY2(r.err.contains("8") && r.err.contains("width"), qPrintable(r.err));
    r = cli({"bench", "--scaling", scene, "--algorithms", "euclidean", "--leaves", "0.5"});
    QVERIFY(r.code > 0);
    QVERIFY2(r.err.contains("leaf_size"), qPrintable(r.err));
    r = cli({"bench", "--scaling", "/nonexistent/scene.json", "--algorithms", "euclidean"});
    QVERIFY(r.code > 0);
    QVERIFY2(r.err.contains("/nonexistent/scene.json"), qPrintable(r.err));
    r = cli({"bench", "--algorithms", "euclidean"});
    QVERIFY(r.code > 0);
    QVERIFY2(r.err.contains("--input"), qPrintable(r.err));
  }

  void unknownAlgorithmAndMissingInput() {
    const std::string scan = writeSyntheticScan();
    Run r = cli({"bench", "--input", QString::fromStdString(scan), "--algorithms", "euclidean,nosuchalgo"});
    QVERIFY(r.code > 0);
    QStringList lines = r.err.trimmed().split('\n');
    QCOMPARE(lines.size(), 1);
    QVERIFY2(lines[0].contains("nosuchalgo") && lines[0].contains("unknown"), qPrintable(lines[0]));
    QVERIFY(r.out.isEmpty());

    r = cli({"bench", "--input", "/nonexistent/scans", "--algorithms", "euclidean"});
    QVERIFY(r.code > 0);
    lines = r.err.trimmed().split('\n');
    QCOMPARE(lines.size(), 1);
    QVERIFY2(lines[0].contains("/nonexistent/scans"), qPrintable(lines[0]));
  }
};

QTEST_APPLESS_MAIN(TestBench)
#include "tst_bench.moc"
