// `sci` with its default parameters on a few mOSD learn scans of every category. Thresholds sit a
// few points below what the defaults measured (learn0 0.988, learn10 0.989, learn18 0.901,
// learn22 0.748, learn27 0.959, learn31 0.980, learn36 0.727, learn42 0.956; mean 0.906). Stacked
// boxes seen from the side and the bowl are where Scene Interpretation is weakest.
#include <QtTest>

#include "common/testdata.h"
#include "core/io/scan.h"
#include "core/scoring/metrics.h"
#include "core/segmentation/segmenter.h"

using namespace rasor;

class TestSciReal : public QObject {
  Q_OBJECT
 private slots:
  void learnScans_data() {
    QTest::addColumn<QString>("file");
    QTest::addColumn<double>("min_f");
    QTest::newRow("learn0 boxes") << "mosd/learn/learn0.pcd" << 0.95;
    QTest::newRow("learn10 boxes") << "mosd/learn/learn10.pcd" << 0.95;
    QTest::newRow("learn18 stacked") << "mosd/learn/learn18.pcd" << 0.86;
    QTest::newRow("learn22 stacked") << "mosd/learn/learn22.pcd" << 0.70;
    QTest::newRow("learn27 occluded") << "mosd/learn/learn27.pcd" << 0.92;
    QTest::newRow("learn31 occluded") << "mosd/learn/learn31.pcd" << 0.94;
    QTest::newRow("learn36 bowl+pots") << "mosd/learn/learn36.pcd" << 0.68;
    QTest::newRow("learn42 cylindric") << "mosd/learn/learn42.pcd" << 0.92;
  }
  void learnScans() {
    QFETCH(QString, file);
    QFETCH(double, min_f);
    RASOR_REQUIRE_DATA(file);
    const Scan scan = loadScan(test::dataFile(file));
    const Segmenter& s = SegmenterRegistry::instance().get("sci");
    const Segmentation r = s.segment(scan, s.defaults(), nullptr);
    QCOMPARE(r.labels.size(), scan.size());
    const auto m = evaluateSegmentation(scan.groundTruthObjects(), r.labels, r.width, r.height);
    qInfo("%s: overlap F %.3f, %%75 %.3f, %d GT / %d predicted, %.0f ms", qPrintable(file), m.overlap_f, m.percent75,
          int(m.gt_objects), int(m.predicted_objects), r.totalMs());
    QVERIFY2(m.overlap_f >= min_f, qPrintable(QString("overlap F %1 < %2").arg(m.overlap_f).arg(min_f)));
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
};

QTEST_APPLESS_MAIN(TestSciReal)
#include "tst_sci_real.moc"
