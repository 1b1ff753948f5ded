// `rasor-cli crossval` on a small subset of mOSD learn (two scans per category, cheap methods):
// the JSON report has the four category folds with their sizes, the mean is the scan-weighted
// mean of the folds, auto's chooser file can be written and used by `segment -a auto`; bad
// options give one clear error.
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QtTest>

#include <QDir>
#include <QFile>

#include <cmath>

#include "common/cli_runner.h"
#include "common/testdata.h"
#include "core/common/build_info.h"

using namespace rasor::test;

class TestCliCrossval : public QObject {
  Q_OBJECT
 private slots:
  void smallProtocolReportsEveryFold() {
    RASOR_REQUIRE_DATA("mosd/learn/learn44.pcd");
    const QString learn = dataRoot() + "/mosd/learn";
    const QString json = QString::fromStdString(outputPath("crossval-small.json"));
    const QString chooser = QString::fromStdString(outputPath("crossval-chooser.json"));
    const Run r = cli({"crossval", "--input", learn, "--per-category", "2", "--methods", "euclidean,cbs,auto,auto-single",
                       "--candidates", "euclidean,cbs,cbs-generic-1", "--jobs", "2", "--out", json, "--write-chooser",
                       chooser});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.err.contains("crossval: ["), "no progress on stderr");
    QVERIFY2(r.out.contains("boxes (2)") && r.out.contains("cylindric (2)"), qPrintable(r.out));
    QFile f(json);
    QVERIFY(f.open(QIODevice::ReadOnly));
    const QJsonObject report = QJsonDocument::fromJson(f.readAll()).object();
    QCOMPARE(report["learn_scans"].toInt(), 8);
    const QJsonArray methods = report["methods"].toArray();
    QCOMPARE(methods.size(), 4);
    for (const auto& mv : methods) {
      const QJsonObject m = mv.toObject();
      const QJsonArray folds = m["folds"].toArray();
      QCOMPARE(folds.size(), 4);
      QStringList cats;
      double weighted = 0;
      int scans = 0;
      for (const auto& fv : folds) {
        const QJsonObject fold = fv.toObject();
        cats << fold["category"].toString();
        QCOMPARE(fold["scans"].toInt(), 2);
        const double fscore = fold["overlap_f"].toDouble();
        QVERIFY(fscore >= 0 && fscore <= 1);
        QVERIFY(!fold["choice"].toString().isEmpty());
        weighted += fscore * fold["scans"].toInt();
        scans += fold["scans"].toInt();
      }
      QCOMPARE(cats, QStringList({"boxes", "stacked", "occluded", "cylindric"}));
      QVERIFY(std::abs(m["overlap_f"].toDouble() - weighted / scans) < 1e-9);
    }
    // A fixed algorithm's choice is one of its own sets.
    for (const auto& fv : methods[1].toObject()["folds"].toArray())
      QVERIFY(fv.toObject()["choice"].toString().startsWith("cbs"));

    // The chooser fitted on all eight scans is written for shipping.
    QFile c(chooser);
    QVERIFY(c.open(QIODevice::ReadOnly));
    const QJsonObject cj = QJsonDocument::fromJson(c.readAll()).object();
    QCOMPARE(cj["format"].toString(), QString("rasor-auto-chooser"));
    QCOMPARE(cj["candidates"].toArray().size(), 3);
  }

  /// --scenes: every method's F on the generated scans is in the report, one per scan, and the
  /// scenes figure is their mean (one scene, two scans here).
  void scenesReportEveryScan() {
    RASOR_REQUIRE_DATA("mosd/learn/learn44.pcd");
    const QString dir = QString::fromStdString(outputPath("crossval-scenes"));
    QDir(dir).removeRecursively();
    QVERIFY(QDir().mkpath(dir + "/tabletop"));
    QVERIFY(QFile::copy(QString::fromStdString(rasor::sourceDir() + "/scenes/tabletop/default.json"), dir + "/tabletop/default.json"));
    const QString json = QString::fromStdString(outputPath("crossval-scenes.json"));
    const Run r = cli({"crossval", "--input", dataRoot() + "/mosd/learn", "--per-category", "1", "--methods", "euclidean,cbs",
                       "--scenes", "--scenes-dir", dir, "--scene-scans", "2", "--jobs", "2", "--out", json});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QFile f(json);
    QVERIFY(f.open(QIODevice::ReadOnly));
    const QJsonObject report = QJsonDocument::fromJson(f.readAll()).object();
    QCOMPARE(report["scene_scans"].toInt(), 2);
    QCOMPARE(report["generated_scans"].toArray().size(), 2);
    for (const auto& mv : report["methods"].toArray()) {
      const QJsonObject scenes = mv.toObject()["scenes"].toObject();
      const QJsonArray per_scan = scenes["per_scan"].toArray();
      QCOMPARE(per_scan.size(), 2);
      const double mean = (per_scan[0].toDouble() + per_scan[1].toDouble()) / 2;
      QVERIFY(per_scan[0].toDouble() > 0.5);  // the default tabletop is easy for both
      QVERIFY(std::abs(scenes["overlap_f"].toDouble() - mean) < 1e-9);
    }
  }

  void badOptionsGiveClearErrors() {
    Run r = cli({"crossval", "--input", "/no/such/folder"});
    QVERIFY(r.code != 0);
    QVERIFY2(r.err.contains("/no/such/folder") && r.err.count('\n') == 1, qPrintable(r.err));
    RASOR_REQUIRE_DATA("mosd/learn/learn0.pcd");
    r = cli({"crossval", "--input", dataRoot() + "/mosd/learn", "--methods", "cbs,bogus"});
    QVERIFY(r.code != 0);
    QVERIFY2(r.err.contains("bogus") && r.err.contains("auto"), qPrintable(r.err));
    r = cli({"crossval", "--input", dataRoot() + "/mosd/learn", "--candidates", "no-such-set"});
    QVERIFY(r.code != 0);
    QVERIFY2(r.err.contains("no-such-set"), qPrintable(r.err));
    // A folder without learn scans of every category.
    r = cli({"crossval", "--input", QString::fromStdString(outputPath(""))});
    QVERIFY(r.code != 0);
    QVERIFY2(r.err.contains("category"), qPrintable(r.err));
  }
};

QTEST_GUILESS_MAIN(TestCliCrossval)
#include "tst_cli_crossval.moc"
