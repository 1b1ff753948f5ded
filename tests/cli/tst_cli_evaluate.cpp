// `rasor-cli evaluate` end to end: JSON and table output, pairing of folders, and one-line errors
// with a non-zero exit code.
#include <QProcess>
#include <QtTest>

#include <cmath>
#include <filesystem>

#include "common/testdata.h"
#include "core/common/json.h"
#include "core/io/scan.h"

using namespace rasor;
namespace fs = std::filesystem;

namespace {
struct Run {
  int code = -1;
  std::string out, err;
};

Run cli(const QStringList& args) {
  QProcess p;
  p.start(rasor::test::cliPath(), args);
  p.waitForFinished(120000);
  return {p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1, p.readAllStandardOutput().toStdString(),
          p.readAllStandardError().toStdString()};
}

QString q(const std::string& s) { return QString::fromStdString(s); }

Cloud grid(std::uint32_t w, std::uint32_t h) {
  Cloud c;
  c.resize(static_cast<std::size_t>(w) * h);
  c.width = w;
  c.height = h;
  for (std::uint32_t i = 0; i < w * h; ++i) {
    auto& p = c.points[i];
    p.x = 0.01f * (i % w), p.y = 0.01f * (i / w), p.z = 1.0f;
    p.r = p.g = p.b = 90, p.a = 255;
  }
  return c;
}
}  // namespace

class TestCliEvaluate : public QObject {
  Q_OBJECT
  std::string gt_dir_, pred_dir_;

 private slots:
  void initTestCase() {
    gt_dir_ = test::outputPath("cli_evaluate_gt");
    pred_dir_ = test::outputPath("cli_evaluate_pred");
    for (const auto& d : {gt_dir_, pred_dir_}) fs::remove_all(d), fs::create_directories(d);
    // 4 x 2: table (1), object 1 (labels 20, 21: two parts), object 2 (30).
    const std::vector<std::uint32_t> gt{1, 20, 21, 30, 1, 20, 21, 30};
    const std::vector<std::uint32_t> perfect{0, 5, 5, 6, 0, 5, 5, 6}, merged{0, 1, 1, 1, 0, 1, 1, 1};
    const Cloud c = grid(4, 2);
    saveLabelledPcd(gt_dir_ + "/learn3.pcd", c, {{"label", &gt}});
    saveLabelledPcd(gt_dir_ + "/learn18.pcd", c, {{"label", &gt}});
    saveLabelledPcd(pred_dir_ + "/learn3.pcd", c, {{"label", &perfect}, {"segment", &merged}});
    saveLabelledPcd(pred_dir_ + "/learn18.pcd", c, {{"label", &merged}, {"segment", &perfect}});
  }

  void jsonOverFolders() {
    const Run r = cli({"evaluate", "--gt", q(gt_dir_), "--pred", q(pred_dir_), "--json"});
    QVERIFY2(r.code == 0, r.err.c_str());
    const auto j = parseJson(r.out, "stdout");
    QCOMPARE(j["scans"].size(), std::size_t(2));
    QCOMPARE(j["scans"][0]["name"].get<std::string>(), std::string("learn3"));
    QCOMPARE(j["scans"][0]["metrics"]["overlap_f"].get<double>(), 1.0);
    // learn18: one candidate over both objects (6 px): matched to object 1 (4 px): P = R = 4/6.
    QVERIFY(std::abs(j["scans"][1]["metrics"]["overlap_precision"].get<double>() - 4.0 / 6.0) < 1e-12);
    QCOMPARE(j["scans"][1]["metrics"]["under_segmented"].get<double>(), 2.0);
    QCOMPARE(j["categories"]["boxes"]["scans"].get<int>(), 1);
    QCOMPARE(j["categories"]["stacked"]["scans"].get<int>(), 1);
    QVERIFY(std::abs(j["mean"]["overlap_recall"].get<double>() - (1.0 + 4.0 / 6.0) / 2) < 1e-12);
  }

  void predFieldAndTable() {
    const Run r = cli({"evaluate", "--gt", q(gt_dir_ + "/learn18.pcd"), "--pred", q(pred_dir_ + "/learn18.pcd"),
                       "--pred-field", "segment"});
    QVERIFY2(r.code == 0, r.err.c_str());
    QVERIFY(r.out.find("learn18") != std::string::npos);
    QVERIFY(r.out.find("stacked") != std::string::npos);
    QVERIFY(r.out.find("1.000") != std::string::npos);  // the segment field is perfect here
  }

  void groundTruthAsObjectIdsScoresOne() {
    RASOR_REQUIRE_DATA("mosd/learn/learn0.pcd");
    const std::string gt = test::dataFile("mosd/learn/learn0.pcd");
    const Scan scan = loadScan(gt);
    const auto ids = scan.groundTruthObjects();
    const std::string pred = test::outputPath("cli_evaluate_learn0_ids.pcd");
    saveLabelledPcd(pred, *scan.cloud, {{"label", &ids}});
    const Run r = cli({"evaluate", "--gt", q(gt), "--pred", q(pred), "--json"});
    QVERIFY2(r.code == 0, r.err.c_str());
    const auto m = parseJson(r.out, "stdout")["scans"][0]["metrics"];
    QCOMPARE(m["overlap_f"].get<double>(), 1.0);
    QCOMPARE(m["boundary_f"].get<double>(), 1.0);
    QCOMPARE(m["percent75"].get<double>(), 1.0);
  }

  void errorsAreOneLine_data() {
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<QString>("mentions");
    QTest::addColumn<int>("code");  // 3 for I/O (missing files), 1 for bad content
    const QString gt = q(gt_dir_ + "/learn3.pcd"), pred = q(pred_dir_ + "/learn3.pcd");
    QTest::newRow("missing gt") << QStringList{"evaluate", "--gt", "/nonexistent/x.pcd", "--pred", pred} << "/nonexistent/x.pcd" << 3;
    QTest::newRow("missing field") << QStringList{"evaluate", "--gt", gt, "--pred", pred, "--pred-field", "nope"} << "nope" << 1;
    QTest::newRow("no pairs") << QStringList{"evaluate", "--gt", q(gt_dir_), "--pred", q(test::outputPath("cli_evaluate_empty"))}
                              << "cli_evaluate_empty" << 3;
  }
  void errorsAreOneLine() {
    QFETCH(QStringList, args);
    QFETCH(QString, mentions);
    QFETCH(int, code);
    fs::create_directories(test::outputPath("cli_evaluate_empty"));
    const Run r = cli(args);
    QCOMPARE(r.code, code);
    QVERIFY2(r.err.rfind("rasor-cli: ", 0) == 0, r.err.c_str());
    QCOMPARE(std::count(r.err.begin(), r.err.end(), '\n'), 1L);
    QVERIFY2(r.err.find(mentions.toStdString()) != std::string::npos, r.err.c_str());
    QVERIFY(r.out.empty());
  }
};

QTEST_APPLESS_MAIN(TestCliEvaluate)
#include "tst_cli_evaluate.moc"
