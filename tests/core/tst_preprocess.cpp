// Crop box + colour-averaging voxel grid + back-projection, and the euclidean baseline segmenter.
#include <QtTest>

#include <omp.h>

#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <random>
#include <tuple>

#include "core/geometry/clustering.h"
#include "core/geometry/plane.h"
#include "core/preprocess/preprocess.h"
#include "core/segmentation/segmenter.h"

using namespace rasor;

namespace {
PointT pt(float x, float y, float z, std::uint8_t r = 100, std::uint8_t g = 100, std::uint8_t b = 100) {
  PointT p;
  p.x = x; p.y = y; p.z = z; p.r = r; p.g = g; p.b = b; p.a = 255;
  return p;
}

/// A horizontal table (sensor y = 0.3 below the camera) with two boxes standing 20 cm apart.
Scan tableWithTwoBoxes() {
  Scan s;
  auto& c = *s.cloud;
  for (float x = -0.4f; x <= 0.4f; x += 0.005f)
    for (float z = 0.7f; z <= 1.3f; z += 0.005f) c.push_back(pt(x, 0.3f, z, 150, 120, 80));
  for (float cx : {-0.15f, 0.15f})
    for (float x = cx - 0.04f; x <= cx + 0.04f; x += 0.005f)
      for (float y = 0.3f - 0.1f; y < 0.3f - 0.005f; y += 0.005f) c.push_back(pt(x, y, 0.95f, 20, 200, 20));
  c.width = static_cast<std::uint32_t>(c.size());
  c.height = 1;
  return s;
}
/// The voxel grid as one pass over the points defines it: voxels numbered by first appearance,
/// sums in double in point order. preprocessUncached splits the points in two halves, one
/// thread each, and must give exactly this.
Preprocessed onePass(const Cloud& in, const PreprocessParams& p) {
  Preprocessed out;
  out.point_to_voxel.assign(in.size(), -1);
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(INFINITY), hi = -lo;
  std::vector<int> keep;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const Eigen::Vector3f q = in.points[i].getVector3fMap();
    if (!q.allFinite() || (p.crop && ((q.array() < p.box_min.array()).any() || (q.array() > p.box_max.array()).any())))
      continue;
    keep.push_back(static_cast<int>(i));
    lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  }
  if (keep.empty()) return out;
  out.grid_origin = lo;
  const Eigen::Vector3i dims = ((hi - lo) / p.leaf).array().floor().cast<int>() + 1;
  std::map<std::tuple<int, int, int>, int> id;
  std::vector<std::array<double, 6>> sum;
  for (int i : keep) {
    const auto& q = in.points[i];
    const auto key = std::make_tuple(std::min(dims.x() - 1, static_cast<int>((q.x - lo.x()) * (1.f / p.leaf))),
                                     std::min(dims.y() - 1, static_cast<int>((q.y - lo.y()) * (1.f / p.leaf))),
                                     std::min(dims.z() - 1, static_cast<int>((q.z - lo.z()) * (1.f / p.leaf))));
    const auto [it, fresh] = id.try_emplace(key, static_cast<int>(sum.size()));
    if (fresh) {
      sum.push_back({0, 0, 0, 0, 0, 0});
      out.voxel_size.push_back(0);
    }
    auto& a = sum[it->second];
    a[0] += q.x, a[1] += q.y, a[2] += q.z, a[3] += q.r, a[4] += q.g, a[5] += q.b;
    ++out.voxel_size[it->second];
    out.point_to_voxel[i] = it->second;
  }
  for (std::size_t v = 0; v < sum.size(); ++v) {
    const double inv = 1.0 / out.voxel_size[v];
    out.cloud->push_back(pt(static_cast<float>(sum[v][0] * inv), static_cast<float>(sum[v][1] * inv),
                            static_cast<float>(sum[v][2] * inv), static_cast<std::uint8_t>(std::lround(sum[v][3] * inv)),
                            static_cast<std::uint8_t>(std::lround(sum[v][4] * inv)),
                            static_cast<std::uint8_t>(std::lround(sum[v][5] * inv))));
  }
  return out;
}

bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }
}  // namespace

class TestPreprocess : public QObject {
  Q_OBJECT
 private slots:
  void voxelAveragesPositionAndColour() {
    Cloud c;
    c.push_back(pt(0.001f, 0.001f, 1.001f, 0, 0, 0));
    c.push_back(pt(0.003f, 0.003f, 1.003f, 200, 100, 50));
    c.push_back(pt(0.5f, 0.f, 1.0f));  // cropped by x_max 0.45 below
    c.push_back(pt(NAN, 0.f, 1.f));
    c.push_back(pt(0.0155f, 0.001f, 1.001f, 10, 10, 10));
    PreprocessParams p;
    p.box_max.x() = 0.45f;
    const auto out = preprocess(c, p);
    QCOMPARE(out.cloud->size(), std::size_t(2));
    QCOMPARE(out.point_to_voxel, (std::vector<int>{0, 0, -1, -1, 1}));
    QCOMPARE(int(out.cloud->points[0].r), 100);
    QCOMPARE(int(out.cloud->points[0].g), 50);
    QCOMPARE(int(out.cloud->points[0].b), 25);
    QVERIFY(std::abs(out.cloud->points[0].x - 0.002f) < 1e-6f);
    QCOMPARE(out.voxel_size, (std::vector<int>{2, 1}));
    QCOMPARE(out.backProject({7, 9}), (std::vector<std::uint32_t>{7, 7, 0, 0, 9}));
    const auto ex = out.expand({{1}, {0}});
    QCOMPARE(ex[0], (std::vector<int>{4}));
    QCOMPARE(ex[1], (std::vector<int>{0, 1}));
  }

  /// A frame-sized organised cloud whose halves share voxels (a slanted surface crossing the
  /// middle row, NaN holes, colour noise), and the same with an empty first half: the two-half
  /// result equals the one-pass reference bit for bit, with one OpenMP thread and with two, and
  /// a second call on the kept grids too.
  void twoHalvesGiveTheOnePassVoxels() {
    Cloud c;
    constexpr std::uint32_t kWidth = 640, kHeight = 480;  // above the two-thread threshold
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> noise(-0.004f, 0.004f);
    std::uniform_int_distribution<int> colour(0, 255);
    for (std::uint32_t r = 0; r < kHeight; ++r)
      for (std::uint32_t k = 0; k < kWidth; ++k) {
        // Seven rows per 1 cm: rows 238-244 (the halves meet at row 240) share voxels.
        const float x = (k - 320.f) / 600.f, y = (r - 240.f) / 700.f;
        const bool hole = (r / 9 + k / 13) % 7 == 0;
        c.push_back(hole ? pt(NAN, NAN, NAN)
                         : pt(x, y, 0.9f + 0.4f * y + noise(rng), static_cast<std::uint8_t>(colour(rng)),
                              static_cast<std::uint8_t>(colour(rng)), static_cast<std::uint8_t>(colour(rng))));
      }
    c.width = kWidth;
    c.height = kHeight;
    // The same frame with its upper half invalid: the first half keeps no point at all.
    Cloud lower = c;
    for (std::size_t i = 0; i < lower.size() / 2; ++i) lower.points[i].x = lower.points[i].y = lower.points[i].z = NAN;
    PreprocessParams p;
    const int threads = omp_get_max_threads();
    for (const Cloud* frame : {&c, &lower}) {
      const Preprocessed want = onePass(*frame, p);
      QVERIFY2(want.cloud->size() > 1000, qPrintable(QString::number(want.cloud->size())));
      for (const int t : {1, 2, 2}) {
        omp_set_num_threads(t);
        const Preprocessed got = preprocessUncached(*frame, p);
        QCOMPARE(got.point_to_voxel, want.point_to_voxel);
        QCOMPARE(got.voxel_size, want.voxel_size);
        QCOMPARE(got.cloud->size(), want.cloud->size());
        for (std::size_t v = 0; v < want.cloud->size(); ++v) {
          const auto &a = got.cloud->points[v], &b = want.cloud->points[v];
          QVERIFY2(sameBits(a.x, b.x) && sameBits(a.y, b.y) && sameBits(a.z, b.z) && a.rgba == b.rgba,
                   qPrintable(QString("voxel %1 of %2 threads").arg(v).arg(t)));
        }
      }
    }
    omp_set_num_threads(threads);
  }

