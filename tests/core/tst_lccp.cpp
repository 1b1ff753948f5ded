// The `lccp` segmenter: supervoxels + LCCP from PCL, the support decision, fragment pooling, and
// the degenerate inputs every segmenter must survive.
#include <QtTest>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "common/dominant_labels.h"
#include "common/library_compare.h"
#include "common/table_scene.h"
#include "core/common/error.h"
#include "core/scoring/metrics.h"
#include "core/segmentation/segmenter.h"

using namespace rasor;

namespace {

/// A grey table seen by a virtual Kinect from 1 m at 40 deg elevation, with two grey boxes of
/// different height and depth standing side by side, touching along a face. Same colour
/// everywhere, so only geometry (the concave creases) can separate them. The tall box sticks out
/// 3 cm towards the sensor: boxes flush at the front would show one continuous plane, which no
/// geometric method can cut.
Scan touchingBoxes() {
  return test::renderOnTable("lccp-touching-boxes", R"([
      {"name": "LOW", "pose": {"position": [-0.06, 0.0, 0.75], "yaw_deg": 0},
       "primitives": [{"type": "box", "position": [0, 0, 0.06], "size": [0.12, 0.10, 0.12], "material": [150, 150, 150]}]},
      {"name": "TALL", "pose": {"position": [0.06, 0.0, 0.75], "yaw_deg": 0},
       "primitives": [{"type": "box", "position": [0, 0, 0.09], "size": [0.12, 0.16, 0.18], "material": [150, 150, 150]}]}])",
                             "tst_lccp");
}

/// Two flat things on the table in front of the touching boxes: a closed box of 2.2 cm lying on
/// its large face (learn25 has two such) and a keyboard-like slab of 2.2 cm, 44 cm wide.
Scan flatThingsOnTheTable() {
  return test::renderOnTable("lccp-flat-things", R"([
      {"name": "LOW", "pose": {"position": [-0.06, 0.0, 0.75], "yaw_deg": 0},
       "primitives": [{"type": "box", "position": [0, 0, 0.06], "size": [0.12, 0.10, 0.12], "material": [150, 150, 150]}]},
      {"name": "TALL", "pose": {"position": [0.06, 0.0, 0.75], "yaw_deg": 0},
       "primitives": [{"type": "box", "position": [0, 0, 0.09], "size": [0.12, 0.16, 0.18], "material": [150, 150, 150]}]},
      {"name": "FLAT", "pose": {"position": [-0.22, -0.16, 0.75], "yaw_deg": 10},
       "primitives": [{"type": "box", "position": [0, 0, 0.015], "size": [0.2, 0.15, 0.03], "material": [150, 150, 150]}]},
      {"name": "SLAB", "pose": {"position": [0.16, -0.2, 0.75], "yaw_deg": 0},
       "primitives": [{"type": "box", "position": [0, 0, 0.011], "size": [0.44, 0.14, 0.022], "material": [150, 150, 150]}]}])",
                             "tst_lccp");
}

/// The note rule 0 leaves: "support first: N of M voxels ...", as (N, M); (0, 0) without it.
std::pair<long, long> interiorNote(const Segmentation& r) {
  for (const auto& n : r.diagnostics.notes) {
    long a = 0, b = 0;
    if (std::sscanf(n.c_str(), "support first: %ld of %ld", &a, &b) == 2) return {a, b};
  }
  return {0, 0};
}

using test::dominantLabels;

}  // namespace

class TestLccp : public QObject {
  Q_OBJECT
 private slots:
  void registeredWithSchema() {
    const Segmenter& s = SegmenterRegistry::instance().get("lccp");
    QCOMPARE(QString::fromStdString(s.name()), QString("lccp"));
    for (const char* key : {"crop", "leaf_size", "voxel_resolution", "seed_resolution", "colour_importance",
                            "spatial_importance", "normal_importance", "concavity_tolerance", "smoothness_threshold",
                            "sanity_check", "extended_convexity", "k_factor", "min_segment_size", "support_max_rms",
                            "min_object_size"})
      QVERIFY2(s.schema().find(key), key);
    // Labels, help and ranges of every spec: tst_algorithms' schemaIsComplete, for every algorithm.
    ParameterSet p = s.defaults();
    QVERIFY_THROWS_EXCEPTION(ParameterError, p.assign(s.schema(), "seed_resolution=5"));
    QVERIFY_THROWS_EXCEPTION(ParameterError, p.assign(s.schema(), "k_factor=1.5"));
    QVERIFY_THROWS_EXCEPTION(ParameterError, p.assign(s.schema(), "concavity_tolerance=steep"));
  }

