#pragma once
/// Scans: one RGB-D frame with optional ground truth, and their PCD/PLY input and output.
#include "core/common/point_types.h"

#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace rasor {

/// One frame. Coordinates are metres in the sensor frame (x right, y down, z forward), as a
/// Kinect delivers them; the cloud stays organized (width x height) when the sensor was.
struct Scan {
  Cloud::Ptr cloud{new Cloud};
  /// Raw ground-truth label per point (mOSD convention: 0 invalid, 1-9 support, 10*k+j part j of
  /// object k-1 for k >= 2). Empty when the scan has no ground truth.
  std::vector<std::uint32_t> gt_labels;
  /// Unit up vector in the sensor frame; (0,-1,0) for a level sensor.
  Eigen::Vector3f up{0.f, -1.f, 0.f};
  /// True when `up` is known (scene file or synthetic sensor), false for a default guess.
  bool up_known = false;
  /// Object names by ground-truth object id (see groundTruthObjects), when known.
  std::map<std::uint32_t, std::string> object_names;
  /// File the scan came from ("" when generated in memory).
  std::string source;
  /// Field names present in the source file (e.g. x y z rgba label).
  std::vector<std::string> fields;

  bool hasGroundTruth() const { return !gt_labels.empty(); }
  bool organized() const { return cloud->height > 1; }
  std::size_t size() const { return cloud->size(); }
  /// Number of points with finite x, y and z.
  std::size_t validCount() const;
  /// Per-point ground-truth object id: 0 for no object (invalid or support), 1..K for objects.
  /// Implements the mOSD convention label/10 >= 2 -> object label/10 - 1.
  std::vector<std::uint32_t> groundTruthObjects() const;
};

/// Converts one raw mOSD label to an object id (0 = none).
inline std::uint32_t objectIdFromLabel(std::uint32_t label) { return label / 10 >= 2 ? label / 10 - 1 : 0; }

/// Reads a PCD or PLY file (by extension). Validates the header against the data size before
/// parsing; a `label` field becomes ground truth. Throws IoError or FormatError naming the file.
/// NaN-only clouds are rejected (FormatError), because nothing downstream can use them.
Scan loadScan(const std::string& path);

/// Extra per-point fields written by saveLabelledPcd besides x y z rgba.
struct LabelField {
  std::string name;
  const std::vector<std::uint32_t>* values;
};

/// Writes x y z rgba plus the given uint32 fields as binary-compressed PCD; keeps organization.
/// Throws IoError when the file cannot be written; writes to a temporary file and renames it so
/// a crash never leaves a half-written file.
void saveLabelledPcd(const std::string& path, const Cloud& cloud, const std::vector<LabelField>& fields);

}  // namespace rasor
