#pragma once
/// `euclidean`: crop + voxel grid + optional dominant-plane removal + Euclidean clustering.
/// The plain baseline pipeline; the thesis' algorithms are measured against it.
#include <cstdint>

#include "core/segmentation/segmenter.h"

namespace rasor {

/// The parameters of `euclidean` (declared with their specs in euclidean.cpp).
struct EuclideanConfig {
  float cluster_tolerance;  ///< m
  int min_cluster_size, max_cluster_size;  ///< voxels
  bool remove_plane;
  float plane_distance;  ///< m
  std::uint32_t seed;
};

class EuclideanSegmenter : public AlgorithmSegmenter<EuclideanConfig> {
 public:
  EuclideanSegmenter();
  std::string name() const override { return "euclidean"; }
  std::string description() const override {
    return "Crop box, voxel grid, optional dominant plane removal, Euclidean clustering";
  }

 protected:
  VoxelSegments segmentVoxels(VoxelFrame& frame, const EuclideanConfig& c) const override;
};

}  // namespace rasor