  void separatesTouchingBoxesAndKeepsTableAsSupport() {
    const Scan scan = touchingBoxes();
    QVERIFY(scan.hasGroundTruth());
    const Segmenter& s = SegmenterRegistry::instance().get("lccp");
    const Segmentation r = s.segment(scan, s.defaults(), nullptr);
    QCOMPARE(r.labels.size(), scan.size());
    QCOMPARE(r.segment_labels.size(), scan.size());

    const auto gt = scan.groundTruthObjects();
    const auto dom = dominantLabels(gt, r.labels);
    QCOMPARE(int(dom.size()), 2);
    const auto low = dom.begin()->second, tall = std::next(dom.begin())->second;
    QVERIFY2(low.first != 0 && tall.first != 0, "each box must be an object candidate");
    QVERIFY2(low.first != tall.first, "touching boxes must be separated");
    QVERIFY2(low.second > 0.85 && tall.second > 0.85, qPrintable(QString("coverage %1 / %2").arg(low.second).arg(tall.second)));

    // The table is support: a plane diagnostic exists and no table pixel is an object candidate
    // beyond a thin rim at the boxes' feet.
    QVERIFY(!r.diagnostics.planes.empty());
    std::size_t table = 0, table_as_object = 0;
    for (std::size_t i = 0; i < scan.size(); ++i)
      if (scan.gt_labels[i] == 1 && std::isfinite(scan.cloud->points[i].z) && r.segment_labels[i]) {
        ++table;
        table_as_object += r.labels[i] ? 1 : 0;
      }
    QVERIFY(table > 1000);
    QVERIFY2(table_as_object < table / 50, qPrintable(QString("%1 of %2 table points are objects").arg(table_as_object).arg(table)));

    const auto m = evaluateSegmentation(gt, r.labels, r.width, r.height);
    QVERIFY2(m.overlap_f > 0.9, qPrintable(QString("overlap F %1").arg(m.overlap_f)));
    QCOMPARE(int(m.predicted_objects), 2);

    // Every valid point inside the crop box comes back with a segment.
    std::size_t inside = 0, labelled = 0;
    for (std::size_t i = 0; i < scan.size(); ++i) {
      const auto& p = scan.cloud->points[i];
      if (!std::isfinite(p.z) || std::abs(p.x) > 0.5f || std::abs(p.y) > 0.5f || p.z < 0.4f || p.z > 1.5f) continue;
      ++inside;
      labelled += r.segment_labels[i] ? 1 : 0;
    }
    QVERIFY(labelled > inside * 97 / 100);
  }

  /// Rule 1b: in the library's tabletop-2 LCCP joins the table to the coffee machine's base
  /// plate across a convex edge, so no segment is flat enough for support and the whole table
  /// with the machine is one oversized background segment. Its widest plane is split off as
  /// support, and the machine comes back as a candidate.
  void supportsJoinedToObjectsAreSplitOff() {
    const auto c = rasor::test::compareSetting("lccp", "tabletop/tabletop-2.json", 0, "split_supports=false");
    QVERIFY2(c.f >= 0.8 && c.f > c.f_off + 0.15, qPrintable(QString("F %1, without splitting %2").arg(c.f).arg(c.f_off)));
    QVERIFY(c.on.diagnostics.planes.size() > c.off.diagnostics.planes.size());
    // Same seed, same labels.
    QVERIFY(rasor::test::compareSetting("lccp", "tabletop/tabletop-2.json", 0, "split_supports=false").on.labels ==
            c.on.labels);
  }

  /// Rule 0: the table's interior is taken out before the supervoxels grow, and what stands on
  /// the table comes back as without the shortcut, flat things included.
  void supportFirstLeavesTheObjectsAsTheyWere() {
    const Scan scan = flatThingsOnTheTable();
    const Segmenter& s = SegmenterRegistry::instance().get("lccp");
    ParameterSet off = s.defaults();
    off.assign(s.schema(), "support_first=false");
    const Segmentation r = s.segment(scan, s.defaults(), nullptr), r_off = s.segment(scan, off, nullptr);
    const auto [interior, voxels] = interiorNote(r);
    QVERIFY2(interior > voxels / 2, qPrintable(QString("interior %1 of %2 voxels").arg(interior).arg(voxels)));
    QCOMPARE(interiorNote(r_off).first, 0L);

    const auto gt = scan.groundTruthObjects();
    const auto dom = dominantLabels(gt, r.labels), dom_off = dominantLabels(gt, r_off.labels);
    QCOMPARE(int(dom.size()), 4);
    std::vector<std::uint32_t> seen;
    for (const auto& [id, best] : dom) {
      QVERIFY2(best.first != 0 && best.second > 0.85,
               qPrintable(QString("object %1: label %2 covers %3").arg(id).arg(best.first).arg(best.second)));
      QVERIFY2(best.second > dom_off.at(id).second - 0.05,
               qPrintable(QString("object %1 covered %2, without rule 0 %3").arg(id).arg(best.second).arg(dom_off.at(id).second)));
      QVERIFY2(std::find(seen.begin(), seen.end(), best.first) == seen.end(), "two objects share a candidate");
      seen.push_back(best.first);
    }
    QCOMPARE(int(r.objectCount()), 4);
  }

