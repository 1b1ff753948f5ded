// The `sci` segmenter (Scene Interpretation) on virtual-Kinect scenes with a known answer:
// stacked support surfaces yield every object exactly once, surfaces come back as background
// with their hulls as diagnostics, the up vector follows the sensor orientation, and results are
// deterministic.
#include <QtTest>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "common/shared_preprocess.h"
#include "core/common/error.h"
#include "core/common/json.h"
#include "core/scoring/metrics.h"
#include "core/segmentation/sci.h"
#include "core/segmentation/segmenter.h"
#include "core/synth/virtual_kinect.h"

using namespace rasor;

namespace {

/// Seen by the virtual Kinect from 1.3 m at 35 deg elevation: a low table in front and a shelf
/// board 30 cm higher behind it (so the upper surface hides part of the space above the lower
/// one from nothing, but its prism reaches down over the table's far half). One box stands on
/// the table below the shelf's front edge, one on the shelf, one on the table's front half.
Scan stackedSurfaces(std::uint32_t seed = 3) {
  const nlohmann::json scene = parseJson(R"({
    "name": "sci-stacked", "group": "tests", "seed": 3,
    "camera": {"target": [0.0, 0.15, 0.85], "elevation_deg": 35, "azimuth_deg": 0, "distance": 1.3, "up": [0, 0, 1]},
    "furniture": [
      {"name": "table", "type": "box", "position": [0.0, 0.0, 0.705], "size": [1.0, 0.7, 0.03], "material": [150, 150, 150]},
      {"name": "shelf", "type": "box", "position": [0.0, 0.42, 1.005], "size": [0.9, 0.3, 0.03], "material": [140, 120, 100]}
    ],
    "objects": [
      {"name": "FRONT", "pose": {"position": [-0.2, -0.15, 0.72], "yaw_deg": 15},
       "primitives": [{"type": "box", "position": [0, 0, 0.07], "size": [0.10, 0.08, 0.14], "material": [190, 40, 35]}]},
      {"name": "UNDER", "pose": {"position": [0.15, 0.18, 0.72], "yaw_deg": -10},
       "primitives": [{"type": "cylinder", "position": [0, 0, 0.08], "radius": 0.04, "height": 0.16, "material": [40, 160, 60]}]},
      {"name": "ON_SHELF", "pose": {"position": [0.0, 0.42, 1.02], "yaw_deg": 0},
       "primitives": [{"type": "box", "position": [0, 0, 0.06], "size": [0.12, 0.08, 0.12], "material": [40, 60, 190]}]}
    ]})", "tst_sci");
  return synth::renderScan(*synth::parseSceneDescription(scene, "tst_sci"), 0, seed);
}

/// "size:gt-label:share" for every predicted object, to explain a wrong object count.
std::string describe(const Scan& scan, const Segmentation& r) {
  std::map<std::uint32_t, std::map<std::uint32_t, int>> counts;
  for (std::size_t i = 0; i < scan.size(); ++i)
    if (r.labels[i]) ++counts[r.labels[i]][scan.gt_labels[i] / 10];
  std::string out;
  for (const auto& [l, c] : counts) {
    int n = 0, best = 0;
    std::uint32_t g = 0;
    for (const auto& [gl, k] : c) {
      n += k;
      if (k > best) best = k, g = gl;
    }
    out += " " + std::to_string(n) + ":" + std::to_string(g) + ":" + std::to_string(int(100.0 * best / n)) + "%";
  }
  return out;
}

const Segmenter& sci() { return SegmenterRegistry::instance().get("sci"); }

}  // namespace

class TestSci : public QObject {
  Q_OBJECT
 private slots:
  void upVectorFromOrientation() {
    const Eigen::Vector3f level = upFromOrientation(0, 0);
    QVERIFY((level - Eigen::Vector3f(0, -1, 0)).norm() < 1e-6f);
    // Pitched down by 30 deg: the world's up leans towards the sensor (-z) by 30 deg.
    const Eigen::Vector3f pitched = upFromOrientation(30, 0);
    QVERIFY((pitched - Eigen::Vector3f(0, -std::cos(M_PI / 6), -std::sin(M_PI / 6))).norm() < 1e-5f);
    const Eigen::Vector3f rolled = upFromOrientation(0, 20);
    QVERIFY(std::abs(rolled.norm() - 1.f) < 1e-6f);
    QVERIFY(rolled.x() > 0.3f && rolled.y() < -0.9f);
  }

