#pragma once
/// `spc`: normalised-cut spectral clustering (thesis section 2.3) on the voxelized cloud, fast
/// and repeatable on the CPU.
///
/// Pipeline: preprocessing; the dominant plane (seeded RANSAC) and everything below it become
/// support / background, because a large connected surface only ever gives the low-frequency
/// "regular pattern" eigenvectors of thesis Figure 4.5; a Gaussian affinity on position, colour
/// and optionally surface orientation; its spectrum either by the Nystrom method (Fowlkes et
/// al., thesis Algorithm 2.3, sparse blocks, see core/spectral/nystrom.h) or exactly on a sparse
/// kNN graph with a shift-invert Lanczos solver; the number of clusters fixed, from the largest
/// eigengap (bounded), or by recursive two-way normalised cuts; k-means (k-means++, restarts)
/// on the row-normalised eigenvectors; finally every cluster is split into spatially connected
/// pieces, tiny pieces are dropped, and large planar pieces are labelled as support.
#include <cstdint>

#include "core/segmentation/furniture_panels.h"
#include "core/segmentation/object_limits.h"
#include "core/segmentation/segmenter.h"
#include "core/spectral/affinity.h"
#include "core/spectral/nystrom.h"

namespace rasor {

/// The parameters of `spc` (declared with their specs in spc.cpp).
struct SpcConfig {
  bool nystrom;  ///< Nystrom approximation, else the sparse kNN graph
  enum class K { Fixed, Eigengap, Recursive } kselect;
  int k, k_max;
  double ncut_max;
  int samples;
  spectral::Sampling sampling;
  int neighbours;
  spectral::KernelParams kernel;  ///< sigma_normal derived from normal_scale
  double normal_scale;            ///< deg
  int normal_k;
  enum class Support { DominantPlane, PlanarSegments, None } support;
  float plane_distance;  ///< m
  int support_min_size;
  int max_supports;  ///< dominant_plane: planes removed in all (the dominant one and further connected ones)
  float connect_tolerance;  ///< m
  int min_size;
  int restarts;
  ObjectLimits limits;  ///< final candidates beyond these are background
  PanelRule panels;  ///< furniture panels are background (furniture_panels.h)
  std::uint64_t seed;
};

class SpcSegmenter : public AlgorithmSegmenter<SpcConfig> {
 public:
  SpcSegmenter();
  std::string name() const override { return "spc"; }
  std::string description() const override {
    return "Spectral clustering (normalised cut): Nystrom or sparse kNN + Lanczos, eigengap / recursive Ncut";
  }

 protected:
  VoxelSegments segmentVoxels(VoxelFrame& frame, const SpcConfig& c) const override;
};

}  // namespace rasor
