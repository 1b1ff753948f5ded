#pragma once
/// `sci`: Scene Interpretation after Rusu et al., as the thesis (section 2.2) describes it.
/// Planar surfaces facing up are found (normal filter, coarse voxel grid, Euclidean clusters,
/// one RANSAC plane each), shaped by a concave hull in a numerically stable plane frame, and the
/// space above each surface is cropped hierarchically (higher surfaces claim their space first)
/// and Euclidean-clustered into object candidates. Surfaces are background segments.
#include <Eigen/Core>

#include <cstdint>

#include "core/geometry/hull.h"
#include "core/segmentation/furniture_panels.h"
#include "core/segmentation/object_limits.h"
#include "core/segmentation/segmenter.h"

namespace rasor {

/// The parameters of `sci` (declared with their specs in sci.cpp); lengths in m, angles in rad
/// unless the name says deg.
struct SciConfig {
  enum class Up { Auto, Scan, Orientation, DominantPlane } up_source;
  double sensor_pitch, sensor_roll, up_search_angle;  ///< deg
  float eps, gamma, plane_leaf, plane_tolerance, plane_step, h_min, h_max, top_area, contact, thickness;
  float object_tolerance;
  double normal_angle;  ///< deg (gamma in rad is derived from it)
  int normal_k, plane_min_size, iterations, object_min, object_max;
  std::uint32_t seed;
  bool join_occluded;
  HullOptions hull;
  ObjectLimits limits;  ///< final candidates beyond these are background
  PanelRule panels;  ///< furniture panels are background (furniture_panels.h)
  float ring;  ///< width of the top/cavity test ring (derived)
};

class SciSegmenter : public AlgorithmSegmenter<SciConfig> {
 public:
  SciSegmenter();
  std::string name() const override { return "sci"; }
  std::string description() const override {
    return "Scene Interpretation: upward planes, concave hulls, hierarchical prism cropping, Euclidean clusters";
  }

 protected:
  VoxelSegments segmentVoxels(VoxelFrame& frame, const SciConfig& c) const override;
};

/// Up vector in the sensor frame (x right, y down, z forward) of a sensor pitched down by
/// `pitch_deg` and rolled by `roll_deg` (positive roll tilts up towards +x). (0, -1, 0) when level.
Eigen::Vector3f upFromOrientation(double pitch_deg, double roll_deg);

}  // namespace rasor
