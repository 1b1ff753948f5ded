#include "core/selection/scene_features.h"

#include <algorithm>
#include <cmath>
#include <climits>
#include <map>

#include "core/geometry/clustering.h"
#include "core/geometry/normals.h"
#include "core/geometry/plane.h"
#include "core/preprocess/preprocess.h"

namespace rasor {

namespace {

constexpr float kLeaf = 0.02f;
constexpr float kCosFacing = 0.906f;  // 25 deg

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * double(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

const std::vector<std::string>& SceneFeatures::names() {
  static const std::vector<std::string> n = {
      "valid fraction (0-1)",           "median depth (m)",
      "depth spread, 10-90 % (m)",      "up-facing voxels (0-1)",
      "vertical-facing voxels (0-1)",   "dominant support plane (0-1)",
      "support levels (count)",         "height range of up-facing voxels (m)",
      "voxels 1-40 cm above the support (0-1)", "mean colour saturation (0-1)",
      "intensity spread (0-1)",         "object clusters above the support (log2 of 1 + count)",
  };
  return n;
}

SceneFeatures describeScene(const Scan& scan) {
  SceneFeatures f;
  f.values.assign(SceneFeatures::names().size(), 0.0);
  const Cloud& input = *scan.cloud;
  std::size_t valid = 0;
  for (const auto& p : input.points) valid += isFinite(p);
  if (input.empty() || valid < 10) return f;
  f.values[0] = double(valid) / double(input.size());

  PreprocessParams pp;
  pp.crop = false;
  pp.leaf = kLeaf;
  const Preprocessed pre = preprocessUncached(input, pp);
  const Cloud& v = *pre.cloud;
  const int n = static_cast<int>(v.size());
  if (n < 10) return f;

  std::vector<double> depth(n);
  for (int i = 0; i < n; ++i) depth[i] = v.points[i].getVector3fMap().norm();
  f.values[1] = quantile(depth, 0.5);
  f.values[2] = quantile(depth, 0.9) - quantile(depth, 0.1);

  Eigen::Vector3f up = scan.up.normalized();
  RansacOptions ro;
  ro.distance = kLeaf;
  ro.iterations = 200;
  ro.seed = 1;
  ro.axis = scan.up_known ? up : Eigen::Vector3f(0.f, -1.f, 0.f);
  ro.max_angle = scan.up_known ? 0.2f : 0.785f;
  const PlaneFit support = ransacPlane(v, {}, ro);
  // RANSAC orients the normal towards its axis, so this up points up.
  if (!scan.up_known && support.valid()) up = support.coefficients.head<3>().normalized();
  f.values[5] = support.valid() ? double(support.inliers.size()) / double(n) : 0.0;

  const auto normals = estimateNormalsKnn(v, 10, kLeaf);
  std::vector<double> up_heights;
  int facing_up = 0, vertical = 0;
  for (int i = 0; i < n; ++i) {
    if (!normals[i].allFinite()) continue;
    const float c = std::fabs(normals[i].dot(up));
    if (c > kCosFacing) {
      ++facing_up;
      up_heights.push_back(up.dot(v.points[i].getVector3fMap()));
    } else if (c < 1.f - kCosFacing) {
      ++vertical;
    }
  }
  f.values[3] = double(facing_up) / double(n);
  f.values[4] = double(vertical) / double(n);

  // Support levels: 3 cm height bins of the up-facing voxels holding at least 3 % of them, bins
  // next to each other counted once.
  if (!up_heights.empty()) {
    f.values[7] = quantile(up_heights, 0.98) - quantile(up_heights, 0.02);
    std::map<int, int> bins;
    for (double h : up_heights) ++bins[static_cast<int>(std::floor(h / 0.03))];
    const int min_count = std::max(5, static_cast<int>(0.03 * double(up_heights.size())));
    int levels = 0, last = INT32_MIN;
    for (const auto& [b, c] : bins)
      if (c >= min_count) {
        if (b != last + 1) ++levels;
        last = b;
      }
    f.values[6] = levels;
  }

  // Above the support: objects' share and how many separate clusters they form.
  if (support.valid()) {
    const Eigen::Vector4f& pl = support.coefficients;
    const float sign = pl.head<3>().dot(up) >= 0.f ? 1.f : -1.f;
    std::vector<int> above;
    for (int i = 0; i < n; ++i) {
      const float h = sign * (pl.head<3>().dot(v.points[i].getVector3fMap()) + pl[3]);
      if (h > 0.01f && h < 0.4f) above.push_back(i);
    }
    f.values[8] = double(above.size()) / double(n);
    if (!above.empty()) {
      const auto clusters = euclideanClusters(v, above, 1.5f * kLeaf, 10, n);
      f.values[11] = std::log2(1.0 + double(clusters.size()));
    }
  }

  // Colour: mean HSV saturation and the spread of intensity.
  double sat = 0, isum = 0, isq = 0;
  for (const auto& p : v.points) {
    const double r = p.r / 255.0, g = p.g / 255.0, b = p.b / 255.0;
    const double mx = std::max({r, g, b}), mn = std::min({r, g, b});
    sat += mx > 0 ? (mx - mn) / mx : 0.0;
    const double in = (r + g + b) / 3.0;
    isum += in;
    isq += in * in;
  }
  f.values[9] = sat / double(n);
  const double mean = isum / double(n);
  f.values[10] = std::sqrt(std::max(0.0, isq / double(n) - mean * mean));
  return f;
}

}  // namespace rasor
