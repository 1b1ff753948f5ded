// `lccp` with its default parameters on a few mOSD learn scans, one per category (boxes, stacked,
// occluded, cylindric incl. a bowl, whose concave inside LCCP shatters into fragments).
// Thresholds sit a few points below what the defaults measured when they were chosen
// (learn0 0.993, learn20 0.971, learn26 0.993, learn36 0.904, learn40 0.956).
#include <QtTest>

#include "common/testdata.h"
#include "core/io/scan.h"
#include "core/scoring/metrics.h"
#include "core/segmentation/segmenter.h"

using namespace rasor;

class TestLccpReal : public QObject {
  Q_OBJECT
 private slots:
  void learnScans_data() {
    QTest::addColumn<QString>("file");
    QTest::addColumn<double>("min_f");
    QTest::newRow("learn0 boxes") << "mosd/learn/learn0.pcd" << 0.95;
    QTest::newRow("learn20 stacked") << "mosd/learn/learn20.pcd" << 0.93;
    QTest::newRow("learn26 occluded") << "mosd/learn/learn26.pcd" << 0.95;
    QTest::newRow("learn36 bowl+pots") << "mosd/learn/learn36.pcd" << 0.85;
    QTest::newRow("learn40 cylindric") << "mosd/learn/learn40.pcd" << 0.91;
  }
  void learnScans() {
    QFETCH(QString, file);
    QFETCH(double, min_f);
    RASOR_REQUIRE_DATA(file);
    const Scan scan = loadScan(test::dataFile(file));
    const Segmenter& s = SegmenterRegistry::instance().get("lccp");
    const Segmentation r = s.segment(scan, s.defaults(), nullptr);
    QCOMPARE(r.labels.size(), scan.size());
    const auto m = evaluateSegmentation(scan.groundTruthObjects(), r.labels, r.width, r.height);
    qInfo("%s: overlap F %.3f, %%75 %.3f, %d GT / %d predicted, %.0f ms", qPrintable(file), m.overlap_f, m.percent75,
          int(m.gt_objects), int(m.predicted_objects), r.totalMs());
    QVERIFY2(m.overlap_f >= min_f, qPrintable(QString("overlap F %1 < %2").arg(m.overlap_f).arg(min_f)));
    QCOMPARE(m.percent75, 1.0);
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

QTEST_APPLESS_MAIN(TestLccpReal)
#include "tst_lccp_real.moc"
