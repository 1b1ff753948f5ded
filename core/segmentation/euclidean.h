#pragma once
/// `euclidean`: crop + voxel grid + optional dominant-plane removal + Euclidean clustering.
/// The plain baseline pipeline; the thesis' algorithms are measured against it.
#include "core/segmentation/segmenter.h"

namespace rasor {

class EuclideanSegmenter : public Segmenter {
 public:
  EuclideanSegmenter();
  std::string name() const override { return "euclidean"; }
  std::string description() const override {
    return "Crop box, voxel grid, optional dominant plane removal, Euclidean clustering";
  }
  const ParameterSchema& schema() const override { return schema_; }
  Segmentation segment(const Scan& scan, const ParameterSet& params, ProgressSink* progress) const override;

 private:
  ParameterSchema schema_;
};

}  // namespace rasor
