// Recursive segmentation: a coarse Euclidean stage that merges the objects of the default tabletop
// into unknown candidates, refined by a fine stage, gives the objects back and recognises them;
// a refinement that cannot split changes nothing, and depth 0 is the first stage alone.
#include <QtTest>

#include "core/common/build_info.h"
#include "common/default_scene_model.h"
#include "core/common/error.h"
#include "core/io/scene.h"
#include "core/recognition/model.h"
#include "core/selection/recursive.h"
#include "core/segmentation/segmenter.h"
#include "core/synth/turntable.h"

using namespace rasor;

namespace {

ParameterSet euclidean(std::initializer_list<const char*> assignments) {
  const Segmenter& e = SegmenterRegistry::instance().get("euclidean");
  ParameterSet p = e.defaults();
  for (const char* a : assignments) p.assign(e.schema(), a);
  return p;
}

int knownCount(const std::vector<Recognition>& rs) {
  int n = 0;
  for (const auto& r : rs) n += r.known;
  return n;
}

}  // namespace

class TestRecursive : public QObject {
  Q_OBJECT
  VfhModel model_;
  Scan scan_;

 private slots:
  void initTestCase() {
    model_ = test::defaultSceneModel();
    scan_ = openScene(rasor::sourceDir() + "/scenes/tabletop/default.json").scan(0);
  }

  void refinementSplitsMergedObjects() {
    const ParameterSet coarse = euclidean({"cluster_tolerance=0.2"});
    const ParameterSet fine = euclidean({"cluster_tolerance=0.02", "remove_plane=0"});
    RecursionOptions o;
    const auto flat = recognizeSegmentation(scan_, SegmenterRegistry::instance().get("euclidean").segment(scan_, coarse), model_);
    const RecursiveSegmentation r = segmentRecursively(scan_, {coarse, fine}, model_, o);
    qInfo("coarse alone: %zu candidates, %d known; recursive: %zu candidates, %d known, %d attempts, %d splits", flat.size(), knownCount(flat),
          r.recognitions.size(), knownCount(r.recognitions), r.attempts, r.splits);
    QVERIFY(r.attempts >= 1);
    QVERIFY(r.splits >= 1);
    QVERIFY2(knownCount(r.recognitions) >= knownCount(flat) + 2, "refinement must recognise the merged objects");
    QCOMPARE(r.segmentation.labels.size(), scan_.size());
    QCOMPARE(r.segmentation.objectCount(), r.recognitions.size());
    // The scene's annotation scores higher than with the coarse stage alone.
    QVERIFY(scoreRecognitions(openScene(rasor::sourceDir() + "/scenes/tabletop/default.json").annotation, r.recognitions).score >
            scoreRecognitions(openScene(rasor::sourceDir() + "/scenes/tabletop/default.json").annotation, flat).score);
  }

  void noProgressAndDepthZeroChangeNothing() {
    const ParameterSet coarse = euclidean({"cluster_tolerance=0.2"});
    const Segmentation alone = SegmenterRegistry::instance().get("euclidean").segment(scan_, coarse);
    RecursionOptions o;
    o.max_depth = 0;
    const RecursiveSegmentation d0 = segmentRecursively(scan_, {coarse, euclidean({"cluster_tolerance=0.02"})}, model_, o);
    QCOMPARE(d0.attempts, 0);
    QCOMPARE(d0.segmentation.objectCount(), alone.objectCount());
    QVERIFY(d0.segmentation.labels == alone.labels);
    // The same coarse stage again cannot split anything: attempts, but no split.
    const RecursiveSegmentation same = segmentRecursively(scan_, {coarse, coarse}, model_, RecursionOptions{});
    QCOMPARE(same.splits, 0);
    QCOMPARE(same.segmentation.objectCount(), alone.objectCount());
    QVERIFY_THROWS_EXCEPTION(ParameterError, segmentRecursively(scan_, {}, model_));
  }
};

QTEST_APPLESS_MAIN(TestRecursive)
#include "tst_recursive.moc"
