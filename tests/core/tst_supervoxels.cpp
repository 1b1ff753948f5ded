// RASOR's supervoxel stage and convexity merging (core/geometry/supervoxels.h) on synthetic voxel
// clouds with known answers: two planes meeting at a convex edge stay one segment, at a concave
// edge they come apart; a box on a table is one segment and the table another; the result does
// not depend on the number of OpenMP threads.
#include <QtTest>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include "core/geometry/supervoxels.h"
#include "core/preprocess/preprocess.h"

using namespace rasor;

namespace {

/// Samples of a surface (2 mm apart) voxelized at 1 cm by the preprocessing, as lccp sees a scan.
struct VoxelScene {
  Preprocessed pre;
  SupervoxelSettings sv;
  ConvexitySettings cx;
};

VoxelScene voxelize(const Cloud& samples) {
  PreprocessParams p;
  p.crop = false;
  p.leaf = 0.01f;
  VoxelScene s;
  s.pre = preprocessUncached(samples, p);
  // lccp's shipped defaults (lccp.cpp).
  s.sv.voxel_edge = p.leaf;
  s.sv.grid_origin = s.pre.grid_origin;
  s.sv.seed_resolution = 0.04f;
  s.sv.colour_importance = 0.f;
  s.sv.spatial_importance = 1.f;
  s.sv.normal_importance = 4.f;
  s.sv.refine_iterations = 0;
  s.cx.concavity_tolerance = 10.f;
  s.cx.sanity_check = true;
  s.cx.voxel_edge = p.leaf;
  s.cx.seed_resolution = s.sv.seed_resolution;
  return s;
}

void addPoint(Cloud& c, const Eigen::Vector3f& v) {
  PointT p;
  p.x = v.x(), p.y = v.y(), p.z = v.z();
  p.r = p.g = p.b = 128;
  p.a = 255;
  c.push_back(p);
}

/// z = 1 + slope |x| in the sensor frame (the sensor at the origin looks along +z): slope > 0 is
/// a ridge towards the sensor (convex, like a box's edge), slope < 0 a valley (concave, like the
/// foot of an object on a table). 30 x 30 cm, the two faces at 90 degrees for |slope| = 1.
Cloud foldedPlanes(float slope) {
  Cloud c;
  for (float x = -0.15f; x <= 0.15f; x += 0.002f)
    for (float y = -0.15f; y <= 0.15f; y += 0.002f) addPoint(c, {x, y, 1.2f + slope * std::abs(x)});
  return c;
}

/// A 10 cm cube on a 60 x 60 cm table, seen from 70 cm at 45 degrees elevation: only the faces
/// that face the sensor are sampled. World z is up; points are returned in the sensor frame.
/// `label` gets 1 for table samples, 2 for box samples.
Cloud boxOnTable(std::vector<int>& label) {
  const Eigen::Vector3f eye(0.f, -0.5f, 0.5f), target(0.f, 0.f, 0.05f), up(0.f, 0.f, 1.f);
  const Eigen::Vector3f f = (target - eye).normalized(), r = f.cross(up).normalized(), d = f.cross(r);
  Eigen::Matrix3f R;
  R.row(0) = r, R.row(1) = d, R.row(2) = f;
  Cloud c;
  auto face = [&](const Eigen::Vector3f& normal, const std::function<bool(Eigen::Vector3f&, float, float)>& at,
                  int l) {
    for (float u = -0.3f; u <= 0.3f; u += 0.002f)
      for (float v = -0.3f; v <= 0.3f; v += 0.002f) {
        Eigen::Vector3f p;
        if (!at(p, u, v)) continue;
        if (normal.dot((eye - p).normalized()) < 0.05f) continue;  // facing away or grazing
        addPoint(c, R * (p - eye));
        label.push_back(l);
      }
  };
  const float h = 0.05f;
  face({0, 0, 1}, [&](Eigen::Vector3f& p, float u, float v) {
    p = {u, v, 0.f};
    return std::abs(u) > h || std::abs(v) > h;
  }, 1);
  face({0, 0, 1}, [&](Eigen::Vector3f& p, float u, float v) {
    p = {u, v, 2 * h};
    return std::abs(u) <= h && std::abs(v) <= h;
  }, 2);
  face({0, -1, 0}, [&](Eigen::Vector3f& p, float u, float v) {
    p = {u, -h, v + h};
    return std::abs(u) <= h && std::abs(v) <= h;
  }, 2);
  face({-1, 0, 0}, [&](Eigen::Vector3f& p, float u, float v) {
    p = {-h, u, v + h};
    return std::abs(u) <= h && std::abs(v) <= h;
  }, 2);
  return c;
}

/// Per voxel: its segment (-1 without supervoxel).
std::vector<int> voxelSegments(const VoxelScene& s, SupervoxelGraph* graph_out = nullptr) {
  const SupervoxelGraph g = computeSupervoxels(*s.pre.cloud, s.sv);
  const std::vector<std::uint32_t> seg = convexSegments(g, s.cx);
  std::vector<int> out(s.pre.cloud->size(), -1);
  for (std::size_t v = 0; v < out.size(); ++v)
    if (g.voxel_supervoxel[v] >= 0) out[v] = static_cast<int>(seg[g.voxel_supervoxel[v]]);
  if (graph_out) *graph_out = g;
  return out;
}

/// The most frequent segment among `members` and its share.
std::pair<int, double> dominant(const std::vector<int>& segment, const std::vector<int>& members) {
  std::map<int, int> count;
  for (int v : members) ++count[segment[v]];
  const auto best = std::max_element(count.begin(), count.end(), [](auto& a, auto& b) { return a.second < b.second; });
  return {best->first, members.empty() ? 0.0 : double(best->second) / members.size()};
}

}  // namespace

