// rasor-cli end to end: segment a real scan, inspect the result, and one-line errors for bad input.
#include <QProcess>
#include <QtTest>

#include <filesystem>
#include <fstream>
#include <pcl/io/pcd_io.h>

#include "common/cli_runner.h"
#include "common/testdata.h"
#include "core/common/json.h"
#include "core/io/scan.h"

namespace {
using rasor::test::Run;
using rasor::test::cli;

/// A failing run prints exactly one non-empty line naming the file and the problem.
QString checkOneLineError(const Run& r, const QString& file, const QString& problem) {
  if (r.code <= 0) return QString("exit code %1, stderr: %2").arg(r.code).arg(r.err);
  const QStringList lines = r.err.trimmed().split('\n');
  if (lines.size() != 1) return "stderr has " + QString::number(lines.size()) + " lines: " + r.err;
  if (!lines[0].contains(file)) return "stderr lacks file " + file + ": " + lines[0];
  if (!lines[0].contains(problem, Qt::CaseInsensitive)) return "stderr lacks '" + problem + "': " + lines[0];
  return "";
}

std::string out(const char* name) { return rasor::test::outputPath(QString("cli_") + name); }
}  // namespace

class TestCli : public QObject {
  Q_OBJECT
 private slots:
  void helpAndAlgorithms() {
    const Run h = cli({"--help"});
    QCOMPARE(h.code, 0);
    for (const char* c : {"info", "segment", "synth", "algorithms", "evaluate", "bench"}) QVERIFY2(h.out.contains(c), c);
    const Run a = cli({"algorithms"});
    QCOMPARE(a.code, 0);
    const auto j = rasor::parseJson(a.out.toStdString(), "stdout");
    bool found = false;
    for (const auto& alg : j)
      if (alg["name"] == "euclidean") {
        found = true;
        QVERIFY(alg["parameters"].size() >= 8);
        for (const auto& p : alg["parameters"]) QVERIFY(p.contains("key") && p.contains("default") && p.contains("help"));
      }
    QVERIFY(found);
  }

  void segmentRealScanStaysOrganized() {
    RASOR_REQUIRE_DATA("mosd/learn/learn0.pcd");
    const QString input = QString::fromStdString(rasor::test::dataFile("mosd/learn/learn0.pcd"));
    const QString output = QString::fromStdString(out("l0.pcd"));
    const Run r = cli({"segment", "--algorithm", "euclidean", "--input", input, "--output", output, "--json"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const auto j = rasor::parseJson(r.out.toStdString(), "stdout");
    QVERIFY(j["objects"].get<int>() >= 1);
    QVERIFY(j["timings"].size() >= 2);
    const rasor::Scan s = rasor::loadScan(output.toStdString());
    QCOMPARE(s.cloud->width, 640u);
    QCOMPARE(s.cloud->height, 480u);
    QVERIFY(std::find(s.fields.begin(), s.fields.end(), "label") != s.fields.end());
    QVERIFY(std::find(s.fields.begin(), s.fields.end(), "segment") != s.fields.end());
    const Run info = cli({"info", output, "--json"});
    QVERIFY2(info.code == 0, qPrintable(info.err));
    const auto ij = rasor::parseJson(info.out.toStdString(), "stdout");
    QCOMPARE(ij["scan_info"][0]["width"].get<int>(), 640);
    QVERIFY(ij["scan_info"][0]["organized"].get<bool>());
  }

  void setOverridesAndRejectsBadValues() {
    RASOR_REQUIRE_DATA("mosd/learn/learn0.pcd");
    const QString input = QString::fromStdString(rasor::test::dataFile("mosd/learn/learn0.pcd"));
    const Run bad = cli({"segment", "-a", "euclidean", "-i", input, "-o", QString::fromStdString(out("x.pcd")), "--set",
                         "cluster_tolerance=7"});
    QCOMPARE(checkOneLineError(bad, "cluster_tolerance", "out of range"), QString());
    const Run unknown = cli({"segment", "-a", "nosuch", "-i", input, "-o", QString::fromStdString(out("x.pcd"))});
    QCOMPARE(checkOneLineError(unknown, "nosuch", "unknown algorithm"), QString());
  }

  void infoOnBrokenFiles() {
    // truncated PCD
    const std::string good = out("good.pcd");
    rasor::Cloud c;
    for (int i = 0; i < 1000; ++i) {
      rasor::PointT p;
      p.x = 0.001f * i; p.y = 0; p.z = 1; p.rgba = 0xff808080u;
      c.push_back(p);
    }
    pcl::PCDWriter().writeBinary(good, c);
    const std::string truncated = out("truncated.pcd");
    std::filesystem::copy_file(good, truncated, std::filesystem::copy_options::overwrite_existing);
    std::filesystem::resize_file(truncated, std::filesystem::file_size(good) / 2);
    QCOMPARE(checkOneLineError(cli({"info", QString::fromStdString(truncated)}), QString::fromStdString(truncated), "truncated"),
             QString());
    // lying POINTS count
    const std::string lying = out("lying.pcd");
    std::ofstream(lying) << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
                            "POINTS 5000\nDATA ascii\n0 0 1\n0 1 1\n";
    QCOMPARE(checkOneLineError(cli({"info", QString::fromStdString(lying)}), QString::fromStdString(lying), "POINTS"), QString());
    // parameter set with an unknown key
    const std::string params = out("params_unknown.json");
    std::ofstream(params) << R"({"algorithm": "euclidean", "name": "x", "params": {"cluster_tolerance": 0.02, "colour_magic": 3}})";
    QCOMPARE(checkOneLineError(cli({"info", QString::fromStdString(params)}), QString::fromStdString(params), "colour_magic"),
             QString());
    // missing file
    QCOMPARE(checkOneLineError(cli({"info", "/nonexistent/file.pcd"}), "/nonexistent/file.pcd", "does not exist"), QString());
  }
};

QTEST_APPLESS_MAIN(TestCli)
#include "tst_cli.moc"