  void leafZeroKeepsEveryPoint() {
    Cloud c;
    for (int i = 0; i < 10; ++i) c.push_back(pt(0.f, 0.f, 1.f));
    PreprocessParams p;
    p.leaf = 0;
    QCOMPARE(preprocess(c, p).cloud->size(), std::size_t(10));
  }

  void ransacFindsTheTable() {
    const Scan s = tableWithTwoBoxes();
    RansacOptions o;
    o.distance = 0.01f;
    const auto fit = ransacPlane(*s.cloud, {}, o);
    QVERIFY(fit.valid());
    QVERIFY(std::abs(std::abs(fit.coefficients[1]) - 1.f) < 1e-3f);
    QVERIFY(std::abs(std::abs(fit.coefficients[3]) - 0.3f) < 2e-3f);
    const auto again = ransacPlane(*s.cloud, {}, o);
    QCOMPARE(again.inliers, fit.inliers);  // seeded: identical
  }

  void euclideanClustersAreSeparatedByGaps() {
    Cloud c;
    for (int i = 0; i < 20; ++i) c.push_back(pt(0.01f * i, 0, 1));
    for (int i = 0; i < 15; ++i) c.push_back(pt(1 + 0.01f * i, 0, 1));
    c.push_back(pt(5, 5, 5));
    const auto cl = euclideanClusters(c, {}, 0.015f, 2, 1000);
    QCOMPARE(cl.size(), std::size_t(2));
    QCOMPARE(cl[0].size(), std::size_t(20));
    QCOMPARE(cl[1].size(), std::size_t(15));
  }

  void euclideanSegmenterFindsTwoBoxes() {
    const auto& seg = SegmenterRegistry::instance().get("euclidean");
    const Scan s = tableWithTwoBoxes();
    auto params = seg.defaults();
    const auto r = seg.segment(s, params);
    QCOMPARE(r.objectCount(), std::size_t(2));
    QCOMPARE(r.labels.size(), s.size());
    QCOMPARE(r.diagnostics.planes.size(), std::size_t(1));
    // Without plane removal everything touches: one segment.
    params.assign(seg.schema(), "remove_plane=false");
    QCOMPARE(seg.segment(s, params).objectCount(), std::size_t(1));
  }

  void emptyAndNanInputGiveNoSegments() {
    const auto& seg = SegmenterRegistry::instance().get("euclidean");
    Scan empty;
    QCOMPARE(seg.segment(empty, seg.defaults()).segments.size(), std::size_t(0));
    Scan nan;
    nan.cloud->width = 4;
    nan.cloud->height = 2;
    nan.cloud->resize(8);
    nan.cloud->width = 4;
    nan.cloud->height = 2;
    for (auto& p : nan.cloud->points) p.x = p.y = p.z = NAN;
    const auto r = seg.segment(nan, seg.defaults());
    QCOMPARE(r.segments.size(), std::size_t(0));
    QCOMPARE(r.labels, std::vector<std::uint32_t>(8, 0));
  }

  void cancellationStops() {
    std::atomic<bool> flag{true};
    CancelFlagSink sink(&flag);
    const auto& seg = SegmenterRegistry::instance().get("euclidean");
    QVERIFY_THROWS_EXCEPTION(CancelledError, seg.segment(tableWithTwoBoxes(), seg.defaults(), &sink));
  }
};

QTEST_APPLESS_MAIN(TestPreprocess)
#include "tst_preprocess.moc"
