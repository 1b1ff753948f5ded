// The `cbs` segmenter (Colour-based Segmentation): colour region growing separates what geometry
// alone cannot, small-region pooling brings textured objects back whole, support is found from
// the data, degenerate inputs give zero segments, and results are deterministic.
#include <QtTest>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <string>

#include "core/common/error.h"
#include "common/dominant_labels.h"
#include "common/table_scene.h"
#include "common/shared_preprocess.h"
#include "core/scoring/metrics.h"
#include "core/segmentation/segmenter.h"

using namespace rasor;

namespace {

/// The shared test table (common/table_scene.h) with the given objects (JSON array text).
Scan render(const std::string& name, const std::string& objects, std::uint32_t seed = 3) {
  return test::renderOnTable(name, objects, "tst_cbs", seed);
}

/// A red box on the grey table: it touches the table, so only colour (or knowing that the table
/// is a plane) tells them apart.
Scan boxOnTable() {
  return render("cbs-box-on-table", R"([
      {"name": "BOX", "pose": {"position": [0.0, 0.0, 0.75], "yaw_deg": 20},
       "primitives": [{"type": "box", "position": [0, 0, 0.06], "size": [0.14, 0.09, 0.12], "material": [190, 40, 35]}]}])");
}

/// Two boxes of equal size side by side, touching, front and top faces flush: one continuous
/// plane seen from the sensor, so only their colours differ.
Scan flushBoxes(const char* left_colour, const char* right_colour) {
  return render("cbs-flush-boxes", std::string(R"([
      {"name": "LEFT", "pose": {"position": [-0.06, 0.0, 0.75], "yaw_deg": 0},
       "primitives": [{"type": "box", "position": [0, 0, 0.07], "size": [0.12, 0.10, 0.14], "material": )") +
                                       left_colour + R"(}]},
      {"name": "RIGHT", "pose": {"position": [0.06, 0.0, 0.75], "yaw_deg": 0},
       "primitives": [{"type": "box", "position": [0, 0, 0.07], "size": [0.12, 0.10, 0.14], "material": )" +
                                       right_colour + R"(}]}])");
}

/// A box printed with sharp-edged patches of strongly different colours (2 cm cells), next to a
/// plain blue box: colour growing shatters the print into pieces far below the minimum segment
/// size.
Scan texturedBox() {
  return render("cbs-textured-box", R"([
      {"name": "PRINT", "pose": {"position": [-0.08, 0.0, 0.75], "yaw_deg": 10},
       "primitives": [{"type": "box", "position": [0, 0, 0.08], "size": [0.13, 0.08, 0.16],
                       "material": {"texture": "patches", "scale": 0.02, "seed": 5,
                                    "colors": [[220, 30, 30], [250, 210, 40], [30, 60, 200], [240, 240, 235], [20, 20, 20], [40, 170, 60]]}}]},
      {"name": "PLAIN", "pose": {"position": [0.14, 0.02, 0.75], "yaw_deg": -15},
       "primitives": [{"type": "box", "position": [0, 0, 0.05], "size": [0.10, 0.08, 0.10], "material": [40, 70, 180]}]}])");
}

using test::dominantLabels;

/// Share of the table's valid pixels that came back as object candidates.
double tableAsObject(const Scan& scan, const Segmentation& r) {
  std::size_t table = 0, as_object = 0;
  for (std::size_t i = 0; i < scan.size(); ++i)
    if (scan.gt_labels[i] == 1 && r.segment_labels[i]) {
      ++table;
      as_object += r.labels[i] ? 1 : 0;
    }
  return table ? double(as_object) / double(table) : 1.0;
}

const Segmenter& cbs() { return SegmenterRegistry::instance().get("cbs"); }

ParameterSet cbsWith(std::initializer_list<const char*> assignments) {
  ParameterSet p = cbs().defaults();
  for (const char* a : assignments) p.assign(cbs().schema(), a);
  return p;
}

}  // namespace

class TestCbs : public QObject {
  Q_OBJECT
 private slots:
  void registeredWithSchema() {
    const Segmenter& s = cbs();
    QCOMPARE(QString::fromStdString(s.name()), QString("cbs"));
    for (const char* key : {"crop", "leaf_size", "distance", "point_color_threshold", "region_color_threshold",
                            "region_distance", "min_segment_size", "small_cluster_tolerance", "min_pooled_size",
                            "facet_angle", "convex_merge", "colour_guard", "support_min_size", "seed"})
      QVERIFY2(s.schema().find(key), key);
    // Labels, help and ranges of every spec: tst_algorithms' schemaIsComplete, for every algorithm.
    ParameterSet p = s.defaults();
    QVERIFY_THROWS_EXCEPTION(ParameterError, p.assign(s.schema(), "point_color_threshold=500"));
    QVERIFY_THROWS_EXCEPTION(ParameterError, p.assign(s.schema(), "min_segment_size=2.5"));
    QVERIFY_THROWS_EXCEPTION(ParameterError, p.assign(s.schema(), "distance=far"));
    QVERIFY_THROWS_EXCEPTION(ParameterError, p.assign(s.schema(), "no_such_key=1"));
  }

  // The box touches the table: Euclidean clustering without plane removal returns one cluster
  // holding both; cbs stops growing at the colour edge, recognises the table as a large plane
  // (support) and returns the box as the only object candidate.
  void separatesBoxFromTableByColour() {
    const Scan scan = boxOnTable();
    QVERIFY(scan.hasGroundTruth());
    const auto gt = scan.groundTruthObjects();

    const Segmenter& eu = SegmenterRegistry::instance().get("euclidean");
    ParameterSet ep = eu.defaults();
    ep.assign(eu.schema(), "remove_plane=false");
    const Segmentation e = eu.segment(scan, ep, nullptr);
    const auto em = evaluateSegmentation(gt, e.labels, e.width, e.height);
    QVERIFY2(em.overlap_f < 0.5, qPrintable(QString("euclidean overlap F %1").arg(em.overlap_f)));
    QVERIFY2(tableAsObject(scan, e) > 0.9, "euclidean keeps the table in the box's cluster");

    const Segmentation r = cbs().segment(scan, cbs().defaults(), nullptr);
    QCOMPARE(r.labels.size(), scan.size());
    QCOMPARE(r.segment_labels.size(), scan.size());
    const auto m = evaluateSegmentation(gt, r.labels, r.width, r.height);
    QVERIFY2(m.overlap_f > 0.9, qPrintable(QString("cbs overlap F %1").arg(m.overlap_f)));
    QCOMPARE(int(m.predicted_objects), 1);
    QVERIFY2(tableAsObject(scan, r) < 0.02, qPrintable(QString("table as object %1").arg(tableAsObject(scan, r))));
    QVERIFY(!r.diagnostics.planes.empty());
    // The table is still a segment (support), not dropped.
    bool support = false;
    for (const auto& seg : r.segments) support |= seg.kind == SegmentKind::Support;
    QVERIFY(support);
  }

  // Flush boxes form one plane; with the colour guard the colour edge keeps them apart, and the
  // same scene in one colour comes back as a single object, so colour is what separates them.
  void flushBoxesApartOnlyWhenColoursDiffer() {
    const ParameterSet guarded = cbsWith({"colour_guard=true"});
    {
      const Scan scan = flushBoxes("[200, 40, 35]", "[40, 80, 200]");
      const Segmentation r = cbs().segment(scan, guarded, nullptr);
      const auto dom = dominantLabels(scan.groundTruthObjects(), r.labels);
      QCOMPARE(int(dom.size()), 2);
      const auto left = dom.begin()->second, right = std::next(dom.begin())->second;
      QVERIFY2(left.first != 0 && right.first != 0, "both boxes must be object candidates");
      QVERIFY2(left.first != right.first, "differently coloured flush boxes must be two objects");
      QVERIFY2(left.second > 0.8 && right.second > 0.8, qPrintable(QString("coverage %1 / %2").arg(left.second).arg(right.second)));
    }
    {
      const Scan scan = flushBoxes("[200, 40, 35]", "[200, 40, 35]");
      const Segmentation r = cbs().segment(scan, guarded, nullptr);
      const auto dom = dominantLabels(scan.groundTruthObjects(), r.labels);
      QCOMPARE(int(dom.size()), 2);
      QVERIFY(dom.begin()->second.first != 0);
      QCOMPARE(dom.begin()->second.first, std::next(dom.begin())->second.first);
    }
  }

  // The print shatters into colour patches of a few voxels; pooling them (regardless of colour)
  // brings the box back as one segment. Without pooling the patches are just dropped.
  void texturedObjectComesBackWhole() {
    const Scan scan = texturedBox();
    const auto gt = scan.groundTruthObjects();
    const Segmentation r = cbs().segment(scan, cbs().defaults(), nullptr);
    const auto dom = dominantLabels(gt, r.labels);
    QCOMPARE(int(dom.size()), 2);
    const auto print = dom.begin()->second, plain = std::next(dom.begin())->second;
    QVERIFY2(print.first != 0 && print.second > 0.85, qPrintable(QString("print coverage %1").arg(print.second)));
    QVERIFY2(plain.first != 0 && plain.second > 0.85, qPrintable(QString("plain coverage %1").arg(plain.second)));
    QVERIFY(print.first != plain.first);
    const auto m = evaluateSegmentation(gt, r.labels, r.width, r.height);
    QVERIFY2(m.overlap_f > 0.9, qPrintable(QString("overlap F %1").arg(m.overlap_f)));
    QCOMPARE(int(m.predicted_objects), 2);

    // The plain thesis pipeline shows the same: with pooling the print is one segment too ...
    const ParameterSet thesis = cbsWith({"convex_merge=false", "facet_angle=0", "split_regions=false"});
    const auto pooled = dominantLabels(gt, cbs().segment(scan, thesis, nullptr).labels);
    QVERIFY2(pooled.begin()->second.first != 0 && pooled.begin()->second.second > 0.8,
             qPrintable(QString("pooled print coverage %1").arg(pooled.begin()->second.second)));
    // ... while dropping small regions instead (pool noise floor above any cluster) loses it.
    ParameterSet dropped = thesis;
    dropped.assign(cbs().schema(), "min_pooled_size=100000");
    const auto lost = dominantLabels(gt, cbs().segment(scan, dropped, nullptr).labels);
    QVERIFY2(lost.begin()->second.first == 0 || lost.begin()->second.second < 0.5, "without pooling the print falls apart");
  }

  /// On a 5 mm grid the neighbourhood distances shrink with the voxels, on 2 cm they grow (they
  /// are set for 1 cm): the same two objects come back on both, and every run says so.
  void finerGridScalesNeighbourhoods() {
    const Scan scan = texturedBox();
    const auto gt = scan.groundTruthObjects();
    const Segmentation r = cbs().segment(scan, cbsWith({"leaf_size=0.005"}), nullptr);
    const auto m = evaluateSegmentation(gt, r.labels, r.width, r.height);
    QVERIFY2(m.overlap_f > 0.9, qPrintable(QString("overlap F %1 at 5 mm").arg(m.overlap_f)));
    QCOMPARE(int(m.predicted_objects), 2);
    auto scaled = [](const Segmentation& s) {
      for (const auto& n : s.diagnostics.notes)
        if (n.rfind("distances scaled by 0.5", 0) == 0) return true;
      return false;
    };
    QVERIFY(scaled(r));
    QVERIFY(!scaled(cbs().segment(scan, cbs().defaults(), nullptr)));
    // On 2 cm the metric 1.2 cm growing distance reached no neighbour at all; scaled, the two
    // objects come back there too.
    const Segmentation coarse = cbs().segment(scan, cbsWith({"leaf_size=0.02"}), nullptr);
    const auto mc = evaluateSegmentation(gt, coarse.labels, coarse.width, coarse.height);
    QVERIFY2(mc.overlap_f > 0.8, qPrintable(QString("overlap F %1 at 2 cm").arg(mc.overlap_f)));
    QCOMPARE(int(mc.predicted_objects), 2);
    bool doubled = false;
    for (const auto& n : coarse.diagnostics.notes) doubled |= n.rfind("distances scaled by 2", 0) == 0;
    QVERIFY(doubled);
  }

  void deterministicAcrossRunsAndThreads() {
    const Scan scan = texturedBox();
    const int threads = omp_get_max_threads();
    const auto a = cbs().segment(scan, cbs().defaults(), nullptr);
    const auto b = cbs().segment(scan, cbs().defaults(), nullptr);
    omp_set_num_threads(1);
    const auto c = cbs().segment(scan, cbs().defaults(), nullptr);
    omp_set_num_threads(std::max(2, threads));
    const auto d = cbs().segment(scan, cbs().defaults(), nullptr);
    omp_set_num_threads(threads);
    QVERIFY(a.labels == b.labels && a.segment_labels == b.segment_labels);
    QVERIFY(a.labels == c.labels && a.segment_labels == c.segment_labels);
    QVERIFY(a.labels == d.labels && a.segment_labels == d.segment_labels);
    QVERIFY(a.objectCount() > 0);
  }

  /// A sweep shares one Preprocessed (and so its DerivedCache: neighbour graphs, normals) between
  /// parameter sets; every set must still give exactly what a fresh run gives.
  void sharedDerivedResultsChangeNothing() {
    const Scan scan = texturedBox();
    test::SharedPreprocessing shared;
    const std::vector<ParameterSet> sets = {cbs().defaults(), cbsWith({"point_color_threshold=14"}), cbsWith({"distance=0.015"}),
                                            cbsWith({"min_segment_size=80", "region_color_threshold=4"}), cbs().defaults()};
    const std::string diff = test::firstDifference(cbs(), scan, sets, shared);
    QVERIFY2(diff.empty(), diff.c_str());
    // One neighbour graph (its radius, the largest distance, is 2 cm in all five sets), at most one
    // set of normals per distinct run: the last run repeats the first and adds nothing.
    QVERIFY(shared.pre);
    const std::size_t stored = shared.pre->derived->size();
    QVERIFY2(stored >= 1 && stored <= sets.size(), qPrintable(QString::number(stored)));
  }

  void emptyAllNanAndTinyGiveZeroSegments() {
    const ParameterSet p = cbs().defaults();
    Scan empty;
    auto r = cbs().segment(empty, p, nullptr);
    QCOMPARE(r.segments.size(), std::size_t(0));
    QCOMPARE(r.labels.size(), std::size_t(0));

    Scan nan;
    nan.cloud->resize(64 * 48);
    nan.cloud->width = 64;
    nan.cloud->height = 48;
    for (auto& pt : nan.cloud->points) pt.x = pt.y = pt.z = NAN;
    r = cbs().segment(nan, p, nullptr);
    QCOMPARE(r.segments.size(), std::size_t(0));
    QCOMPARE(r.labels.size(), nan.size());
    QVERIFY(std::all_of(r.labels.begin(), r.labels.end(), [](std::uint32_t l) { return l == 0; }));

    Scan outside;  // valid points, all outside the crop box
    for (int i = 0; i < 100; ++i) {
      PointT pt;
      pt.x = 0.01f * i; pt.y = 0; pt.z = 3.f;
      outside.cloud->push_back(pt);
    }
    r = cbs().segment(outside, p, nullptr);
    QCOMPARE(r.segments.size(), std::size_t(0));
    QCOMPARE(r.labels.size(), std::size_t(100));

    // A few scattered points: everything is noise, nothing may crash.
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-0.2f, 0.2f);
    for (int n : {1, 3, 12, 200}) {
      Scan sparse;
      for (int i = 0; i < n; ++i) {
        PointT pt;
        pt.x = u(rng); pt.y = u(rng); pt.z = 1.f + u(rng);
        sparse.cloud->push_back(pt);
      }
      r = cbs().segment(sparse, p, nullptr);
      QCOMPARE(r.labels.size(), std::size_t(n));
      QCOMPARE(r.objectCount(), std::size_t(0));
    }
  }

  void cancelStopsWork() {
    struct Cancelled : ProgressSink {
      bool cancelled() const override { return true; }
    } sink;
    const Scan scan = boxOnTable();
    QVERIFY_THROWS_EXCEPTION(CancelledError, cbs().segment(scan, cbs().defaults(), &sink));
  }
};

QTEST_APPLESS_MAIN(TestCbs)
#include "tst_cbs.moc"
