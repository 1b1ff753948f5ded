// Fault tests of every rasor-cli writer: a full disk (a 2 MB tmpfs, mounted when the test runs
// as root; skipped with a message otherwise) must give one clear line naming the target, a
// non-zero exit code and no half, empty or temporary file; SIGKILL during a write must never
// leave a half file under the target's name.
#include <signal.h>
#include <sys/mount.h>
#include <unistd.h>

#include <QElapsedTimer>
#include <QProcess>
#include <QtTest>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "common/cli_runner.h"
#include "common/testdata.h"
#include "core/common/build_info.h"
#include "core/common/error.h"
#include "core/experiments/store.h"
#include "core/io/scan.h"
#include "core/io/scene.h"
#include "core/recognition/model.h"
#include "core/segmentation/segmenter.h"
#include "core/selection/scene_features.h"

namespace fs = std::filesystem;
using namespace rasor;
using test::cli;
using test::Run;

namespace {

QString q(const std::string& s) { return QString::fromStdString(s); }

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// A one-set sweep definition over `scan` (two tolerances of euclidean).
std::string sweepDefinition(const std::string& scan) {
  return nlohmann::json{{"algorithm", "euclidean"}, {"grid", {{"cluster_tolerance", {0.02, 0.03}}}}, {"scenes", {scan}}}.dump();
}

/// Files under `dir` that a failed write must not leave: temporaries and empty files.
QStringList leftovers(const fs::path& dir) {
  QStringList bad;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) break;
    if (!it->is_regular_file()) continue;
    const std::string name = it->path().filename().string();
    const bool temp = name.size() > 5 && (name.substr(name.size() - 5) == ".part" || name.substr(name.size() - 4) == ".tmp");
    if (temp || it->file_size() == 0) bad << q(it->path().string());
  }
  return bad;
}

}  // namespace

class TestCliFaults : public QObject {
  Q_OBJECT
  fs::path dir_, mnt_;
  bool mounted_ = false;
  std::string scene_, scan_, model_, labels_, params_, results_;

  /// Fills the tmpfs so that fewer than `free_bytes` remain.
  void fill(std::size_t free_bytes) {
    std::ofstream f(mnt_ / "filler", std::ios::binary | std::ios::app);
    std::string block(4096, 'x');
    while (f) {
      const auto space = fs::space(mnt_);
      if (space.available <= free_bytes) break;
      f.write(block.data(), static_cast<std::streamsize>(std::min<std::uintmax_t>(block.size(), space.available - free_bytes)));
      f.flush();
    }
  }
  void emptyMount() {
    for (const auto& e : fs::directory_iterator(mnt_)) fs::remove_all(e.path());
  }
  /// The checks shared by every full-disk case: exit 3, one line naming `named` (the target
  /// unless given), no target, no temporary or empty file anywhere on the tmpfs.
  void expectCleanFailure(const Run& r, const fs::path& target, const std::string& named = "") {
    QVERIFY2(r.code == 3, qPrintable(QString("exit %1, stderr: %2").arg(r.code).arg(r.err)));
    expectOneLine(r.err.trimmed(), named.empty() ? target.filename().string() : named);
    QVERIFY2(r.err.trimmed().startsWith("rasor-cli: "), qPrintable(r.err));
    QVERIFY2(!fs::exists(target) || fs::is_directory(target), qPrintable(q(target.string()) + " exists after a failed write"));
    expectNoLeftovers();
  }
  void expectOneLine(const QString& err, const std::string& named) {
    QVERIFY2(!err.contains('\n') && !err.contains('\r'), qPrintable(err));
    QVERIFY2(err.contains("No space left on device"), qPrintable(err));
    QVERIFY2(err.contains(q(named)), qPrintable(err + " does not name " + q(named)));
    QVERIFY2(!err.contains("internal error"), qPrintable(err));
  }
  void expectNoLeftovers() {
    const QStringList bad = leftovers(mnt_);
    QVERIFY2(bad.isEmpty(), qPrintable(bad.join(", ")));
  }
  /// An in-process save on the full tmpfs that replaces `target`: IoError naming it, the old
  /// content untouched.
  template <class Save>
  void expectSaveFailsKeepingOld(const fs::path& target, Save save) {
    const std::string before = readAll(target);
    QVERIFY(!before.empty());
    fill(0);
    try {
      save();
      QFAIL("save on a full disk did not fail");
    } catch (const IoError& e) {
      expectOneLine(QString::fromUtf8(e.what()), target.string());
    }
    QCOMPARE(readAll(target), before);
    expectNoLeftovers();
  }

