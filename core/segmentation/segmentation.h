#pragma once
/// The result every segmenter returns.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace rasor {

/// What an algorithm thinks a segment is.
enum class SegmentKind {
  Object,     ///< an object candidate (labelled 1..N, recognised, scored)
  Support,    ///< a supporting or bounding surface: table, shelf board, floor, wall
  Background  ///< anything else that is no object: noise, fragments, what lies beneath the support
};

/// "object", "support", "background".
const char* toString(SegmentKind kind);

/// One segment. Indices refer to the *input* cloud of the segmenter.
struct Segment {
  std::vector<int> indices;
  SegmentKind kind = SegmentKind::Object;
  /// True for object candidates.
  bool isObject() const { return kind == SegmentKind::Object; }
};

/// Named wall-clock duration of one stage.
struct StageTiming {
  std::string stage;
  double ms = 0;
};

/// A supporting plane found by an algorithm, for drawing and inspection.
struct PlaneDiagnostic {
  Eigen::Vector4f coefficients{0, 0, 0, 0};  ///< ax + by + cz + d = 0, unit normal towards the sensor's up
  std::vector<std::vector<Eigen::Vector3f>> hull_rings;  ///< concave hull polygons in the sensor frame (m)
  int inliers = 0;
  float height = 0;  ///< signed distance along up from the sensor (m)
};

struct Diagnostics {
  std::vector<PlaneDiagnostic> planes;
  std::vector<std::string> notes;
};

/// Labels for every input point plus segment details.
struct Segmentation {
  std::uint32_t width = 0, height = 0;  ///< organization of the input cloud
  /// Per input point: object candidate id 1..N, 0 for none. Same size as the input.
  std::vector<std::uint32_t> labels;
  /// Per input point: id of any segment 1..M (objects and background), 0 for none.
  std::vector<std::uint32_t> segment_labels;
  std::vector<Segment> segments;
  std::vector<StageTiming> timings;
  Diagnostics diagnostics;

  std::size_t objectCount() const;
  double totalMs() const;
  void addTiming(const std::string& stage, double ms) { timings.push_back({stage, ms}); }
  /// Fills labels and segment_labels from `segments` for an input of n points.
  void finalizeLabels(std::size_t n);
};

}  // namespace rasor
