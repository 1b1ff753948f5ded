// The `grouping` algorithm on real mOSD learn scans, with a model that never saw their category:
// trained inside the test on a few scans of the stacked and cylindric categories, then scored
// on box and occluded scans (overlap F against their ground truth); and containers scored with a
// model trained on box, stacked and occluded scans only.
#include <QtTest>

#include "common/testdata.h"
#include "core/grouping/grouping.h"
#include "core/scoring/evaluate.h"
#include "core/scoring/metrics.h"

using namespace rasor;

namespace {

/// Overlap metrics of learn scan `scan` segmented by `model` with the schema defaults.
SegmentationMetrics segmentOnce(int scan, const grouping::Model& model) {
  const std::string path = test::dataFile(QString("mosd/learn/learn%1.pcd").arg(scan));
  const GroundTruthImage gt = loadGroundTruth(path);
  const auto seg = grouping::segment(loadScan(path), ParameterSet("grouping", grouping::groupingSchema()), model);
  return evaluateSegmentation(gt.objects, seg.labels, gt.width, gt.height, gt.valid);
}

/// Overlap metrics of learn scan `scan` segmented by `model`, with the setting `first` ("" for
/// none) and then with the settings `second` applied on top.
std::pair<SegmentationMetrics, SegmentationMetrics> segmentTwice(int scan, const grouping::Model& model,
                                                                 const char* first,
                                                                 std::initializer_list<const char*> second) {
  const std::string path = test::dataFile(QString("mosd/learn/learn%1.pcd").arg(scan));
  const Scan s = loadScan(path);
  const GroundTruthImage gt = loadGroundTruth(path);
  ParameterSet params("grouping", grouping::groupingSchema());
  if (*first) params.assign(grouping::groupingSchema(), first);
  const auto a = evaluateSegmentation(gt.objects, grouping::segment(s, params, model).labels, gt.width, gt.height, gt.valid);
  for (const char* kv : second) params.assign(grouping::groupingSchema(), kv);
  const auto b = evaluateSegmentation(gt.objects, grouping::segment(s, params, model).labels, gt.width, gt.height, gt.valid);
  return {a, b};
}

/// `better` reaches `min_f` and beats `worse` by more than `gain` (overlap F).
void expectGain(const SegmentationMetrics& better, const SegmentationMetrics& worse, double min_f, double gain,
                const char* better_name, const char* worse_name) {
  QVERIFY2(better.overlap_f >= min_f, qPrintable(QString("overlap F %1 < %2").arg(better.overlap_f).arg(min_f)));
  QVERIFY2(better.overlap_f > worse.overlap_f + gain, qPrintable(QString("%1 %2, %3 %4")
                                                                     .arg(better_name)
                                                                     .arg(better.overlap_f)
                                                                     .arg(worse_name)
                                                                     .arg(worse.overlap_f)));
}

}  // namespace

