// `rasor-cli sweep --mpi` under mpirun against the thread runner on the same definition: the
// stored scores are identical bit for bit, an MPI run resumes a thread run and the other way
// round, and a worker rank killed with SIGKILL loses nothing once the sweep is rerun.
#include <QElapsedTimer>
#include <QProcess>
#include <QStandardPaths>
#include <QtTest>

#include <cstring>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "common/testdata.h"
#include "core/experiments/store.h"
#include "core/experiments/sweep.h"

using namespace rasor;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

QString q(const std::string& s) { return QString::fromStdString(s); }

QProcessEnvironment mpiEnvironment() {
  auto env = QProcessEnvironment::systemEnvironment();
  // CI runs as root; OpenMPI refuses that unless told twice.
  env.insert("OMPI_ALLOW_RUN_AS_ROOT", "1");
  env.insert("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1");
  env.insert("OMPI_MCA_rmaps_base_oversubscribe", "1");
  return env;
}

struct Run {
  int code = -1;
  std::string out, err;
};

Run run(const QString& program, const QStringList& args, int timeout_ms = 120000) {
  QProcess p;
  p.setProcessEnvironment(mpiEnvironment());
  p.start(program, args);
  if (!p.waitForFinished(timeout_ms)) {
    p.kill();
    p.waitForFinished();
    return {-1, "", "timeout"};
  }
  return {p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -2, p.readAllStandardOutput().toStdString(),
          p.readAllStandardError().toStdString()};
}

std::size_t resultCount(const std::string& folder) {
  try {
    return ResultStore::load(folder).results.size();
  } catch (const Error&) {
    return 0;
  }
}

/// (set, scan) -> scores, compared by their bits.
std::map<std::pair<std::size_t, std::size_t>, std::vector<double>> scores(const std::string& folder) {
  std::map<std::pair<std::size_t, std::size_t>, std::vector<double>> m;
  for (const auto& r : ResultStore::load(folder).results) m[{r.set, r.scan}] = r.scores;
  return m;
}

bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

class TestCliSweepMpi : public QObject {
  Q_OBJECT
  std::string dir_, def_;
  QString mpirun_;
  std::size_t total_ = 0;

  Run mpi(const std::string& out, int ranks, const QStringList& extra = {}) {
    return run(mpirun_, QStringList{"-np", QString::number(ranks), "--oversubscribe", rasor::test::cliPath(), "sweep",
                                    q(def_), "--out", q(out), "--mpi"} +
                            extra);
  }
  Run threads(const std::string& out, const QStringList& extra = {}) {
    return run(rasor::test::cliPath(), QStringList{"sweep", q(def_), "--out", q(out), "--jobs", "2"} + extra);
  }
  void compareWithReference(const std::string& folder) {
    const auto a = scores(dir_ + "/threads"), b = scores(folder);
    QCOMPARE(b.size(), a.size());
    for (const auto& [key, v] : a) {
      QVERIFY2(b.count(key), qPrintable(QString("missing set %1 scan %2").arg(key.first).arg(key.second)));
      QVERIFY2(sameBits(v, b.at(key)), qPrintable(QString("scores differ at set %1 scan %2").arg(key.first).arg(key.second)));
    }
  }

 private slots:
  void initTestCase() {
    if (!sweepMpiAvailable()) QSKIP("this build has no MPI");
    mpirun_ = QStandardPaths::findExecutable("mpirun");
    if (mpirun_.isEmpty()) QSKIP("mpirun not found");
    RASOR_REQUIRE_DATA("mosd/learn/learn40.pcd");
    dir_ = test::outputPath("cli_sweep_mpi");
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // 40 sets x 3 real scans: a few seconds, long enough to kill a rank half-way.
    const json def = {{"name", "mpi-test"},
                      {"algorithm", "cbs"},
                      {"grid", {{"point_color_threshold", {10, 14, 18, 22, 26, 30, 34, 38}},
                                {"distance", {{"min", 0.008}, {"max", 0.016}, {"step", 0.002}}}}},
                      {"scenes", {test::dataFile("mosd/learn/learn0.pcd"), test::dataFile("mosd/learn/learn20.pcd"),
                                  test::dataFile("mosd/learn/learn40.pcd")}},
                      {"scores", {"overlap_f", "percent75", "boundary_f"}}};
    total_ = 40 * 3;
    def_ = dir_ + "/def.json";
    std::ofstream(def_) << def.dump(2);
    const Run r = threads(dir_ + "/threads");
    QVERIFY2(r.code == 0, r.err.c_str());
    QCOMPARE(resultCount(dir_ + "/threads"), total_);
  }

