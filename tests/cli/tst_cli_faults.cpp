// Fault tests of every rasor-cli writer: a full disk (a 2 MB tmpfs, mounted when the test runs
// as root; skipped with a message otherwise) must give one clear line naming the target, a
// non-zero exit code and no half, empty or temporary file; SIGKILL during a write must never
// leave a half file under the target's name.
#include <signal.h>
#include <sys/mount.h>
#include <unistd.h>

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
#include "core/io/scan.h"
#include "core/selection/scene_features.h"

namespace fs = std::filesystem;
using namespace rasor;
using test::cli;
using test::Run;

namespace {

QString q(const std::string& s) { return QString::fromStdString(s); }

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
  std::string scene_, scan_, model_, labels_, params_;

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
  /// The checks shared by every full-disk case.
  void expectCleanFailure(const Run& r, const fs::path& target) {
    QVERIFY2(r.code == 3, qPrintable(QString("exit %1, stderr: %2").arg(r.code).arg(r.err)));
    const QString err = r.err.trimmed();
    QVERIFY2(!err.contains('\n') && !err.contains('\r'), qPrintable(err));
    QVERIFY2(err.startsWith("rasor-cli: "), qPrintable(err));
    QVERIFY2(err.contains("No space left on device"), qPrintable(err));
    QVERIFY2(err.contains(q(target.filename().string())), qPrintable(err));
    QVERIFY2(!err.contains("internal error"), qPrintable(err));
    QVERIFY2(!fs::exists(target) || fs::is_directory(target), qPrintable(q(target.string()) + " exists after a failed write"));
    const QStringList bad = leftovers(mnt_);
    QVERIFY2(bad.isEmpty(), qPrintable(bad.join(", ")));
  }

 private slots:
  void initTestCase() {
    dir_ = test::outputPath("cli_faults");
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
    std::ofstream(params_) << R"({"algorithm": "euclidean", "name": "p", "params": {}})";

    mnt_ = dir_ / "full";
    fs::create_directories(mnt_);
    if (geteuid() != 0) return;
    mounted_ = ::mount("tmpfs", mnt_.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, "size=2m") == 0;
  }
  void cleanupTestCase() {
    if (mounted_) ::umount2(mnt_.c_str(), MNT_DETACH);
  }
  void init() {
    if (std::string(QTest::currentTestFunction()) == "killDuringSegment") return;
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
  }
  void sweepOnFullDisk() {
    fill(8 * 1024);
    const std::string def = (dir_ / "sweep.json").string();
    std::ofstream(def) << R"({"algorithm": "euclidean", "grid": {"cluster_tolerance": [0.02, 0.03]}, "scenes": [")" << scan_ << R"("]})";
    const Run r = cli({"sweep", q(def), "--out", q((mnt_ / "sweep").string()), "-q"});
    QVERIFY2(r.code == 3 || r.code == 1, qPrintable(r.err));
    const QString err = r.err.trimmed();
    QVERIFY2(!err.contains('\n'), qPrintable(err));
    QVERIFY2(!err.contains("internal error"), qPrintable(err));
    QVERIFY2(err.contains("sweep"), qPrintable(err));
  }

  /// SIGKILL at random moments of `segment`: the target is absent or a complete, loadable scan.
  void killDuringSegment() {
    const fs::path target = dir_ / "killed.pcd";
    std::mt19937 rng(5);
    int complete = 0, absent = 0;
    for (int k = 0; k < 8; ++k) {
      fs::remove(target);
      QProcess p;
      p.start(test::cliPath(), {"segment", "-a", "euclidean", "-i", q(scan_), "-o", q(target.string())});
      QVERIFY(p.waitForStarted());
      QTest::qWait(static_cast<int>(rng() % 400));
      ::kill(static_cast<pid_t>(p.processId()), SIGKILL);
      p.waitForFinished();
      if (!fs::exists(target)) {
        ++absent;
        continue;
      }
      const Scan s = loadScan(target.string());  // throws (fails the test) on a half file
      QCOMPARE(s.size(), std::size_t(640 * 480));
      ++complete;
    }
    QCOMPARE(complete + absent, 8);
  }
};

QTEST_GUILESS_MAIN(TestCliFaults)
#include "tst_cli_faults.moc"