class TestSupervoxels : public QObject {
  Q_OBJECT
 private slots:
  void everyVoxelOfASurfaceGetsASupervoxel() {
    const VoxelScene s = voxelize(foldedPlanes(1.f));
    SupervoxelGraph g;
    const auto seg = voxelSegments(s, &g);
    QVERIFY(s.pre.cloud->size() > 1000);
    QVERIFY(std::all_of(seg.begin(), seg.end(), [](int l) { return l >= 0; }));
    // About one supervoxel per 3.5 cm seed cell of the surface: 2 x 0.3 x 0.21 m^2 (slope 1).
    QVERIFY2(g.supervoxels.size() > 40 && g.supervoxels.size() < 200, qPrintable(QString::number(g.supervoxels.size())));
    for (const auto& sv : g.supervoxels) {
      QVERIFY(sv.voxels > 0);
      QVERIFY(std::abs(sv.normal.norm() - 1.f) < 1e-4f);
      QVERIFY(sv.normal.dot(sv.centroid) < 0.f);  // faces the sensor
    }
    for (const auto& [a, b] : g.edges) QVERIFY(a < b && b < g.supervoxels.size());
    QVERIFY(std::is_sorted(g.edges.begin(), g.edges.end()));
  }

  void convexEdgeKeepsOneSegment() {
    const VoxelScene s = voxelize(foldedPlanes(1.f));
    const auto seg = voxelSegments(s);
    std::vector<int> all(seg.size());
    for (std::size_t v = 0; v < all.size(); ++v) all[v] = static_cast<int>(v);
    const auto [label, share] = dominant(seg, all);
    QVERIFY(label >= 0);
    QVERIFY2(share > 0.97, qPrintable(QString("one segment holds %1").arg(share)));
  }

  void concaveEdgeSplits() {
    const VoxelScene s = voxelize(foldedPlanes(-1.f));
    const auto seg = voxelSegments(s);
    std::vector<int> left, right;
    for (std::size_t v = 0; v < seg.size(); ++v) {
      const float x = s.pre.cloud->points[v].x;
      if (x < -0.02f) left.push_back(static_cast<int>(v));
      if (x > 0.02f) right.push_back(static_cast<int>(v));
    }
    const auto l = dominant(seg, left), r = dominant(seg, right);
    QVERIFY2(l.first != r.first, "the two faces of a concave fold must be separate segments");
    QVERIFY2(l.second > 0.95 && r.second > 0.95, qPrintable(QString("%1 / %2").arg(l.second).arg(r.second)));
  }

