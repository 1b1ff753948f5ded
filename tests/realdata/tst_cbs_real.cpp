// `cbs` with its default parameters on mOSD learn scans, one or two per category (boxes, stacked,
// occluded, cylindric). Thresholds sit a few points below what the defaults measured when they
// were chosen (learn0 0.994, learn13 0.993, learn20 0.979, learn21 0.981, learn26 0.995,
// learn28 0.839, learn40 0.772, learn43 0.984).
#include <QtTest>

#include "common/testdata.h"
#include "core/io/scan.h"
#include "core/scoring/metrics.h"
#include "core/segmentation/segmenter.h"

using namespace rasor;

class TestCbsReal : public QObject {
  Q_OBJECT
 private slots:
  void learnScans_data() {
    QTest::addColumn<QString>("file");
    QTest::addColumn<double>("min_f");
    QTest::addColumn<double>("min_percent75");
    QTest::newRow("learn0 boxes") << "mosd/learn/learn0.pcd" << 0.96 << 1.0;
    QTest::newRow("learn13 three boxes") << "mosd/learn/learn13.pcd" << 0.96 << 1.0;
    QTest::newRow("learn20 stacked") << "mosd/learn/learn20.pcd" << 0.94 << 1.0;
    QTest::newRow("learn21 stacked three") << "mosd/learn/learn21.pcd" << 0.94 << 1.0;
    QTest::newRow("learn26 occluded") << "mosd/learn/learn26.pcd" << 0.96 << 1.0;
    // The occluded box shows on both sides of the box in front: two pieces, one of them matched.
    QTest::newRow("learn28 occluded, split view") << "mosd/learn/learn28.pcd" << 0.80 << 0.5;
    // Open pot: its concave inside comes back as a second segment.
    QTest::newRow("learn40 cylindric") << "mosd/learn/learn40.pcd" << 0.74 << 0.66;
    QTest::newRow("learn43 cylindric") << "mosd/learn/learn43.pcd" << 0.95 << 1.0;
  }
  void learnScans() {
    QFETCH(QString, file);
    QFETCH(double, min_f);
    QFETCH(double, min_percent75);
    RASOR_REQUIRE_DATA(file);
    const Scan scan = loadScan(test::dataFile(file));
    const Segmenter& s = SegmenterRegistry::instance().get("cbs");
    const Segmentation r = s.segment(scan, s.defaults(), nullptr);
    QCOMPARE(r.labels.size(), scan.size());
    QCOMPARE(r.segment_labels.size(), scan.size());
    const auto m = evaluateSegmentation(scan.groundTruthObjects(), r.labels, r.width, r.height);
    qInfo("%s: overlap F %.3f, %%75 %.3f, %d GT / %d predicted, %.0f ms", qPrintable(file), m.overlap_f, m.percent75,
          int(m.gt_objects), int(m.predicted_objects), r.totalMs());
    QVERIFY2(m.overlap_f >= min_f, qPrintable(QString("overlap F %1 < %2").arg(m.overlap_f).arg(min_f)));
    QVERIFY2(m.percent75 >= min_percent75, qPrintable(QString("%%75 %1 < %2").arg(m.percent75).arg(min_percent75)));
    // The table is found as support (from the data, not the labels), never an object candidate.
    QVERIFY(!r.diagnostics.planes.empty());
    std::size_t table = 0, table_as_object = 0;
    for (std::size_t i = 0; i < scan.size(); ++i)
      if (scan.gt_labels[i] >= 1 && scan.gt_labels[i] <= 9) {
        ++table;
        table_as_object += r.labels[i] ? 1 : 0;
      }
    QVERIFY2(table_as_object * 50 < table, qPrintable(QString("%1 of %2 table points are objects").arg(table_as_object).arg(table)));
    // Every segment is either an object candidate or support/background, and labels agree.
    std::size_t objects = 0;
    for (const auto& seg : r.segments) {
      QVERIFY(seg.isObject() == (seg.kind == SegmentKind::Object));
      objects += seg.isObject() ? 1 : 0;
    }
    QCOMPARE(objects, r.objectCount());
  }

  // The whole learn set in one go would take a few seconds; the thesis' claim that cbs beats the
  // plain tabletop pipeline on stacked objects is checked on the stacked scans only.
  void stackedBeatsEuclidean() {
    const Segmenter& cbs = SegmenterRegistry::instance().get("cbs");
    const Segmenter& eu = SegmenterRegistry::instance().get("euclidean");
    double f_cbs = 0, f_eu = 0;
    int n = 0;
    for (int i = 17; i <= 24; ++i) {
      const QString file = QString("mosd/learn/learn%1.pcd").arg(i);
      RASOR_REQUIRE_DATA(file);
      const Scan scan = loadScan(test::dataFile(file));
      const auto gt = scan.groundTruthObjects();
      const auto a = cbs.segment(scan, cbs.defaults(), nullptr);
      const auto b = eu.segment(scan, eu.defaults(), nullptr);
      f_cbs += evaluateSegmentation(gt, a.labels, a.width, a.height).overlap_f;
      f_eu += evaluateSegmentation(gt, b.labels, b.width, b.height).overlap_f;
      ++n;
    }
    f_cbs /= n;
    f_eu /= n;
    qInfo("stacked learn17-24: cbs overlap F %.3f, euclidean %.3f", f_cbs, f_eu);
    QVERIFY2(f_cbs >= 0.92, qPrintable(QString("cbs stacked F %1").arg(f_cbs)));
    QVERIFY2(f_cbs > f_eu + 0.1, qPrintable(QString("cbs %1 vs euclidean %2").arg(f_cbs).arg(f_eu)));
  }
};

QTEST_APPLESS_MAIN(TestCbsReal)
#include "tst_cbs_real.moc"
