// Realism of the virtual Kinect against real Kinect v1 scans. The same statistic is computed on
// generated tabletop scans and on real data, both are printed, and the synthetic figure must
// land in the range spanned by the real scans (widened by a stated tolerance):
//   - depth noise: residuals of support points at about 1 m range to their fitted plane
//     (mOSD learn scans, which have ground-truth support labels);
//   - colour: local colour variation on the support surface (mOSD);
//   - invalid pixels: overall fraction and the side of objects the shadow bands are on, against
//     the uncropped PCL Kinect scans (the mOSD scans were cropped by hand, so their invalid
//     fraction says nothing about the sensor), and dropout on the open support surface (mOSD).
#include <QtTest>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "core/common/build_info.h"
#include "common/testdata.h"
#include "core/geometry/plane.h"
#include "core/io/scan.h"
#include "core/synth/virtual_kinect.h"

using namespace rasor;

namespace {

bool isSupport(std::uint32_t label) { return label >= 1 && label <= 9; }

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
}

struct PlaneNoise {
  double depth_sigma = 0;  ///< std of the residuals along the viewing rays (m): the depth noise
  double perp_sigma = 0;   ///< std of the perpendicular residuals (m): depends on the view angle
  double mean_z = 0, mean_incidence_deg = 0;
  std::size_t n = 0;
};

/// Support points 0.9..1.1 m from the sensor, least-squares plane refitted on the inliers
/// (4 robust sigmas). A depth error dz moves a point along its ray and shows as a perpendicular
/// residual dz cos(incidence), so the residual divided by |n . ray| is the depth noise proper
/// and comparable between scans seen at different angles.
PlaneNoise planeNoise(const Scan& s) {
  const Cloud& c = *s.cloud;
  std::vector<int> idx;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const PointT& p = c[i];
    if (!std::isfinite(p.z) || !isSupport(s.gt_labels[i])) continue;
    const float r = p.getVector3fMap().norm();
    if (r >= 0.9f && r <= 1.1f) idx.push_back(int(i));
  }
  PlaneNoise out;
  if (idx.size() < 1000) return out;
  std::vector<int> inliers = idx;
  std::vector<double> res, cosines;
  double robust = 0;
  for (int iter = 0; iter < 4; ++iter) {
    const Eigen::Vector4f pl = fitPlaneLeastSquares(c, inliers);
    res.clear();
    cosines.clear();
    for (const int i : idx) {
      const Eigen::Vector3f p = c[std::size_t(i)].getVector3fMap();
      res.push_back(double(pl.head<3>().dot(p) + pl[3]));
      cosines.push_back(std::fabs(double(pl.head<3>().dot(p.normalized()))));
    }
    std::vector<double> a(res.size());
    std::transform(res.begin(), res.end(), a.begin(), [](double r) { return std::fabs(r); });
    robust = 1.4826 * median(a);
    inliers.clear();
    for (std::size_t k = 0; k < idx.size(); ++k)
      if (std::fabs(res[k]) < 4 * robust) inliers.push_back(idx[k]);
  }
  double perp = 0, along = 0, z = 0, inc = 0;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    z += c[std::size_t(idx[k])].z;
    inc += std::acos(cosines[k]) * 180 / M_PI;
  }
  for (std::size_t k = 0; k < idx.size(); ++k) {
    if (std::fabs(res[k]) >= 4 * robust) continue;
    perp += res[k] * res[k];
    along += res[k] * res[k] / (cosines[k] * cosines[k]);
  }
  out.perp_sigma = std::sqrt(perp / double(inliers.size()));
  out.depth_sigma = std::sqrt(along / double(inliers.size()));
  out.mean_z = z / double(idx.size());
  out.mean_incidence_deg = inc / double(idx.size());
  out.n = idx.size();
  return out;
}

/// Median over 5x5 windows fully on valid support of the per-channel colour standard deviation:
/// sensor colour noise plus fine surface texture, as the colour-based segmentation sees it.
double colourVariation(const Scan& s) {
  const Cloud& c = *s.cloud;
  const int W = int(c.width), H = int(c.height);
  std::vector<double> sd;
  for (int y = 2; y < H - 2; y += 5)
    for (int x = 2; x < W - 2; x += 5) {
      double sum[3] = {0, 0, 0}, sum2[3] = {0, 0, 0};
      bool ok = true;
      for (int dy = -2; dy <= 2 && ok; ++dy)
        for (int dx = -2; dx <= 2 && ok; ++dx) {
          const std::size_t i = std::size_t((y + dy) * W + x + dx);
          const PointT& p = c[i];
          if (!std::isfinite(p.z) || !isSupport(s.gt_labels[i])) ok = false;
          const double v[3] = {double(p.r), double(p.g), double(p.b)};
          for (int k = 0; k < 3; ++k) sum[k] += v[k], sum2[k] += v[k] * v[k];
        }
      if (!ok) continue;
      double t = 0;
      for (int k = 0; k < 3; ++k) t += std::sqrt(std::max(0.0, sum2[k] / 25 - (sum[k] / 25) * (sum[k] / 25)));
      sd.push_back(t / 3);
    }
  return median(sd);
}