  /// Rule 0 joins the interior to the segments that meet it flat before any rule judges them. In
  /// the library's desk-3 the keyboard (2.3 cm, unknown) lies near the desk's front edge: the strip
  /// of desk in front of it is no interior, LCCP joins it to the keyboard, and alone that strip
  /// is neither wide enough for a support nor short enough for an object. Joined to the interior
  /// it is the desk again, whose plane rule 1b splits the keyboard off as without the shortcut.
  void flatNeighboursJoinTheInteriorFirst() {
    const auto c = rasor::test::compareSetting("lccp", "desk/desk-3.json", 0, "support_first=false");
    QVERIFY(interiorNote(c.on).first > 0);
    const Scene scene = openScene(sourceDir() + "/scenes/desk/desk-3.json", 1);
    const auto gt = scene.scan(0).groundTruthObjects();
    const auto keyboard = dominantLabels(gt, c.on.labels).at(1), keyboard_off = dominantLabels(gt, c.off.labels).at(1);
    // Measured: 0.77 with and without rule 0; without the join the keyboard is table (label 0).
    QVERIFY2(keyboard.first != 0 && keyboard.second > 0.7 && keyboard.second >= keyboard_off.second - 0.02,
             qPrintable(QString("keyboard covered %1 (label %2), without rule 0 %3")
                            .arg(keyboard.second).arg(keyboard.first).arg(keyboard_off.second)));
  }

  void deterministic() {
    const Scan scan = touchingBoxes();
    const Segmenter& s = SegmenterRegistry::instance().get("lccp");
    const auto a = s.segment(scan, s.defaults(), nullptr), b = s.segment(scan, s.defaults(), nullptr);
    QVERIFY(a.labels == b.labels);
    QVERIFY(a.segment_labels == b.segment_labels);
  }

  void emptyAllNanAndTinyGiveZeroSegments() {
    const Segmenter& s = SegmenterRegistry::instance().get("lccp");
    Scan empty;
    auto r = s.segment(empty, s.defaults(), nullptr);
    QCOMPARE(r.segments.size(), std::size_t(0));
    QCOMPARE(r.labels.size(), std::size_t(0));

    Scan nan;
    nan.cloud->resize(64 * 48);
    nan.cloud->width = 64;
    nan.cloud->height = 48;
    for (auto& p : nan.cloud->points) p.x = p.y = p.z = NAN;
    r = s.segment(nan, s.defaults(), nullptr);
    QCOMPARE(r.segments.size(), std::size_t(0));
    QCOMPARE(r.labels.size(), nan.size());
    QVERIFY(std::all_of(r.labels.begin(), r.labels.end(), [](std::uint32_t l) { return l == 0; }));

    Scan tiny;  // three points: too few for any supervoxel normal
    for (float x : {0.f, 0.01f, 0.02f}) {
      PointT p;
      p.x = x; p.y = 0; p.z = 1;
      tiny.cloud->push_back(p);
    }
    r = s.segment(tiny, s.defaults(), nullptr);
    QCOMPARE(r.labels.size(), std::size_t(3));
    QCOMPARE(r.objectCount(), std::size_t(0));

    // A few scattered voxels: supervoxel seeding finds nothing or next to nothing; must not crash.
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-0.2f, 0.2f);
    for (int n : {5, 12, 40, 200}) {
      Scan sparse;
      for (int i = 0; i < n; ++i) {
        PointT p;
        p.x = u(rng); p.y = u(rng); p.z = 1.f + u(rng);
        sparse.cloud->push_back(p);
      }
      r = s.segment(sparse, s.defaults(), nullptr);
      QCOMPARE(r.labels.size(), std::size_t(n));
      QVERIFY(r.objectCount() <= std::size_t(n));
    }
  }
};

QTEST_APPLESS_MAIN(TestLccp)
#include "tst_lccp.moc"
