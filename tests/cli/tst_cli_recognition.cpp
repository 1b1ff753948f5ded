// rasor-cli train / recognize / score / bench-recognition end to end on a coarse virtual
// turntable (two objects, every 60 deg at 40 deg elevation), and one-line errors for bad models.
#include <QProcess>
#include <QtTest>

#include <filesystem>
#include <fstream>

#include "common/cli_runner.h"
#include "common/testdata.h"
#include "core/common/json.h"

namespace fs = std::filesystem;

namespace {
using rasor::test::Run;
using rasor::test::cli;

QString out(const char* name) { return QString::fromStdString(rasor::test::outputPath(QString("cli_recog_") + name)); }
}  // namespace

class TestCliRecognition : public QObject {
  Q_OBJECT
  QString pringles_, pfanner_, model_;

 private slots:
  void initTestCase() {
    pringles_ = out("PRINGLES");
    pfanner_ = out("PFANNER");
    for (const auto& [obj, dir] : {std::pair{"PRINGLES", pringles_}, std::pair{"PFANNER", pfanner_}}) {
      fs::remove_all(dir.toStdString());
      const Run r = cli({"synth-turntable", obj, "--out", dir, "--step-deg", "60", "--elevations", "40"});
      QVERIFY2(r.code == 0, qPrintable(r.err));
    }
  }