  /// Every object is found once, on the surface it stands on; none is duplicated by the lower
  /// surface's prism, and both surfaces are background with hulls.
  void stackedSurfacesGiveEveryObjectOnce() {
    const Scan scan = stackedSurfaces();
    QVERIFY(scan.hasGroundTruth());
    const auto gt = scan.groundTruthObjects();

    for (const char* up : {"scan", "dominant_plane"}) {
      ParameterSet p = sci().defaults();
      p.assign(sci().schema(), std::string("up_source=") + up);
      const Segmentation r = sci().segment(scan, p, nullptr);
      QCOMPARE(r.labels.size(), scan.size());
      const auto m = evaluateSegmentation(gt, r.labels, r.width, r.height);
      qInfo("up from %s: %zu objects, overlap F %.3f, %%75 %.2f; objects (points:gt:share)%s", up, r.objectCount(),
            m.overlap_f, m.percent75, describe(scan, r).c_str());
      QCOMPARE(int(r.objectCount()), 3);
      QVERIFY2(m.overlap_f > 0.85, qPrintable(QString("overlap F %1").arg(m.overlap_f)));
      QCOMPARE(m.percent75, 1.0);

      // Object segments are disjoint: no point claimed by two surfaces' prisms.
      std::set<int> seen;
      for (const auto& s : r.segments)
        if (s.isObject())
          for (int i : s.indices) QVERIFY2(seen.insert(i).second, "a point belongs to two object segments");

      // Both surfaces were found, at different heights, with concave hulls, and are background.
      QVERIFY2(r.diagnostics.planes.size() >= 2, qPrintable(QString("%1 planes").arg(r.diagnostics.planes.size())));
      std::vector<float> heights;
      for (const auto& pl : r.diagnostics.planes) {
        QVERIFY(!pl.hull_rings.empty());
        QVERIFY(pl.hull_rings.front().size() >= 3);
        heights.push_back(pl.height);
      }
      // Object tops are planes too; the shelf board must be among them, 30 cm above the table.
      bool shelf_above_table = false;
      for (float a : heights)
        for (float b : heights) shelf_above_table |= b - a > 0.27f && b - a < 0.33f;
      QVERIFY2(shelf_above_table, "no pair of surfaces 30 cm apart");
      int background = 0;
      for (const auto& s : r.segments) background += s.isObject() ? 0 : 1;
      QVERIFY(background >= 2);
      // The table under the shelf is not an object.
      std::size_t support = 0, support_as_object = 0;
      for (std::size_t i = 0; i < scan.size(); ++i)
        if (scan.gt_labels[i] == 1) {
          ++support;
          support_as_object += r.labels[i] ? 1 : 0;
        }
      QVERIFY2(double(support_as_object) < 0.02 * double(support), "support surfaces came back as objects");
    }
  }

  void deterministic() {
    const Scan scan = stackedSurfaces(7);
    const Segmentation a = sci().segment(scan, sci().defaults(), nullptr);
    const Segmentation b = sci().segment(scan, sci().defaults(), nullptr);
    QVERIFY(a.labels == b.labels);
    QVERIFY(a.segment_labels == b.segment_labels);
  }

  /// A sweep shares one Preprocessed (and its DerivedCache: the up-facing voxels) between the
  /// parameter sets of a scan; every set must still give what a fresh run gives.
  void sharedDerivedResultsChangeNothing() {
    const Scan scan = stackedSurfaces(5);
    test::SharedPreprocessing shared;
    std::vector<ParameterSet> sets(4, sci().defaults());
    sets[1].assign(sci().schema(), "plane_leaf=0.04");
    sets[2].assign(sci().schema(), "object_min_size=100");
    sets[3].assign(sci().schema(), "normal_angle=20");
    const std::string diff = test::firstDifference(sci(), scan, sets, shared);
    QVERIFY2(diff.empty(), diff.c_str());
    // One set of up-facing voxels for the three sets with the default normal angle, one more for 20 deg.
    QVERIFY(shared.pre);
    QCOMPARE(shared.pre->derived->size(), std::size_t(2));
  }

  void badParametersAreRejected() {
    ParameterSet p = sci().defaults();
    QVERIFY_THROWS_EXCEPTION(Error, p.assign(sci().schema(), "up_source=sideways"));
    QVERIFY_THROWS_EXCEPTION(Error, p.assign(sci().schema(), "normal_k=0"));
    QVERIFY_THROWS_EXCEPTION(Error, p.assign(sci().schema(), "plane_leaf=abc"));
  }
};

QTEST_APPLESS_MAIN(TestSci)
#include "tst_sci.moc"
