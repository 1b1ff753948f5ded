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
#include "core/segmentation/segmenter.h"

namespace rasor {

class SpcSegmenter : public Segmenter {
 public:
  SpcSegmenter();
  std::string name() const override { return "spc"; }
  std::string description() const override {
    return "Spectral clustering (normalised cut): Nystrom or sparse kNN + Lanczos, eigengap / recursive Ncut";
  }
  const ParameterSchema& schema() const override { return schema_; }
  Segmentation segment(const Scan& scan, const ParameterSet& params, ProgressSink* progress) const override;

 private:
  ParameterSchema schema_;
};

}  // namespace rasor
