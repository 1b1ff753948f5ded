// The recognition-based score on a rendered scene (scenes/box/box-1: PRINGLES, PFANNER,
// KAFFEEKANNE left to right, sensor at 45 deg): the ground-truth segmentation must recognise the
// annotated objects and score higher than the same scan with one object split in two
// (over-segmentation) and with two objects merged into one segment (under-segmentation).
// The model is a small turntable sector (phi within 36 deg of the front, 45 deg elevation).
#include <QtTest>

#include <cmath>
#include <map>

#include "core/common/build_info.h"
#include "common/testdata.h"
#include "core/io/scene.h"
#include "core/recognition/recognizer.h"
#include "core/synth/turntable.h"

using namespace rasor;

class TestRecognitionScore : public QObject {
  Q_OBJECT
  VfhModel model_;
  Scan scan_;
  Scene scene_;

  double score(const std::vector<std::uint32_t>& labels, std::vector<Recognition>* rec = nullptr) {
    Segmentation seg;
    seg.labels = labels;
    const auto r = recognizeSegmentation(scan_, seg, model_);
    if (rec) *rec = r;
    QString names;
    for (const auto& x : r) names += QString(" %1(%2)").arg(QString::fromStdString(x.known ? x.name : "?")).arg(x.q, 0, 'g', 3);
    const double s = scoreRecognitions(scene_.annotation, r).score;
    qInfo("score %.3f:%s", s, qPrintable(names));
    return s;
  }

 private slots:
  void initTestCase() {
    scene_ = openScene(rasor::sourceDir() + "/scenes/box/box-1.json");
    QCOMPARE(scene_.annotation, (std::vector<std::string>{"PRINGLES", "PFANNER", "KAFFEEKANNE"}));
    scan_ = scene_.scan(0);
    synth::TurntableOptions o;
    o.step_deg = 6.f;
    o.elevations_deg = {45.f};
    std::vector<TrainingView> tv;
    for (const std::string obj : {"PRINGLES", "PFANNER", "KAFFEEKANNE", "CHOCLAIT-CHIPS"})
      for (const auto& v : synth::turntableViews(o)) {
        if (v.phi_deg > 36.f && v.phi_deg < 324.f) continue;
        tv.push_back(makeTrainingView(synth::renderTurntableView(obj, v, o), obj, v.phi_deg, v.theta_deg, DescriptorParams{}));
      }
    model_ = trainModel(tv, TrainOptions{});
  }

  void correctBeatsSplitAndMerged() {
    const auto gt = scan_.groundTruthObjects();
    std::vector<Recognition> rec;
    const double correct = score(gt, &rec);
    QCOMPARE(rec.size(), std::size_t(3));
    // Left to right by azimuth, as the annotation.
    for (std::size_t i = 1; i < rec.size(); ++i) QVERIFY(rec[i - 1].centroid.x() / rec[i - 1].centroid.z() < rec[i].centroid.x() / rec[i].centroid.z());
    int known = 0;
    for (std::size_t i = 0; i < rec.size(); ++i) known += rec[i].known && rec[i].name == scene_.annotation[i];
    QVERIFY2(known >= 2, qPrintable(QString("only %1 of 3 objects recognised").arg(known)));
    QVERIFY(correct > 0.5 * known);

    // Over-segmentation: the middle object (PFANNER) cut vertically through its centroid.
    auto idOf = [&](const std::string& name) {
      for (const auto& [id, n] : scan_.object_names)
        if (n == name) return id;
      return 0u;
    };
    const std::uint32_t mid = idOf("PFANNER"), left = idOf("PRINGLES");
    QVERIFY(left != 0);
    QVERIFY(mid != 0);
    double cx = 0;
    int n = 0;
    for (std::size_t i = 0; i < gt.size(); ++i)
      if (gt[i] == mid) cx += scan_.cloud->points[i].x, ++n;
    cx /= n;
    auto split = gt;
    for (std::size_t i = 0; i < gt.size(); ++i)
      if (gt[i] == mid && scan_.cloud->points[i].x > cx) split[i] = 100;
    const double over = score(split);
    QVERIFY2(over < correct, qPrintable(QString("split %1 >= correct %2").arg(over).arg(correct)));

    // Under-segmentation: PRINGLES and PFANNER in one segment.
    auto merged = gt;
    for (auto& l : merged)
      if (l == left) l = mid;
    const double under = score(merged);
    QVERIFY2(under < correct, qPrintable(QString("merged %1 >= correct %2").arg(under).arg(correct)));
  }
};

QTEST_APPLESS_MAIN(TestRecognitionScore)
#include "tst_recognition_score.moc"
