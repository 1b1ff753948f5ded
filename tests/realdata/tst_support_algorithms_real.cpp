// `lccp` and `sci` with their default parameters on mOSD learn scans of every category: minimum
// overlap F per scan, and the table always support, never an object. Thresholds sit a few points
// below what the defaults measured when they were chosen:
//   lccp: learn0 0.993, learn20 0.971, learn26 0.993, learn36 0.904 (a bowl, whose concave inside
//         LCCP shatters into fragments), learn40 0.956; every object detected (%75 = 1). With
//         RASOR's own supervoxels (issue 13): 0.988, 0.967, 0.994, 0.903, 0.963; with rule 0
//         (support first, issue 13): 0.988, 0.974, 0.995, 0.958, 0.965.
//   sci:  learn0 0.988, learn10 0.989, learn18 0.901, learn22 0.748, learn27 0.959, learn31 0.980,
//         learn36 0.727, learn42 0.956 (mean 0.906); stacked boxes seen from the side and the bowl
//         are where Scene Interpretation is weakest.
#include <QtTest>

#include "common/testdata.h"
#include "core/io/scan.h"
#include "core/scoring/metrics.h"
#include "core/segmentation/segmenter.h"

using namespace rasor;

class TestSupportAlgorithmsReal : public QObject {
  Q_OBJECT
 private slots:
  void learnScans_data() {
    QTest::addColumn<QString>("algorithm");
    QTest::addColumn<QString>("file");
    QTest::addColumn<double>("min_f");
    QTest::addColumn<bool>("all_detected");
    QTest::newRow("lccp learn0 boxes") << "lccp" << "mosd/learn/learn0.pcd" << 0.95 << true;
    QTest::newRow("lccp learn20 stacked") << "lccp" << "mosd/learn/learn20.pcd" << 0.93 << true;
    QTest::newRow("lccp learn26 occluded") << "lccp" << "mosd/learn/learn26.pcd" << 0.95 << true;
    QTest::newRow("lccp learn36 bowl+pots") << "lccp" << "mosd/learn/learn36.pcd" << 0.85 << true;
    QTest::newRow("lccp learn40 cylindric") << "lccp" << "mosd/learn/learn40.pcd" << 0.91 << true;
    QTest::newRow("sci learn0 boxes") << "sci" << "mosd/learn/learn0.pcd" << 0.95 << false;
    QTest::newRow("sci learn10 boxes") << "sci" << "mosd/learn/learn10.pcd" << 0.95 << false;
    QTest::newRow("sci learn18 stacked") << "sci" << "mosd/learn/learn18.pcd" << 0.86 << false;
    QTest::newRow("sci learn22 stacked") << "sci" << "mosd/learn/learn22.pcd" << 0.70 << false;
    QTest::newRow("sci learn27 occluded") << "sci" << "mosd/learn/learn27.pcd" << 0.92 << false;
    QTest::newRow("sci learn31 occluded") << "sci" << "mosd/learn/learn31.pcd" << 0.94 << false;
    QTest::newRow("sci learn36 bowl+pots") << "sci" << "mosd/learn/learn36.pcd" << 0.68 << false;
    QTest::newRow("sci learn42 cylindric") << "sci" << "mosd/learn/learn42.pcd" << 0.92 << false;
  }
  void learnScans() {
    QFETCH(QString, algorithm);
    QFETCH(QString, file);
    QFETCH(double, min_f);
    QFETCH(bool, all_detected);
    RASOR_REQUIRE_DATA(file);
    const Scan scan = loadScan(test::dataFile(file));
    const Segmenter& s = SegmenterRegistry::instance().get(algorithm.toStdString());
    const Segmentation r = s.segment(scan, s.defaults(), nullptr);
    QCOMPARE(r.labels.size(), scan.size());
    const auto m = evaluateSegmentation(scan.groundTruthObjects(), r.labels, r.width, r.height);
    qInfo("%s %s: overlap F %.3f, %%75 %.3f, %d GT / %d predicted, %.0f ms", qPrintable(algorithm), qPrintable(file),
          m.overlap_f, m.percent75, int(m.gt_objects), int(m.predicted_objects), r.totalMs());
    QVERIFY2(m.overlap_f >= min_f, qPrintable(QString("overlap F %1 < %2").arg(m.overlap_f).arg(min_f)));
    if (all_detected) QCOMPARE(m.percent75, 1.0);
    // The table is found as support, never returned as an object candidate.
    QVERIFY(!r.diagnostics.planes.empty());
    std::size_t table = 0, table_as_object = 0;
    for (std::size_t i = 0; i < scan.size(); ++i)
      if (scan.gt_labels[i] >= 1 && scan.gt_labels[i] <= 9) {
        ++table;
        table_as_object += r.labels[i] ? 1 : 0;
      }
    QVERIFY2(table_as_object * 50 < table, qPrintable(QString("%1 of %2 table points are objects").arg(table_as_object).arg(table)));
  }

  /// lccp's rule 0 takes the dominant plane's interior as support before the supervoxels grow.
  /// learn25's two flat boxes lie on the table: within the support margin (1.5 cm), a tilted
  /// RANSAC slab holds the table and their tops, so the plane needs its own, tighter distance.
  /// Measured: F 0.978 with 0.8 cm (0.978 without rule 0), 0.513 with 1.5 cm.
  void lccpSupportFirstKeepsFlatBoxes() {
    RASOR_REQUIRE_DATA("mosd/learn/learn25.pcd");
    const Scan scan = loadScan(test::dataFile("mosd/learn/learn25.pcd"));
    const Segmenter& s = SegmenterRegistry::instance().get("lccp");
    auto f = [&](const char* setting) {
      ParameterSet p = s.defaults();
      if (setting) p.assign(s.schema(), setting);
      const Segmentation r = s.segment(scan, p, nullptr);
      return evaluateSegmentation(scan.groundTruthObjects(), r.labels, r.width, r.height).overlap_f;
    };
    const double on = f(nullptr), off = f("support_first=false"), slab = f("support_first_distance=0.015");
    qInfo("learn25 lccp: F %.3f, without rule 0 %.3f, with a 1.5 cm plane %.3f", on, off, slab);
    QVERIFY2(on >= off - 0.01 && on > 0.95, qPrintable(QString("F %1, without rule 0 %2").arg(on).arg(off)));
    QVERIFY2(slab < on - 0.2, qPrintable(QString("a 1.5 cm plane kept F %1: the test lost its point").arg(slab)));
  }
};

QTEST_APPLESS_MAIN(TestSupportAlgorithmsReal)
#include "tst_support_algorithms_real.moc"
