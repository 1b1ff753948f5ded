// Crop box + colour-averaging voxel grid + back-projection, and the euclidean baseline segmenter.
#include <QtTest>

#include <cmath>
#include <random>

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