  void identicalToThreads() {
    const Run r = mpi(dir_ + "/mpi", 3);
    QVERIFY2(r.code == 0, (r.out + r.err).c_str());
    QVERIFY2(q(r.out).contains(QString("ran %1 experiments").arg(total_)) && q(r.out).contains("MPI: 3 ranks"),
             r.out.c_str());
    compareWithReference(dir_ + "/mpi");
  }

  void resumesBothWays() {
    Run r = mpi(dir_ + "/mpi-then-threads", 3, {"--limit", "10"});
    QVERIFY2(r.code == 0, (r.out + r.err).c_str());
    QCOMPARE(resultCount(dir_ + "/mpi-then-threads"), std::size_t(10));
    r = threads(dir_ + "/mpi-then-threads");
    QVERIFY2(r.code == 0 && q(r.out).contains(QString("ran %1 experiments (0 failed), skipped 10").arg(total_ - 10)),
             (r.out + r.err).c_str());
    compareWithReference(dir_ + "/mpi-then-threads");

    r = threads(dir_ + "/threads-then-mpi", {"--limit", "10"});
    QVERIFY2(r.code == 0, r.err.c_str());
    r = mpi(dir_ + "/threads-then-mpi", 3);
    QVERIFY2(r.code == 0 && q(r.out).contains(QString("ran %1 experiments (0 failed), skipped 10").arg(total_ - 10)),
             (r.out + r.err).c_str());
    compareWithReference(dir_ + "/threads-then-mpi");
  }

  void killedRankLosesNothing() {
    const std::string out = dir_ + "/killed";
    QProcess p;
    p.setProcessEnvironment(mpiEnvironment());
    // Two workers on one definition, one of them killed once results are committed.
    p.start(mpirun_, {"-np", "3", "--oversubscribe", rasor::test::cliPath(), "sweep", q(def_), "--out", q(out), "--mpi"});
    QVERIFY(p.waitForStarted());
    QElapsedTimer t;
    t.start();
    while (resultCount(out) < 4 && t.elapsed() < 60000 && p.state() == QProcess::Running) QTest::qWait(20);
    QVERIFY2(p.state() == QProcess::Running, "the MPI sweep finished before a rank could be killed");
    // The ranks are mpirun's children; kill the youngest (a worker, not rank 0 which started first).
    std::vector<int> children;
    for (const auto& e : fs::directory_iterator("/proc")) {
      const std::string name = e.path().filename().string();
      if (name.find_first_not_of("0123456789") != std::string::npos) continue;
      std::ifstream stat(e.path() / "stat");
      std::string pid, comm, state;
      long long ppid = 0;
      stat >> pid >> comm >> state >> ppid;
      if (ppid == p.processId() && comm.find("rasor-cli") != std::string::npos) children.push_back(std::stoi(pid));
    }
    QVERIFY2(children.size() == 3, qPrintable(QString("found %1 ranks").arg(children.size())));
    std::sort(children.begin(), children.end());
    ::kill(children.back(), SIGKILL);
    QVERIFY(p.waitForFinished(60000));
    QVERIFY(p.exitCode() != 0 || p.exitStatus() != QProcess::NormalExit);  // the job went down with its rank
    const std::size_t kept = resultCount(out);
    QVERIFY2(kept >= 4, qPrintable(QString::number(kept)));

    const Run r = mpi(out, 3);
    QVERIFY2(r.code == 0, (r.out + r.err).c_str());
    QCOMPARE(resultCount(out), total_);
    compareWithReference(out);
  }
};

QTEST_GUILESS_MAIN(TestCliSweepMpi)
#include "tst_cli_sweep_mpi.moc"
