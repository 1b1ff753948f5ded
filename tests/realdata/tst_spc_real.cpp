// spc on real mOSD scans with the schema defaults: the quality bar of issue 4 on a few scans of
// every category, and the repeatability bound across seeds.
#include <QtTest>

#include <algorithm>

#include "common/testdata.h"
#include "core/io/scan.h"
#include "core/scoring/metrics.h"
#include "core/segmentation/segmenter.h"

using namespace rasor;

namespace {

double overlapF(const Scan& scan, const Segmentation& r) {
  return evaluateSegmentation(scan.groundTruthObjects(), r.labels, r.width, r.height).overlap_f;
}

}  // namespace

class TestSpcReal : public QObject {
  Q_OBJECT
 private slots:
  /// Two scans per mOSD learn category (boxes, stacked boxes, occluded, cylindric). With the
  /// defaults all 45 learn scans measured overall overlap F 0.90; these eight measured
  /// 0.76-0.99 each (learn19, three touching boxes, is the weakest). The bars sit a little below.
  void qualityOnLearnScans() {
    const int ids[] = {3, 14, 19, 22, 26, 27, 34, 43};
    const Segmenter& spc = SegmenterRegistry::instance().get("spc");
    double sum = 0;
    for (int id : ids) {
      const QString rel = QString("mosd/learn/learn%1.pcd").arg(id);
      RASOR_REQUIRE_DATA(rel);
      const Scan scan = loadScan(test::dataFile(rel));
      const Segmentation r = spc.segment(scan, spc.defaults(), nullptr);
      const double f = overlapF(scan, r);
      qInfo("learn%d: overlap F %.3f, %zu objects", id, f, r.objectCount());
      QVERIFY2(f >= 0.70, qPrintable(QString("learn%1: F %2").arg(id).arg(f)));
      sum += f;
    }
    QVERIFY2(sum / 8 >= 0.92, qPrintable(QString("mean F %1").arg(sum / 8)));
  }

  /// All 45 learn scans with one fixed set (the defaults): overall overlap F at the bar,
  /// and every single scan an object segmentation, not a regular pattern (the thesis' Figure
  /// 4.5 tiles the scene into many similar pieces: many more segments than objects and a low F).
  void everyLearnScanIsAnObjectSegmentation() {
    const Segmenter& spc = SegmenterRegistry::instance().get("spc");
    double sum = 0;
    int n = 0;
    for (int id = 0; id < 45; ++id) {
      const QString rel = QString("mosd/learn/learn%1.pcd").arg(id);
      RASOR_REQUIRE_DATA(rel);
      const Scan scan = loadScan(test::dataFile(rel));
      const Segmentation r = spc.segment(scan, spc.defaults(), nullptr);
      const auto m = evaluateSegmentation(scan.groundTruthObjects(), r.labels, r.width, r.height);
      QVERIFY2(m.overlap_f >= 0.5, qPrintable(QString("learn%1: F %2").arg(id).arg(m.overlap_f)));
      QVERIFY2(m.predicted_objects <= 2 * m.gt_objects + 2,
               qPrintable(QString("learn%1: %2 segments for %3 objects").arg(id).arg(m.predicted_objects).arg(m.gt_objects)));
      sum += m.overlap_f;
      ++n;
    }
    qInfo("45 learn scans: mean overlap F %.3f", sum / n);
    QVERIFY2(sum / n >= 0.85, qPrintable(QString("mean F %1").arg(sum / n)));
  }

  /// Ten seeds on a stacked-boxes scan (where the spectral cut, not proximity, separates the
  /// objects): the overlap F may vary by at most 0.05.
  void seedSpreadOnOneScan() {
    const QString rel = "mosd/learn/learn22.pcd";
    RASOR_REQUIRE_DATA(rel);
    const Scan scan = loadScan(test::dataFile(rel));
    const Segmenter& spc = SegmenterRegistry::instance().get("spc");
    std::vector<double> fs;
    for (int seed = 1; seed <= 10; ++seed) {
      ParameterSet p = spc.defaults();
      p.set(spc.schema(), "seed", double(seed));
      fs.push_back(overlapF(scan, spc.segment(scan, p, nullptr)));
    }
    const auto [lo, hi] = std::minmax_element(fs.begin(), fs.end());
    qInfo("learn22 over 10 seeds: F %.3f .. %.3f", *lo, *hi);
    QVERIFY2(*hi - *lo <= 0.05, qPrintable(QString("spread %1").arg(*hi - *lo)));
    QVERIFY(*lo >= 0.85);
  }
};

QTEST_APPLESS_MAIN(TestSpcReal)
#include "tst_spc_real.moc"
