// Recursive segmentation: a coarse Euclidean stage that merges the objects of the default tabletop
// into unknown candidates, refined by a fine stage, gives the objects back and recognises them;
// a refinement that cannot split changes nothing, and depth 0 is the first stage alone. The
// opposite step joins the parts of a known object that a stage cut apart.
#include <QtTest>

#include "core/common/build_info.h"
#include "common/default_scene_model.h"
#include "common/dominant_labels.h"
#include "common/table_scene.h"
#include "core/common/error.h"
#include "core/io/scene.h"
#include "core/recognition/default_model.h"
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
  VfhModel shipped_;  ///< resources/models/default.vfh, which knows the library's objects
  Scan scan_;

 private slots:
  void initTestCase() {
    model_ = test::defaultSceneModel();
    shipped_ = VfhModel::load(defaultModelPath());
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

  /// The library's tabletop-2: grouping cuts the coffee machine into its body, its jug and a
  /// piece of its base (a box on a box, a cylinder under an overhang: geometry alone cannot tell
  /// them from separate objects). The shipped model knows the body as KAFFEEMASCHINE; the union
  /// with each touching part is recognised as it, matching no worse, so the parts join. Without
  /// the join the machine stays cut.
  void joinsAKnownObjectCutIntoParts() {
    const Scan scan = openScene(rasor::sourceDir() + "/scenes/tabletop/tabletop-2.json").scan(0);
    std::uint32_t machine = 0;
    for (const auto& [id, name] : scan.object_names)
      if (name == "KAFFEEMASCHINE") machine = id;
    QVERIFY(machine != 0);
    const std::vector<ParameterSet> stages{SegmenterRegistry::instance().get("grouping").defaults()};
    RecursionOptions off;
    off.join = false;
    const RecursiveSegmentation joined = segmentRecursively(scan, stages, shipped_, RecursionOptions{});
    const RecursiveSegmentation apart = segmentRecursively(scan, stages, shipped_, off);
    const auto dj = test::dominantLabels(scan.groundTruthObjects(), joined.segmentation.labels).at(machine);
    const auto da = test::dominantLabels(scan.groundTruthObjects(), apart.segmentation.labels).at(machine);
    qInfo("joins %d: the machine's largest candidate holds %.3f of it (%.3f without joins, %zu -> %zu candidates)",
          joined.joins, dj.second, da.second, apart.recognitions.size(), joined.recognitions.size());
    QVERIFY(joined.joins >= 1);
    QCOMPARE(apart.joins, 0);
    QVERIFY2(dj.second >= 0.95, qPrintable(QString::number(dj.second)));
    QVERIFY2(da.second < 0.85, qPrintable(QString::number(da.second)));
    bool named = false;
    for (const auto& r : joined.recognitions) named = named || (r.label == dj.first && r.name == "KAFFEEMASCHINE");
    QVERIFY(named);
  }

  /// Unknown objects stay apart: two touching boxes that the shipped model does not know (each
  /// unknown, and so is their union) come out as two candidates with or without the join.
  void joinLeavesUnknownNeighboursApart() {
    const Scan scan = test::renderOnTable("touching-unknown", R"([
        {"name": "GREEN", "pose": {"position": [-0.06, 0.0, 0.75]},
         "primitives": [{"type": "box", "position": [0, 0, 0.07], "size": [0.12, 0.10, 0.14], "material": [40, 150, 60]}]},
        {"name": "YELLOW", "pose": {"position": [0.06, 0.0, 0.75]},
         "primitives": [{"type": "box", "position": [0, 0, 0.10], "size": [0.12, 0.16, 0.20], "material": [220, 200, 40]}]}])",
                                          "tst_recursive");
    const std::vector<ParameterSet> stages{SegmenterRegistry::instance().get("grouping").defaults()};
    RecursionOptions off;
    off.join = false;
    const RecursiveSegmentation joined = segmentRecursively(scan, stages, shipped_, RecursionOptions{});
    const RecursiveSegmentation apart = segmentRecursively(scan, stages, shipped_, off);
    QCOMPARE(apart.segmentation.objectCount(), std::size_t(2));
    for (const auto& r : apart.recognitions) QVERIFY(!r.known);
    QCOMPARE(joined.joins, 0);
    QVERIFY(joined.segmentation.labels == apart.segmentation.labels);
  }
};

QTEST_APPLESS_MAIN(TestRecursive)
#include "tst_recursive.moc"
