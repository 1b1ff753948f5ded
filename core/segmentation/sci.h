#pragma once
/// `sci`: Scene Interpretation after Rusu et al., as the thesis (section 2.2) describes it.
/// Planar surfaces facing up are found (normal filter, coarse voxel grid, Euclidean clusters,
/// one RANSAC plane each), shaped by a concave hull in a numerically stable plane frame, and the
/// space above each surface is cropped hierarchically (higher surfaces claim their space first)
/// and Euclidean-clustered into object candidates. Surfaces are background segments.
#include <Eigen/Core>

#include "core/segmentation/segmenter.h"

namespace rasor {

class SciSegmenter : public Segmenter {
 public:
  SciSegmenter();
  std::string name() const override { return "sci"; }
  std::string description() const override {
    return "Scene Interpretation: upward planes, concave hulls, hierarchical prism cropping, Euclidean clusters";
  }
  const ParameterSchema& schema() const override { return schema_; }
  Segmentation segment(const Scan& scan, const ParameterSet& params, ProgressSink* progress) const override;

 private:
  ParameterSchema schema_;
};

/// Up vector in the sensor frame (x right, y down, z forward) of a sensor pitched down by
/// `pitch_deg` and rolled by `roll_deg` (positive roll tilts up towards +x). (0, -1, 0) when level.
Eigen::Vector3f upFromOrientation(double pitch_deg, double roll_deg);

}  // namespace rasor