  void train() {
    model_ = out("model.vfh");
    const Run r = cli({"train", "--views", pringles_, pfanner_, "--out", model_});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.out.contains("12 descriptors of 2 objects"), qPrintable(r.out));
    QVERIFY(r.out.contains("PRINGLES 6") && r.out.contains("PFANNER 6"));
    QVERIFY(fs::file_size(model_.toStdString()) > 12 * 308 * 4);
  }

  void recognizeSegmentedView() {
    const QString view = pringles_ + "/view_0002.pcd", labels = out("labels.pcd");
    const Run s = cli({"segment", "-a", "euclidean", "-i", view, "-o", labels});
    QVERIFY2(s.code == 0, qPrintable(s.err));
    const Run r = cli({"recognize", "--model", model_, "--input", view, "--labels", labels, "--json"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const auto j = rasor::parseJson(r.out.toStdString(), "stdout");
    QVERIFY(!j["segments"].empty());
    bool found = false;
    double prev = -1e9;
    for (const auto& seg : j["segments"]) {
      for (const char* key : {"label", "name", "known", "q", "confidence", "centroid", "phi_deg", "theta_deg"}) QVERIFY2(seg.contains(key), key);
      const double az = seg["centroid"][0].get<double>() / seg["centroid"][2].get<double>();
      QVERIFY(az >= prev);  // left to right
      prev = az;
      if (seg["known"].get<bool>() && seg["name"] == "PRINGLES") {
        found = true;
        QVERIFY(seg["q"].get<double>() >= 1.0);
        QCOMPARE(seg["theta_deg"].get<double>(), 40.0);
      }
    }
    QVERIFY2(found, r.out.toUtf8().constData());
    const Run t = cli({"recognize", "--model", model_, "--input", view, "--labels", labels});
    QCOMPARE(t.code, 0);
    QVERIFY(t.out.contains("PRINGLES"));
  }

  void scoreLabelsAndAlgorithm() {
    const QString view = pringles_ + "/view_0002.pcd", labels = out("labels.pcd"), dir = out("scores");
    fs::remove_all(dir.toStdString());
    const Run a = cli({"score", "--model", model_, "--input", view, "--labels", labels, "--annotation", "PRINGLES", "--json"});
    QVERIFY2(a.code == 0, qPrintable(a.err));
    const auto ja = rasor::parseJson(a.out.toStdString(), "stdout");
    const double s1 = ja[0]["mean"].get<double>();
    QVERIFY(s1 > 0.0 && s1 <= 1.0);
    // An annotation naming an object that is not there scores 0.
    const Run w = cli({"score", "--model", model_, "--input", view, "--labels", labels, "--annotation", "KAFFEEKANNE", "--json"});
    QCOMPARE(rasor::parseJson(w.out.toStdString(), "stdout")[0]["mean"].get<double>(), 0.0);
    // Segment-recognise-score every scan of a folder (two scans) with per-scan score file.
    const Run b = cli({"score", "--model", model_, "--input", pringles_, "-a", "euclidean", "--scans", "2", "--annotation", "PRINGLES", "--out", dir});
    QVERIFY2(b.code == 0, qPrintable(b.err));
    QVERIFY2(b.out.contains("mean score"), qPrintable(b.out));
    const auto files = std::vector<fs::path>(fs::directory_iterator(dir.toStdString()), fs::directory_iterator());
    QCOMPARE(files.size(), std::size_t(1));
    std::ifstream f(files[0]);
    std::string line;
    int lines = 0;
    while (std::getline(f, line))
      if (!line.empty() && line[0] != '#') ++lines;
    QCOMPARE(lines, 2);
    // Neither or both of --labels / --algorithm: one-line error.
    const Run e = cli({"score", "--model", model_, "--input", view});
    QCOMPARE(e.code, 1);
    QVERIFY(e.err.contains("--labels/--algorithm"));
  }

  /// `segment --refine`: the recursive segmentation's summary; a known object is not refined.
  void segmentRefine() {
    const QString view = pringles_ + "/view_0002.pcd", labels = out("refined.pcd");
    Run r = cli({"segment", "-a", "euclidean", "--refine", "euclidean", "--model", model_, "-i", view, "-o", labels, "--json"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const auto j = rasor::parseJson(r.out.toStdString(), "stdout");
    QVERIFY(j.contains("recursive"));
    QCOMPARE(j["recursive"]["recognised"].size(), j["objects"].get<std::size_t>());
    QVERIFY(j["recursive"]["splits"].get<int>() <= j["recursive"]["attempts"].get<int>());
    QCOMPARE(j["recursive"]["joins"].get<int>(), 0);  // one object: nothing to join
    bool pringles = false;
    for (const auto& n : j["recursive"]["recognised"]) pringles = pringles || n == "PRINGLES";
    QVERIFY2(pringles, r.out.toUtf8().constData());
    QVERIFY(fs::exists(labels.toStdString()));
    r = cli({"segment", "-a", "euclidean", "--refine", "euclidean", "--model", model_, "--no-join", "-i", view, "-o", labels, "--json"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QCOMPARE(rasor::parseJson(r.out.toStdString(), "stdout")["recursive"]["joins"].get<int>(), 0);
    r = cli({"segment", "-a", "euclidean", "--refine", "euclidean", "-i", view, "-o", labels});
    QCOMPARE(r.code, 1);
    QVERIFY2(r.err.contains("--model"), qPrintable(r.err));
  }

  void badModelFiles() {
    const QString bad = out("bad.vfh");
    {
      std::ofstream f(bad.toStdString());
      f << "not a model at all";
    }
    const QString view = pringles_ + "/view_0002.pcd", labels = out("labels.pcd");
    const Run r = cli({"recognize", "--model", bad, "--input", view, "--labels", labels});
    QCOMPARE(r.code, 1);
    QCOMPARE(r.err.trimmed().split('\n').size(), 1);
    QVERIFY2(r.err.contains(bad) && r.err.contains("not a RASOR VFH model"), qPrintable(r.err));
    // Truncated copy of a real model.
    std::ifstream in(model_.toStdString(), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    const QString cut = out("cut.vfh");
    std::ofstream(cut.toStdString(), std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() - 500));
    const Run t = cli({"recognize", "--model", cut, "--input", view, "--labels", labels});
    QCOMPARE(t.code, 1);
    QVERIFY2(t.err.contains(cut) && t.err.contains("truncated"), qPrintable(t.err));
  }

  void benchTiny() {
    const Run r = cli({"bench-recognition", "--known", "PRINGLES,PFANNER", "--unknown", "MUG", "--step-deg", "90", "--elevations", "40",
                       "--unknown-step-deg", "180", "--json"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const auto j = rasor::parseJson(r.out.toStdString(), "stdout");
    QCOMPARE(j["model_descriptors"].get<int>(), 8);
    QCOMPARE(j["heldout_views"].get<int>(), 4);
    QCOMPARE(j["unknown_views"].get<int>(), 2);
    QVERIFY(j["ms_per_segment_median"].get<double>() > 0.0);
  }
};

QTEST_APPLESS_MAIN(TestCliRecognition)
#include "tst_cli_recognition.moc"