double invalidFraction(const Scan& s) { return 1.0 - double(s.validCount()) / double(s.size()); }

struct ShadowSides {
  std::size_t left_of_object = 0, right_of_object = 0;  ///< invalid pixels in such runs
  double leftShare() const { return double(left_of_object) / double(std::max<std::size_t>(1, left_of_object + right_of_object)); }
};

/// Invalid runs of 4..40 px along a row between two valid pixels whose depths differ by more
/// than 3 cm: a shadow band beside an object edge. With the projector on the sensor's right
/// (+x), the band lies left of the nearer surface.
ShadowSides shadowSides(const Scan& s) {
  const Cloud& c = *s.cloud;
  const int W = int(c.width), H = int(c.height);
  ShadowSides out;
  for (int y = 0; y < H; ++y) {
    int x = 0;
    while (x < W) {
      if (std::isfinite(c[std::size_t(y * W + x)].z)) {
        ++x;
        continue;
      }
      const int start = x;
      while (x < W && !std::isfinite(c[std::size_t(y * W + x)].z)) ++x;
      const int len = x - start;
      if (start == 0 || x == W || len < 4 || len > 40) continue;
      const float zl = c[std::size_t(y * W + start - 1)].z, zr = c[std::size_t(y * W + x)].z;
      if (std::fabs(zl - zr) < 0.03f) continue;
      (zr < zl ? out.left_of_object : out.right_of_object) += std::size_t(len);
    }
  }
  return out;
}

/// Invalid fraction inside 21x21 windows of open support surface: at least 90% valid, every
/// valid pixel support, no depth step over 2 cm between valid row neighbours, not at the border.
double openSurfaceDropout(const Scan& s) {
  const Cloud& c = *s.cloud;
  const int W = int(c.width), H = int(c.height);
  std::size_t invalid = 0, total = 0;
  // Away from the image border, which a Kinect never fills (registration).
  for (int y = 40; y < H - 40; y += 21)
    for (int x = 50; x < W - 50; x += 21) {
      std::size_t nan = 0;
      bool ok = true;
      for (int dy = -10; dy <= 10 && ok; ++dy)
        for (int dx = -10; dx <= 10 && ok; ++dx) {
          const std::size_t i = std::size_t((y + dy) * W + x + dx);
          const PointT& p = c[i];
          if (!std::isfinite(p.z)) {
            ++nan;
            continue;
          }
          if (!isSupport(s.gt_labels[i])) ok = false;
          const PointT& q = c[i + 1];
          if (dx < 10 && std::isfinite(q.z) && std::fabs(q.z - p.z) > 0.02f) ok = false;
        }
      if (!ok || nan > 44) continue;
      invalid += nan;
      total += 441;
    }
  return total ? double(invalid) / double(total) : std::nan("");
}

// Depth noise must lie within the range the real scans span (their residuals include table
// unevenness and the Kinect's low-frequency depth distortion, which the noise scale absorbs).

struct Range {
  double lo = 1e30, hi = -1e30;
  void add(double v) { lo = std::min(lo, v), hi = std::max(hi, v); }
};

}  // namespace

class TestSynthRealism : public QObject {
  Q_OBJECT

  std::vector<Scan> synthetic_;

 private slots:
  void initTestCase() {
    const auto d = synth::loadSceneDescription(rasor::sourceDir() + "/scenes/tabletop/default.json");
    for (int i = 0; i < 3; ++i) synthetic_.push_back(synth::renderScan(*d, i, synth::sceneSeed(*d)));
  }