 private slots:
  void initTestCase() {
    dir_ = test::outputPath("cli_faults");
    // A run that died before cleanupTestCase leaves its tmpfs mounted (remove_all would fail).
    if (geteuid() == 0) ::umount2((dir_ / "full").c_str(), MNT_DETACH);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // Inputs on the normal disk: one rendered scan with an annotated scene, a small model.
    const std::string src = rasor::sourceDir();
    Run r = cli({"synth", q(src + "/scenes/tabletop/default.json"), "--out", q((dir_ / "scene").string()), "--scans", "1"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    scene_ = (dir_ / "scene").string();
    scan_ = (dir_ / "scene" / "scan_000.pcd").string();
    r = cli({"synth-turntable", "PRINGLES", "--out", q((dir_ / "views").string()), "--step-deg", "90", "--elevations", "30"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    model_ = (dir_ / "model.vfh").string();
    r = cli({"train", "--views", q((dir_ / "views").string()), "--out", q(model_)});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    labels_ = (dir_ / "labels.pcd").string();
    r = cli({"segment", "-a", "euclidean", "-i", q(scan_), "-o", q(labels_)});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    params_ = (dir_ / "params.json").string();
    std::ofstream(params_) << nlohmann::json{{"algorithm", "euclidean"}, {"name", "p"}, {"params", nlohmann::json::object()}}.dump();
    // A small sweep results folder for train-selector.
    std::ofstream(dir_ / "sweep.json") << sweepDefinition(scan_);
    results_ = (dir_ / "results").string();
    r = cli({"sweep", q((dir_ / "sweep.json").string()), "--out", q(results_), "-q"});
    QVERIFY2(r.code == 0, qPrintable(r.err));

    mnt_ = dir_ / "full";
    fs::create_directories(mnt_);
    if (geteuid() != 0) return;
    mounted_ = ::mount("tmpfs", mnt_.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, "size=2m") == 0;
  }
  void cleanupTestCase() {
    if (mounted_) ::umount2(mnt_.c_str(), MNT_DETACH);
  }
  void init() {
    if (std::string(QTest::currentTestFunction()).rfind("killDuring", 0) == 0) return;
    if (!mounted_) QSKIP("cannot mount a 2 MB tmpfs (needs root and mount permission): full-disk cases skipped");
    emptyMount();
  }

  void segmentOnFullDisk() {
    fill(64 * 1024);  // the labelled scan is ~3 MB compressed: fails part-way
    const fs::path target = mnt_ / "seg.pcd";
    expectCleanFailure(cli({"segment", "-a", "euclidean", "-i", q(scan_), "-o", q(target.string())}), target);
  }
  void synthOnFullDisk() {
    fill(64 * 1024);
    const fs::path target = mnt_ / "scene";
    const Run r = cli({"synth", q(rasor::sourceDir() + "/scenes/tabletop/default.json"), "--out", q(target.string()), "--scans", "2"});
    QVERIFY2(r.code == 3, qPrintable(r.err));
    QVERIFY2(!r.err.trimmed().contains('\n'), qPrintable(r.err));
    QVERIFY2(r.err.contains("No space left on device"), qPrintable(r.err));
    QVERIFY(!fs::exists(target / "scene.json"));
    QVERIFY(leftovers(mnt_).isEmpty());
    // What is there is never taken for a complete scene.
    if (fs::exists(target)) {
      const Run info = cli({"info", q(target.string())});
      QVERIFY2(info.code != 0, qPrintable(info.out));
    }
  }
  void trainOnFullDisk() {
    fill(1024);
    const fs::path target = mnt_ / "model.vfh";
    expectCleanFailure(cli({"train", "--views", q((dir_ / "views").string()), "--out", q(target.string())}), target);
  }
  void selectWriteParamsOnFullDisk() {
    fill(0);
    const fs::path target = mnt_ / "chosen.json";
    const std::string sel = (dir_ / "selector.json").string();
    const nlohmann::json j = {{"format", "rasor-selector"},
                              {"version", 1},
                              {"score", "overlap_f"},
                              {"features", SceneFeatures::names()},
                              {"candidates", nlohmann::json::array({{{"algorithm", "euclidean"}, {"name", "e1"}, {"params", nlohmann::json::object()}}})},
                              {"classifier", {{"kind", "single"}, {"candidates", 1}, {"features", SceneFeatures::names().size()}, {"choice", 0}}}};
    std::ofstream(sel) << j.dump();
    expectCleanFailure(cli({"select", "--selector", q(sel), "-i", q(scan_), "--write-params", q(target.string())}), target);
  }
  void scoreOutOnFullDisk() {
    fs::create_directories(mnt_ / "scores");
    fill(0);
    const Run r = cli({"score", "--model", q(model_), "--input", q(scene_), "--labels", q(labels_), "--out", q((mnt_ / "scores").string())});
    QVERIFY2(r.code == 3, qPrintable(r.err));
    QVERIFY2(!r.err.trimmed().contains('\n'), qPrintable(r.err));
    QVERIFY2(r.err.contains("No space left on device") && r.err.contains(".score"), qPrintable(r.err));
    QVERIFY(fs::is_empty(mnt_ / "scores"));
    expectNoLeftovers();
  }
  /// No room for the results database: nothing is created at all.
  void sweepOnFullDisk() {
    fill(0);
    const fs::path target = mnt_ / "sweep";
    expectCleanFailure(cli({"sweep", q((dir_ / "sweep.json").string()), "--out", q(target.string()), "-q"}), target, "results.sqlite");
    QVERIFY2(!fs::exists(target), "results folder created on a full disk");
  }
  /// Room for the database but not for every result: the folder stays a valid store that a
  /// rerun with space resumes.
  void sweepFillsDiskPartWay() {
    fill(120 * 1024);
    const fs::path target = mnt_ / "sweep";
    const Run r = cli({"sweep", q((dir_ / "sweep.json").string()), "--out", q(target.string()), "-q"});
    if (r.code == 0) QSKIP("the sweep fitted into 120 kB; nothing to check");
    QVERIFY2(r.code == 3, qPrintable(r.err));
    expectOneLine(r.err.trimmed(), "results.sqlite");
    expectNoLeftovers();
    if (fs::exists(target / "results.sqlite")) {
      fs::remove(mnt_ / "filler");
      const Run again = cli({"sweep", q((dir_ / "sweep.json").string()), "--out", q(target.string()), "-q"});
      QVERIFY2(again.code == 0, qPrintable(again.err));
      QCOMPARE(ResultStore::load(target.string()).results.size(), std::size_t(2));
    }
  }
  void trainSelectorOnFullDisk() {
    fill(0);
    const fs::path target = mnt_ / "selector.json";
    expectCleanFailure(cli({"train-selector", q(results_), "--out", q(target.string())}), target);
  }
  /// The GUI's annotation save (saveSceneJson) replacing the scene.json of a folder.
  void annotationSaveOnFullDisk() {
    const fs::path folder = mnt_ / "scene";
    fs::create_directories(folder);
    fs::copy_file(fs::path(scene_) / "scene.json", folder / "scene.json");
    Scene s = openScene(scene_);
    s.name = "renamed";
    expectSaveFailsKeepingOld(folder / "scene.json", [&] { saveSceneJson(s, folder.string()); });
  }
  /// The GUI's parameter-set save (ParameterSet::save) replacing a set file.
  void parameterSetSaveOnFullDisk() {
    const fs::path target = mnt_ / "set.json";
    fs::copy_file(params_, target);
    const ParameterSet set = loadParameterSetFile(params_);
    expectSaveFailsKeepingOld(target, [&] { set.save(target.string()); });
  }

  /// SIGKILL at random moments of `segment`: the target is absent or a complete, loadable scan.
  void killDuringSegment() {
    const fs::path target = dir_ / "killed.pcd";
    killAtRandom({"segment", "-a", "euclidean", "-i", q(scan_), "-o", q(target.string())}, target, 10, [&] {
      const Scan s = loadScan(target.string());  // throws (fails the test) on a half file
      QCOMPARE(s.size(), std::size_t(640 * 480));
    });
  }
  /// SIGKILL during `train`: the model is absent or loads.
  void killDuringTrain() {
    const fs::path target = dir_ / "killed.vfh";
    killAtRandom({"train", "--views", q((dir_ / "views").string()), "--out", q(target.string())}, target, 6, [&] {
      const VfhModel m = VfhModel::load(target.string());
      QVERIFY(!m.histograms.empty());
    });
  }
  /// SIGKILL during `synth`: the folder is absent, refused by `info`, or a complete scene.
  void killDuringSynth() {
    const fs::path target = dir_ / "killed_scene";
    killAtRandom({"synth", q(rasor::sourceDir() + "/scenes/tabletop/default.json"), "--out", q(target.string()), "--scans", "2"},
                 target, 6, [&] {
                   const Run info = cli({"info", q(target.string())});
                   if (fs::exists(target / "scene.json")) {
                     QVERIFY2(info.code == 0, qPrintable(info.err));
                     QCOMPARE(openScene(target.string()).scanCount(), std::size_t(2));
                   } else {
                     QVERIFY2(info.code != 0, qPrintable(info.out));
                   }
                 });
  }

 private:
  /// Times one whole run of `args`, then starts it `times` times more and kills each run with
  /// SIGKILL at a random moment of that span (so some kills land while the output is written);
  /// calls `check` whenever `target` exists afterwards.
  template <class Check>
  void killAtRandom(const QStringList& args, const fs::path& target, int times, Check check) {
    fs::remove_all(target);
    QElapsedTimer whole;
    whole.start();
    const Run full = cli(args);
    const qint64 span = std::max<qint64>(whole.elapsed(), 50);
    QVERIFY2(full.code == 0, qPrintable(full.err));
    std::mt19937 rng(5);
    int present = 0;
    for (int k = 0; k < times; ++k) {
      fs::remove_all(target);
      QProcess p;
      p.start(test::cliPath(), args);
      QVERIFY(p.waitForStarted());
      const auto pid = static_cast<pid_t>(p.processId());
      QVERIFY(pid > 0);
      QTest::qWait(static_cast<int>(rng() % static_cast<unsigned>(span)));
      // Only a run still going is killed: processId() is 0 once it has finished, and kill(0, ...)
      // would kill this test's whole process group (ctest and make with it).
      if (p.state() != QProcess::NotRunning) ::kill(pid, SIGKILL);
      p.waitForFinished();
      // Temporaries are unnamed until complete (O_TMPFILE), so even a kill leaves none.
      QStringList temps;
      for (const auto& e : fs::directory_iterator(target.parent_path()))
        if (e.path().extension() == ".part" || e.path().extension() == ".tmp") temps << q(e.path().string());
      if (fs::is_directory(target))
        for (const auto& e : fs::recursive_directory_iterator(target))
          if (e.path().extension() == ".part" || e.path().extension() == ".tmp") temps << q(e.path().string());
      QVERIFY2(temps.isEmpty(), qPrintable("left after SIGKILL: " + temps.join(", ")));
      if (fs::exists(target)) {
        ++present;
        check();
      }
      if (QTest::currentTestFailed()) return;
    }
    qInfo("%s: %d kills within %lld ms, target present after %d", qPrintable(args.front()), times, span, present);
  }
};

QTEST_GUILESS_MAIN(TestCliFaults)
#include "tst_cli_faults.moc"
