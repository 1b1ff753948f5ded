// `rasor-cli sweep` and `analyze` end to end on three mOSD learn scans: validation before running,
// kill and resume (the final store equals an uninterrupted run, no experiment ran twice), refusal
// of another definition in the same folder, and the analysis outputs (CSV, JSON, generic sets,
// PNG/SVG charts exported without a display), and the algorithm selector trained on them.
#include <QElapsedTimer>
#include <QFile>
#include <QProcess>
#include <QProcessEnvironment>
#include <QtTest>

#include <filesystem>
#include <fstream>
#include <map>

#include "common/testdata.h"
#include "core/common/json.h"
#include "core/experiments/store.h"
#include "core/segmentation/segmenter.h"

using namespace rasor;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {
struct Run {
  int code = -1;
  std::string out, err;
};

Run cli(const QStringList& args, const QProcessEnvironment& env = QProcessEnvironment::systemEnvironment()) {
  QProcess p;
  p.setProcessEnvironment(env);
  p.start(rasor::test::cliPath(), args);
  p.waitForFinished(60000);
  return {p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1, p.readAllStandardOutput().toStdString(),
          p.readAllStandardError().toStdString()};
}

QString q(const std::string& s) { return QString::fromStdString(s); }

std::size_t resultCount(const std::string& folder) {
  try {
    return ResultStore::load(folder).results.size();
  } catch (const Error&) {
    return 0;  // not created yet
  }
}

std::string readAll(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
}  // namespace

class TestCliSweep : public QObject {
  Q_OBJECT
  std::string dir_, def_;
  std::size_t total_ = 0;

 private slots:
  void initTestCase() {
    RASOR_REQUIRE_DATA("mosd/learn/learn40.pcd");
    dir_ = test::outputPath("cli_sweep");
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // 40 sets x 3 scans; about 2 s with one job, long enough to be killed half-way.
    const json def = {
        {"name", "cli-test"},
        {"algorithm", "cbs"},
        {"grid", {{"point_color_threshold", {10, 14, 18, 22, 26, 30, 34, 38}},
                  {"distance", {{"min", 0.008}, {"max", 0.016}, {"step", 0.002}}}}},
        {"scenes", {test::dataFile("mosd/learn/learn0.pcd"), test::dataFile("mosd/learn/learn20.pcd"),
                    test::dataFile("mosd/learn/learn40.pcd")}},
        {"scores", {"overlap_f", "percent75"}}};
    total_ = 40 * 3;
    def_ = dir_ + "/def.json";
    std::ofstream(def_) << def.dump(2);
  }

  void validatesBeforeRunning() {
    const std::string bad = dir_ + "/bad.json";
    std::ofstream(bad) << json{{"algorithm", "cbs"}, {"grid", {{"distance", {0.01, 0.5}}}}, {"scenes", {def_}}}.dump();
    const Run r = cli({"sweep", q(bad), "--out", q(dir_ + "/bad-out")});
    QCOMPARE(r.code, 1);
    QVERIFY2(q(r.err).contains("distance") && q(r.err).contains("[0.002, 0.1]"), r.err.c_str());
    QVERIFY(!fs::exists(dir_ + "/bad-out"));
  }

  void killAndResume() {
    const std::string full = dir_ + "/full", part = dir_ + "/part";
    Run r = cli({"sweep", q(def_), "--out", q(full), "--jobs", "2"});
    QVERIFY2(r.code == 0, r.err.c_str());
    QVERIFY2(q(r.out).contains(QString("ran %1 experiments").arg(total_)), r.out.c_str());
    QVERIFY2(q(r.err).contains(QString("%1/%1 (100%)").arg(total_)) && q(r.err).contains("exp/s") &&
                 q(r.err).contains("ETA"), r.err.c_str());

    QProcess p;
    p.start(rasor::test::cliPath(), {"sweep", q(def_), "--out", q(part), "--jobs", "1"});
    QVERIFY(p.waitForStarted());
    QElapsedTimer t;
    t.start();
    while (resultCount(part) < 10 && t.elapsed() < 20000 && p.state() == QProcess::Running) QTest::qWait(20);
    QCOMPARE(p.state(), QProcess::Running);  // still mid-way
    p.kill();                               // SIGKILL: no chance to clean up
    p.waitForFinished(5000);
    const std::size_t first = resultCount(part);
    QVERIFY2(first >= 10 && first < total_, qPrintable(QString::number(first)));

    r = cli({"sweep", q(def_), "--out", q(part), "--jobs", "2"});
    QVERIFY2(r.code == 0, r.err.c_str());
    QVERIFY2(q(r.out).contains(QString("ran %1 experiments (0 failed), skipped %2").arg(total_ - first).arg(first)),
             r.out.c_str());

    const StoredSweep a = ResultStore::load(full), b = ResultStore::load(part);
    QCOMPARE(b.results.size(), total_);
    QCOMPARE(b.runs, std::size_t(2));
    std::map<long long, std::size_t> per_run;
    for (const auto& x : b.results) ++per_run[x.run];
    QCOMPARE(per_run[1], first);           // what the killed run committed stayed
    QCOMPARE(per_run[2], total_ - first);  // the rerun did only the rest
    QCOMPARE(a.results.size(), b.results.size());
    for (std::size_t i = 0; i < a.results.size(); ++i) {
      QCOMPARE(a.results[i].set, b.results[i].set);
      QCOMPARE(a.results[i].scan, b.results[i].scan);
      QCOMPARE(a.results[i].scores, b.results[i].scores);
      QCOMPARE(a.results[i].segments, b.results[i].segments);
      QCOMPARE(a.results[i].objects, b.results[i].objects);
    }
    QVERIFY(q(readAll(full + "/definition.json")).contains("point_color_threshold"));
  }

  void stopsCleanlyOnSigterm() {
    const std::string term = dir_ + "/term";
    QProcess p;
    p.start(rasor::test::cliPath(), {"sweep", q(def_), "--out", q(term), "--jobs", "1"});
    QVERIFY(p.waitForStarted());
    QElapsedTimer t;
    t.start();
    while (resultCount(term) < 5 && t.elapsed() < 20000 && p.state() == QProcess::Running) QTest::qWait(20);
    QCOMPARE(p.state(), QProcess::Running);
    p.terminate();  // SIGTERM, like Ctrl-C: finish the experiment in flight, then stop
    QVERIFY(p.waitForFinished(10000));
    QCOMPARE(p.exitStatus(), QProcess::NormalExit);
    QCOMPARE(p.exitCode(), 1);
    QVERIFY(QString(p.readAllStandardOutput()).contains("interrupted: rerun the same command to resume"));
    const std::size_t n = resultCount(term);
    QVERIFY2(n >= 5 && n < total_, qPrintable(QString::number(n)));
  }

  void refusesAnotherDefinition() {
    json other = readJsonFile(def_);
    other["grid"]["distance"] = {0.01};
    const std::string path = dir_ + "/other.json";
    std::ofstream(path) << other.dump();
    const Run r = cli({"sweep", q(path), "--out", q(dir_ + "/full")});
    QCOMPARE(r.code, 1);
    QVERIFY2(q(r.err).contains("different experiment") && q(r.err).contains("cli-test"), r.err.c_str());
    QCOMPARE(resultCount(dir_ + "/full"), total_);
  }

  void analyzeWritesEverythingHeadless() {
    // Second "algorithm" folder: sci on the same scans, for the combined profile.
    json sci = readJsonFile(def_);
    sci["name"] = "cli-test-sci";
    sci["algorithm"] = "sci";
    sci["grid"] = {{"plane_leaf", {0.02, 0.03}}};
    std::ofstream(dir_ + "/sci.json") << sci.dump();
    Run r = cli({"sweep", q(dir_ + "/sci.json"), "--out", q(dir_ + "/sci"), "-q"});
    QVERIFY2(r.code == 0, r.err.c_str());

    auto env = QProcessEnvironment::systemEnvironment();
    env.remove("DISPLAY");
    env.remove("WAYLAND_DISPLAY");
    env.remove("QT_QPA_PLATFORM");
    const std::string ana = dir_ + "/analysis";
    r = cli({"analyze", q(dir_ + "/full"), q(dir_ + "/sci"), "--out", q(ana), "--max-sets", "2"}, env);
    QVERIFY2(r.code == 0, (r.out + r.err).c_str());
    const std::string csv = readAll(ana + "/cbs-matrix.csv");
    QVERIFY2(csv.rfind("scene,group,cbs-0,cbs-1,", 0) == 0, csv.c_str());
    QCOMPARE(std::count(csv.begin(), csv.end(), '\n'), 4L);  // header + 3 scenes
    const json all = readJsonFile(ana + "/analysis.json");
    QCOMPARE(all["analyses"].size(), std::size_t(2));
    QCOMPARE(all["combined"]["scenes"].size(), std::size_t(3));
    QVERIFY(!all["analyses"][0]["generic"]["sets"].empty());
    const ParameterSet g = loadParameterSetFile(ana + "/parameter-sets/cbs-generic-1.json");
    QCOMPARE(q(g.algorithm()), QString("cbs"));
    QCOMPARE(q(g.name()), QString("cbs-generic-1"));
    for (const char* chart : {"cbs-heatmap", "cbs-profiles", "cbs-votes", "sci-votes", "combined-profile"}) {
      QVERIFY2(fs::file_size(ana + "/" + chart + ".png") > 10000, chart);
      const QString svg = q(readAll(ana + "/" + chart + ".svg"));
      QVERIFY2(svg.contains("<svg") && svg.contains("<title>"), chart);
    }
    QVERIFY(q(readAll(ana + "/combined-profile.svg")).contains("Combined profile of the generic sets: cbs vs sci"));
    QVERIFY(q(readAll(ana + "/cbs-profiles.svg")).contains("score in % of the best set on the scene"));
  }

  /// Charts come from a plugin: without it analyze names the missing file in one line and
  /// --no-charts still writes everything else.
  void analyzeWithoutChartPlugin() {
    auto env = QProcessEnvironment::systemEnvironment();
    env.insert("RASOR_PLUGIN_DIR", q(dir_ + "/no-plugins"));
    const std::string ana = dir_ + "/analysis-noplugin";
    Run r = cli({"analyze", q(dir_ + "/full"), "--out", q(ana)}, env);
    QCOMPARE(r.code, 1);
    QVERIFY2(r.err.find("no-plugins/librasor_charts_plugin.so") != std::string::npos &&
                 r.err.find("chart plugin not found") != std::string::npos, r.err.c_str());
    QCOMPARE(std::count(r.err.begin(), r.err.end(), '\n'), 1L);
    r = cli({"analyze", q(dir_ + "/full"), "--out", q(ana), "--no-charts"}, env);
    QVERIFY2(r.code == 0, r.err.c_str());
    QVERIFY(fs::exists(ana + "/analysis.json"));
    QVERIFY(!fs::exists(ana + "/cbs-heatmap.png"));
  }

  /// The selector from the same two folders: leave-one-out figures, the file, and its use by
  /// `select` and `segment --selector`.
  void selectorEndToEnd() {
    const std::string sel = dir_ + "/selector.json";
    Run r = cli({"train-selector", q(dir_ + "/full"), q(dir_ + "/sci"), "--out", q(sel), "--max-sets", "2", "--classifier", "knn", "-k", "1"});
    QVERIFY2(r.code == 0, (r.out + r.err).c_str());
    QVERIFY2(q(r.out).contains("3 scenes") && q(r.out).contains("leave-one-out knn k=1") && q(r.out).contains("leave-one-out single"),
             r.out.c_str());
    const json j = readJsonFile(sel);
    QCOMPARE(j["format"].get<std::string>(), std::string("rasor-selector"));
    QVERIFY(j["candidates"].size() >= 2 && j["candidates"].size() <= 4);
    const json& loo = j["evaluation"]["leave_one_out"]["knn k=1"];
    QCOMPARE(loo["scenes"].size(), std::size_t(3));
    const double chosen = loo["mean_chosen"], oracle = loo["mean_oracle"];
    QVERIFY(chosen > 0 && chosen <= oracle + 1e-12);
    QCOMPARE(j["classifier"]["kind"].get<std::string>(), std::string("knn"));

    r = cli({"select", "--selector", q(sel), "-i", q(test::dataFile("mosd/learn/learn20.pcd")), "--json"});
    QVERIFY2(r.code == 0, r.err.c_str());
    const json choice = parseJson(r.out, "stdout");
    const std::string alg = choice["choice"]["algorithm"];
    QVERIFY2(alg == "cbs" || alg == "sci", alg.c_str());
    QCOMPARE(choice["features"].size(), std::size_t(12));

    const std::string out = dir_ + "/auto.pcd";
    r = cli({"segment", "--selector", q(sel), "-i", q(test::dataFile("mosd/learn/learn20.pcd")), "-o", q(out), "--json"});
    QVERIFY2(r.code == 0, r.err.c_str());
    const json seg = parseJson(r.out, "stdout");
    QCOMPARE(seg["algorithm"].get<std::string>(), alg);
    QCOMPARE(seg["parameter_set"].get<std::string>(), choice["choice"]["name"].get<std::string>());
    QVERIFY(seg["objects"].get<int>() >= 1);
    QVERIFY(fs::exists(out));

    // A library classifier through the CLI: the same seed gives the same classifier, `select`
    // reads the embedded model back; an unknown kind lists the kinds.
    const std::string svm = dir_ + "/selector-svm.json", svm2 = dir_ + "/selector-svm-2.json";
    for (const auto& path : {svm, svm2}) {
      r = cli({"train-selector", q(dir_ + "/full"), q(dir_ + "/sci"), "--out", q(path), "--max-sets", "2", "--classifier", "svm", "--seed", "3"});
      QVERIFY2(r.code == 0, (r.out + r.err).c_str());
      QVERIFY2(q(r.out).contains("leave-one-out svm"), r.out.c_str());
    }
    const json js = readJsonFile(svm);
    QCOMPARE(js["classifier"]["kind"].get<std::string>(), std::string("svm"));
    QCOMPARE(js["classifier"], readJsonFile(svm2)["classifier"]);
    r = cli({"select", "--selector", q(svm), "-i", q(test::dataFile("mosd/learn/learn20.pcd")), "--json"});
    QVERIFY2(r.code == 0, r.err.c_str());
    QVERIFY(parseJson(r.out, "stdout").contains("choice"));
    r = cli({"train-selector", q(dir_ + "/full"), q(dir_ + "/sci"), "--out", q(dir_ + "/none.json"), "--classifier", "perceptron"});
    QCOMPARE(r.code, 1);
    QVERIFY2(q(r.err).contains("perceptron") && q(r.err).contains("xgboost"), r.err.c_str());

    // Errors name the problem: both -a and --selector, a broken selector file.
    r = cli({"segment", "--selector", q(sel), "-a", "cbs", "-i", q(test::dataFile("mosd/learn/learn20.pcd")), "-o", q(out)});
    QCOMPARE(r.code, 1);
    QVERIFY2(q(r.err).contains("--algorithm/--selector"), r.err.c_str());
    std::ofstream(dir_ + "/broken.json") << "{\"format\": \"rasor-selector\", \"version\": 1";
    r = cli({"select", "--selector", q(dir_ + "/broken.json"), "-i", q(test::dataFile("mosd/learn/learn20.pcd"))});
    QCOMPARE(r.code, 1);
    QVERIFY2(q(r.err).contains("broken.json") && q(r.err).contains("JSON"), r.err.c_str());
  }
};

QTEST_GUILESS_MAIN(TestCliSweep)
#include "tst_cli_sweep.moc"
