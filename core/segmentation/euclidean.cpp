#include "core/segmentation/euclidean.h"

#include "core/common/timer.h"
#include "core/geometry/clustering.h"
#include "core/geometry/plane.h"
#include "core/preprocess/preprocess.h"
#include "core/segmentation/factories.h"

namespace rasor {

EuclideanSegmenter::EuclideanSegmenter() {
  schema_ = ParameterSchema(preprocessSpecs());
  schema_.append({
      numberSpec("cluster_tolerance", "Cluster tolerance", "m", ParamType::Double, 0.005, 0.2, 0.005, 0.02,
           "Points closer than this are joined into one cluster."),
      numberSpec("min_cluster_size", "Minimum cluster size", "voxels", ParamType::Int, 1, 100000, 1, 50,
           "Smaller clusters are dropped as noise."),
      numberSpec("max_cluster_size", "Maximum cluster size", "voxels", ParamType::Int, 1, 10000000, 100, 1000000,
           "Larger clusters are dropped."),
      numberSpec("remove_plane", "Remove dominant plane", "", ParamType::Bool, 0, 1, 1, 1,
           "Fit the largest plane with RANSAC and treat it as support before clustering."),
      numberSpec("plane_distance", "Plane inlier distance", "m", ParamType::Double, 0.002, 0.1, 0.001, 0.015,
           "Points this close to the dominant plane belong to it."),
      numberSpec("seed", "Random seed", "", ParamType::Int, 0, 1000000, 1, 1, "Seed of the RANSAC sampler."),
  });
}

Segmentation EuclideanSegmenter::segment(const Scan& scan, const ParameterSet& params, ProgressSink* progress) const {
  Segmentation result;
  result.width = scan.cloud->width;
  result.height = scan.cloud->height;
  Stopwatch sw;
  const Preprocessed pre = preprocess(*scan.cloud, preprocessParams(params));
  result.addTiming("preprocess", sw.lap());
  checkCancel(progress);

  std::vector<int> rest(pre.cloud->size());
  for (std::size_t i = 0; i < rest.size(); ++i) rest[i] = static_cast<int>(i);
  std::vector<std::vector<int>> voxel_segments;
  std::vector<bool> is_object;
  if (params.flag("remove_plane") && rest.size() >= 3) {
    RansacOptions o;
    o.distance = static_cast<float>(params.number("plane_distance"));
    o.seed = static_cast<std::uint32_t>(params.integer("seed"));
    o.iterations = 300;
    PlaneFit plane = ransacPlane(*pre.cloud, rest, o);
    if (plane.valid()) {
      std::vector<char> in(pre.cloud->size(), 0);
      for (int i : plane.inliers) in[i] = 1;
      std::vector<int> others;
      for (int i : rest) if (!in[i]) others.push_back(i);
      rest.swap(others);
      voxel_segments.push_back(plane.inliers);
      is_object.push_back(false);
      PlaneDiagnostic d;
      d.coefficients = plane.coefficients;
      d.inliers = static_cast<int>(plane.inliers.size());
      result.diagnostics.planes.push_back(d);
    }
    result.addTiming("plane", sw.lap());
  }
  checkCancel(progress);
  auto clusters = euclideanClusters(*pre.cloud, rest, static_cast<float>(params.number("cluster_tolerance")),
                                    params.integer("min_cluster_size"), params.integer("max_cluster_size"));
  for (auto& c : clusters) {
    voxel_segments.push_back(std::move(c));
    is_object.push_back(true);
  }
  result.addTiming("clustering", sw.lap());

  auto expanded = pre.expand(voxel_segments);
  for (std::size_t s = 0; s < expanded.size(); ++s) {
    Segment seg;
    seg.indices = std::move(expanded[s]);
    seg.object = is_object[s];
    seg.kind = is_object[s] ? "object" : "plane";
    result.segments.push_back(std::move(seg));
  }
  result.finalizeLabels(scan.cloud->size());
  result.addTiming("labels", sw.lap());
  return result;
}

std::unique_ptr<Segmenter> makeEuclideanSegmenter() { return std::make_unique<EuclideanSegmenter>(); }

}  // namespace rasor
