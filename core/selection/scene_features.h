#pragma once
/// A global description of a whole scan for automatic algorithm selection (thesis 5.1: a scene
/// description is needed because raw point clouds are no classifier input). The features are the
/// scene properties the algorithms' assumptions hinge on: how much of the view is horizontal
/// support and how many support levels there are (ScI), how much is vertical (walls, box fronts,
/// couch backs), how far and how deep the scene is, how colourful (CbS), and how cluttered.
///
/// All features come from a 2 cm voxel grid of the uncropped scan, with normals from the voxels'
/// nearest neighbours; up is the scan's when known, else the normal of the dominant plane within
/// 45 deg of a level sensor's up (deterministic RANSAC seed).
#include <string>
#include <vector>

#include "core/io/scan.h"

namespace rasor {

/// Feature vector of one scan; `names()` gives the meaning of each entry.
struct SceneFeatures {
  std::vector<double> values;
  /// Feature names in order, with units.
  static const std::vector<std::string>& names();
};

/// Describes a scan. Never throws on empty or NaN-only scans (all features 0 then).
SceneFeatures describeScene(const Scan& scan);

}  // namespace rasor