  void boxAndTableAreSeparate() {
    std::vector<int> sample_label;
    const Cloud samples = boxOnTable(sample_label);
    const VoxelScene s = voxelize(samples);
    const auto seg = voxelSegments(s);
    // A voxel is the box's when most of its samples are.
    std::vector<int> box_votes(seg.size(), 0), table_votes(seg.size(), 0);
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const int v = s.pre.point_to_voxel[i];
      (sample_label[i] == 2 ? box_votes : table_votes)[v]++;
    }
    std::vector<int> box, table;
    for (std::size_t v = 0; v < seg.size(); ++v)
      (box_votes[v] > table_votes[v] ? box : table).push_back(static_cast<int>(v));
    QVERIFY(box.size() > 150 && table.size() > 1500);
    const auto b = dominant(seg, box), t = dominant(seg, table);
    QVERIFY2(b.first != t.first, "box and table must be separate segments");
    QVERIFY2(b.second > 0.9 && t.second > 0.95, qPrintable(QString("box %1, table %2").arg(b.second).arg(t.second)));
    // No box voxel lands in the table's segment beyond a thin rim at its foot.
    int box_in_table = 0;
    for (int v : box) box_in_table += seg[v] == t.first ? 1 : 0;
    QVERIFY2(box_in_table < int(box.size()) / 10, qPrintable(QString::number(box_in_table)));
  }

  void sameResultForAnyThreadCount() {
    std::vector<int> sample_label;
    VoxelScene s = voxelize(boxOnTable(sample_label));
    s.sv.refine_iterations = 1;  // the refinement path too
    s.cx.min_segment_size = 2;
    const int before = omp_get_max_threads();
    std::vector<SupervoxelGraph> graphs;
    std::vector<std::vector<std::uint32_t>> segments;
    for (int threads : {1, 2, 3}) {
      omp_set_num_threads(threads);
      graphs.push_back(computeSupervoxels(*s.pre.cloud, s.sv));
      segments.push_back(convexSegments(graphs.back(), s.cx));
    }
    omp_set_num_threads(before);
    for (std::size_t k = 1; k < graphs.size(); ++k) {
      QVERIFY(graphs[k].voxel_supervoxel == graphs[0].voxel_supervoxel);
      QVERIFY(graphs[k].edges == graphs[0].edges);
      QVERIFY(segments[k] == segments[0]);
      QCOMPARE(graphs[k].supervoxels.size(), graphs[0].supervoxels.size());
      for (std::size_t t = 0; t < graphs[0].supervoxels.size(); ++t) {
        QVERIFY(graphs[k].supervoxels[t].centroid == graphs[0].supervoxels[t].centroid);
        QVERIFY(graphs[k].supervoxels[t].normal == graphs[0].supervoxels[t].normal);
      }
    }
  }

  void degenerateInputs() {
    SupervoxelSettings sv = voxelize(foldedPlanes(1.f)).sv;
    ConvexitySettings cx;
    Cloud empty;
    auto g = computeSupervoxels(empty, sv);
    QVERIFY(g.supervoxels.empty() && g.voxel_supervoxel.empty());
    QVERIFY(convexSegments(g, cx).empty());
    Cloud few;  // a line of three voxels: no plane, but it must not fail
    for (float x : {0.f, 0.01f, 0.02f}) addPoint(few, {x, 0.f, 1.f});
    PointT nan;
    nan.x = nan.y = nan.z = NAN;
    few.push_back(nan);
    g = computeSupervoxels(few, sv);
    QCOMPARE(g.voxel_supervoxel.size(), std::size_t(4));
    QCOMPARE(g.voxel_supervoxel[3], -1);
    QCOMPARE(convexSegments(g, cx).size(), g.supervoxels.size());
  }
};

QTEST_APPLESS_MAIN(TestSupervoxels)
#include "tst_supervoxels.moc"
