#include "core/segmentation/euclidean.h"

#include "core/geometry/clustering.h"
#include "core/geometry/plane.h"
#include "core/segmentation/factories.h"

namespace rasor {

namespace {

/// RANSAC hypotheses of the dominant plane.
constexpr int kPlaneIterations = 300;

ParameterBinding<EuclideanConfig> euclideanBinding() {
  using C = EuclideanConfig;
  ParameterBinding<C> b;
  b.number(&C::cluster_tolerance, "cluster_tolerance", "Cluster tolerance", "m", 0.005, 0.2, 0.005, 0.02,
           "Points closer than this are joined into one cluster.")
      .number(&C::min_cluster_size, "min_cluster_size", "Minimum cluster size", "voxels", 1, 100000, 1, 50,
              "Smaller clusters are dropped as noise.")
      .number(&C::max_cluster_size, "max_cluster_size", "Maximum cluster size", "voxels", 1, 10000000, 100, 1000000,
              "Larger clusters are dropped.")
      .flag(&C::remove_plane, "remove_plane", "Remove dominant plane", true,
            "Fit the largest plane with RANSAC and treat it as support before clustering.")
      .number(&C::plane_distance, "plane_distance", "Plane inlier distance", "m", 0.002, 0.1, 0.001, 0.015,
              "Points this close to the dominant plane belong to it.")
      .number(&C::seed, "seed", "Random seed", "", 0, 1000000, 1, 1, "Seed of the RANSAC sampler.");
  return b;
}

}  // namespace

EuclideanSegmenter::EuclideanSegmenter() : AlgorithmSegmenter(euclideanBinding()) {}

VoxelSegments EuclideanSegmenter::segmentVoxels(VoxelFrame& frame, const EuclideanConfig& c) const {
  const Cloud& cloud = frame.cloud();
  std::vector<int> rest(cloud.size());
  for (std::size_t i = 0; i < rest.size(); ++i) rest[i] = static_cast<int>(i);
  VoxelSegments out;
  if (c.remove_plane && rest.size() >= 3) {
    RansacOptions o;
    o.distance = c.plane_distance;
    o.seed = c.seed;
    o.iterations = kPlaneIterations;
    PlaneFit plane = ransacPlane(cloud, rest, o);
    if (plane.valid()) {
      std::vector<char> in(cloud.size(), 0);
      for (int i : plane.inliers) in[i] = 1;
      std::vector<int> others;
      for (int i : rest)
        if (!in[i]) others.push_back(i);
      rest.swap(others);
      PlaneDiagnostic d;
      d.coefficients = plane.coefficients;
      d.inliers = static_cast<int>(plane.inliers.size());
      frame.diagnostics.planes.push_back(d);
      out.push_back({std::move(plane.inliers), SegmentKind::Support});
    }
    frame.stage("plane", 0.4);
  }
  for (auto& cl : euclideanClusters(cloud, rest, c.cluster_tolerance, c.min_cluster_size, c.max_cluster_size))
    out.push_back({std::move(cl), SegmentKind::Object});
  frame.stage("clustering", 0.9);
  return out;
}

std::unique_ptr<Segmenter> makeEuclideanSegmenter() { return std::make_unique<EuclideanSegmenter>(); }

}  // namespace rasor