class TestGroupingReal : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase() {
    for (int k : {17, 19, 21, 23, 33, 34, 35, 36, 37, 38, 39, 41, 43, 2, 7, 13, 25, 27, 28, 29, 30, 31, 32})
      RASOR_REQUIRE_DATA(QString("mosd/learn/learn%1.pcd").arg(k));
    std::vector<std::string> files;
    for (int k : {17, 19, 21, 23, 33, 35, 37, 39, 41, 43})
      files.push_back(test::dataFile(QString("mosd/learn/learn%1.pcd").arg(k)));
    grouping::TrainOptions o;
    o.backend = "xgboost";
    model_ = grouping::trainFiles(files, o);
    // A model that never saw a cup or a pot: boxes, stacked and occluded scans only.
    std::vector<std::string> flat;
    for (int k : {2, 7, 13, 17, 19, 21, 23, 25, 27, 29})
      flat.push_back(test::dataFile(QString("mosd/learn/learn%1.pcd").arg(k)));
    flat_model_ = grouping::trainFiles(flat, o);
    // The protocol's boxes fold: every stacked, occluded and cylindric scan.
    std::vector<std::string> no_boxes;
    for (int k = 17; k <= 44; ++k) no_boxes.push_back(test::dataFile(QString("mosd/learn/learn%1.pcd").arg(k)));
    no_boxes_model_ = grouping::trainFiles(no_boxes, o);
  }

  void unseenCategories_data() {
    QTest::addColumn<int>("scan");
    QTest::addColumn<double>("min_f");
    // Boxes on the table: every algorithm gets these nearly right.
    for (int k : {2, 7, 13}) QTest::newRow(qPrintable(QString("learn%1 boxes").arg(k))) << k << 0.9;
    // Occluded: an object cut into two visible parts must still come out whole.
    for (int k : {25, 27, 29, 31}) QTest::newRow(qPrintable(QString("learn%1 occluded").arg(k))) << k << 0.8;
  }
  void unseenCategories() {
    QFETCH(int, scan);
    QFETCH(double, min_f);
    const auto m = segmentOnce(scan, model_);
    QVERIFY2(m.overlap_f >= min_f, qPrintable(QString("overlap F %1 < %2").arg(m.overlap_f).arg(min_f)));
  }

  /// learn5: a box stands behind and to the right of a larger one, seen across a few pixels
  /// without depth along the front box's edge. The boxes fold's model (every scan but the boxes)
  /// calls that pair the same object, as it calls halves of an occluded object; but no surface
  /// can run on behind a gap that narrow with one end 14 cm behind the other, so the gap adds no
  /// grouping weight and the boxes stay two (one object, F 0.81, when every gap counted).
  void boxBehindABoxAcrossItsEdge() {
    RASOR_REQUIRE_DATA("mosd/learn/learn5.pcd");
    const auto m = segmentOnce(5, no_boxes_model_);
    QCOMPARE(m.predicted_objects, 2.0);
    QVERIFY2(m.overlap_f >= 0.95, qPrintable(QString("overlap F %1").arg(m.overlap_f)));
  }

  /// The voxels at an object's foot hold table points too. Those within two RMS of the table's
  /// own points from its plane go back to the table: overlap precision rises, F with it.
  void tablePointsAtTheFootAreSupport_data() {
    QTest::addColumn<int>("scan");
    for (int k : {2, 7, 13}) QTest::newRow(qPrintable(QString("learn%1").arg(k))) << k;
  }
  void tablePointsAtTheFootAreSupport() {
    QFETCH(int, scan);
    const auto [with, without] = segmentTwice(scan, no_boxes_model_, "", {"support_band=0"});
    QVERIFY2(with.overlap_precision > without.overlap_precision + 0.003,
             qPrintable(QString("precision %1, without the band %2").arg(with.overlap_precision).arg(without.overlap_precision)));
    expectGain(with, without, 0.98, 0.0, "with the band", "without");
  }

  /// Containers (a pot, cups) scored with the model that has seen none: the classifier splits
  /// their inside from their outside and drops their floor as table; the round-object rule of
  /// the grouping step holds them together (compared with the rim rule off in both runs).
  void containersWithoutContainerTraining_data() {
    QTest::addColumn<int>("scan");
    for (int k : {37, 38, 39}) QTest::newRow(qPrintable(QString("learn%1 cylindric").arg(k))) << k;
  }
  void containersWithoutContainerTraining() {
    QFETCH(int, scan);
    // Both container rules off for the comparison: the rim rule joins these cups too.
    const auto [with, without] = segmentTwice(scan, flat_model_, "join_rims=false", {"cylinder_rms=0"});
    expectGain(with, without, 0.9, 0.02, "with the rule", "without");
    if (QTest::currentTestFailed()) return;
    QVERIFY(with.over_segmented < without.over_segmented);
  }

  /// A container's floor lies as low as the table: a bowl's (learn36) inside its sloping walls,
  /// whose footprint is a ring rather than a thin circle, and a pot's (learn37, 38) within the
  /// support's band. With the model that has seen no container, the floor stays with its walls:
  /// recall 0.99 (0.96-0.98 when the bowl's floor went to the table and the pot's to the band).
  void containerFloorsStayWithTheirWalls_data() {
    QTest::addColumn<int>("scan");
    for (int k : {36, 37, 38}) QTest::newRow(qPrintable(QString("learn%1 cylindric").arg(k))) << k;
  }
  void containerFloorsStayWithTheirWalls() {
    QFETCH(int, scan);
    const auto m = segmentOnce(scan, flat_model_);
    QVERIFY2(m.overlap_recall >= 0.988, qPrintable(QString("overlap recall %1").arg(m.overlap_recall)));
    QVERIFY2(m.overlap_f >= 0.99, qPrintable(QString("overlap F %1").arg(m.overlap_f)));
  }

  /// Bowls and cups seen from above (learn33-36), with the model that has seen none: the band of
  /// the outer wall below the near rim comes out apart from the inside; the rim rule
  /// (container_rims.h) joins them because both rims lie on one circle.
  void containersJoinedAtTheRim_data() {
    QTest::addColumn<int>("scan");
    for (int k : {33, 34, 35, 36}) QTest::newRow(qPrintable(QString("learn%1 cylindric").arg(k))) << k;
  }
  void containersJoinedAtTheRim() {
    QFETCH(int, scan);
    const auto [with, without] = segmentTwice(scan, flat_model_, "", {"join_rims=false"});
    expectGain(with, without, 0.8, 0.02, "rims joined", "apart");
  }

  /// A Pringles can lying behind a box that cuts it in two (the box touches it, so the patch
  /// stage relates the halves by nothing): the lying-cylinder rule joins them. Model trained on
  /// stacked and cylindric scans only. (learn32's can, cut by a wider box, needed the rule too
  /// until the occluded pairs were limited by the occluder's width in metres; see below.)
  void lyingCanCutByAnOccluder_data() {
    QTest::addColumn<int>("scan");
    for (int k : {30}) QTest::newRow(qPrintable(QString("learn%1 occluded").arg(k))) << k;
  }
  void lyingCanCutByAnOccluder() {
    QFETCH(int, scan);
    const auto [with, without] = segmentTwice(scan, model_, "", {"cylinder_rms=0"});
    expectGain(with, without, 0.9, 0.02, "with the rule", "without");
    if (QTest::currentTestFailed()) return;
  }

  /// Objects cut in two by an occluder 10-15 cm wide at about 1 m (learn28: a box behind a can;
  /// learn32: a can lying behind a box): the halves are related across the occluder up to
  /// `occluder_width` (0.15 m) at the nearer half's depth. The old limit of 80 pixels, about
  /// 0.1 m at these depths, left them apart. Model trained on stacked and cylindric scans only.
  void halvesRelatedAcrossAWideOccluder_data() {
    QTest::addColumn<int>("scan");
    for (int k : {28, 32}) QTest::newRow(qPrintable(QString("learn%1 occluded").arg(k))) << k;
  }
  void halvesRelatedAcrossAWideOccluder() {
    QFETCH(int, scan);
    // The relation alone, without the lying-can rule.
    const auto [wide, narrow] = segmentTwice(scan, model_, "cylinder_rms=0", {"occluder_width=0.1"});
    expectGain(wide, narrow, 0.95, 0.05, "occluder width 0.15 m:", "0.1 m:");
    if (QTest::currentTestFailed()) return;
    QVERIFY(wide.over_segmented < narrow.over_segmented);
  }

 private:
  grouping::Model model_, flat_model_, no_boxes_model_;
};

QTEST_GUILESS_MAIN(TestGroupingReal)
#include "tst_grouping_real.moc"