  void depthNoiseAtOneMetre() {
    RASOR_REQUIRE_DATA("mosd/learn/learn0.pcd");
    Range real;
    for (const int k : {0, 10, 20, 30, 40}) {
      const Scan s = loadScan(test::dataFile(QString("mosd/learn/learn%1.pcd").arg(k)));
      const PlaneNoise n = planeNoise(s);
      QVERIFY(n.n > 10000);
      qInfo("real  learn%-2d: depth sigma %.2f mm (perpendicular %.2f mm), %zu points, mean z %.3f m, incidence %.0f deg", k,
            n.depth_sigma * 1e3, n.perp_sigma * 1e3, n.n, n.mean_z, n.mean_incidence_deg);
      real.add(n.depth_sigma);
    }
    qInfo("real depth sigma range %.2f .. %.2f mm", real.lo * 1e3, real.hi * 1e3);
    for (std::size_t i = 0; i < synthetic_.size(); ++i) {
      const PlaneNoise n = planeNoise(synthetic_[i]);
      QVERIFY(n.n > 10000);
      qInfo("synth scan %zu: depth sigma %.2f mm (perpendicular %.2f mm), %zu points, mean z %.3f m, incidence %.0f deg", i,
            n.depth_sigma * 1e3, n.perp_sigma * 1e3, n.n, n.mean_z, n.mean_incidence_deg);
      // Inside the real range itself, not a tolerance around it.
      QVERIFY2(n.depth_sigma >= real.lo && n.depth_sigma <= real.hi, "depth noise sigma out of the real range");
    }
  }

  void colourVariationOnSupport() {
    RASOR_REQUIRE_DATA("mosd/learn/learn0.pcd");
    Range real;
    for (const int k : {0, 10, 20, 30, 40}) {
      const double v = colourVariation(loadScan(test::dataFile(QString("mosd/learn/learn%1.pcd").arg(k))));
      qInfo("real  learn%-2d: local colour std %.2f", k, v);
      real.add(v);
    }
    for (std::size_t i = 0; i < synthetic_.size(); ++i) {
      const double v = colourVariation(synthetic_[i]);
      qInfo("synth scan %zu: local colour std %.2f", i, v);
      QVERIFY2(v >= 0.7 * real.lo && v <= 1.3 * real.hi, "colour variation out of the real range");
    }
  }

  void invalidPixels() {
    RASOR_REQUIRE_DATA("pcl/milk_cartoon_all_small_clorox.pcd");
    const std::vector<QString> files{"pcl/milk_cartoon_all_small_clorox.pcd", "pcl/stream/frame_20121214T142255.814212.pcd",
                                     "pcl/stream/frame_20121214T142256.332395.pcd"};
    Range real_fraction;
    double real_left = 0;
    for (const QString& f : files) {
      if (!QFileInfo::exists(test::dataRoot() + "/" + f)) continue;
      const Scan s = loadScan(test::dataFile(f));
      const ShadowSides sides = shadowSides(s);
      qInfo("real  %s: invalid %.3f, shadow bands left of objects %.2f (%zu px)", qPrintable(f), invalidFraction(s), sides.leftShare(),
            sides.left_of_object + sides.right_of_object);
      real_fraction.add(invalidFraction(s));
      if (f.contains("milk")) real_left = sides.leftShare();
    }
    for (std::size_t i = 0; i < synthetic_.size(); ++i) {
      const ShadowSides sides = shadowSides(synthetic_[i]);
      const double fr = invalidFraction(synthetic_[i]);
      qInfo("synth scan %zu: invalid %.3f, shadow bands left of objects %.2f (%zu px)", i, fr, sides.leftShare(),
            sides.left_of_object + sides.right_of_object);
      QVERIFY2(fr >= 0.8 * real_fraction.lo && fr <= 1.2 * real_fraction.hi, "invalid fraction out of the real range");
      // Shadows sit on the projector's far side, as in the real scan (the real one also has
      // narrow dropouts on the other side, which the synthetic edge dropout imitates).
      QVERIFY(sides.left_of_object + sides.right_of_object > 200);
      QVERIFY(sides.leftShare() > 0.5 && real_left > 0.5);
    }
  }

  void noDropoutOnOpenSupport() {
    RASOR_REQUIRE_DATA("mosd/learn/learn0.pcd");
    double real_max = 0;
    for (const int k : {0, 10, 20, 30, 40}) {
      const double v = openSurfaceDropout(loadScan(test::dataFile(QString("mosd/learn/learn%1.pcd").arg(k))));
      qInfo("real  learn%-2d: dropout on open support %.4f", k, v);
      real_max = std::max(real_max, v);
    }
    for (std::size_t i = 0; i < synthetic_.size(); ++i) {
      const double v = openSurfaceDropout(synthetic_[i]);
      qInfo("synth scan %zu: dropout on open support %.4f", i, v);
      QVERIFY(v <= real_max + 0.002);
    }
  }
};

QTEST_APPLESS_MAIN(TestSynthRealism)
#include "tst_synth_realism.moc"
