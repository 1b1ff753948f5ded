#pragma once
/// Stable segment colours between frames: each new segment takes the colour id of the previous
/// frame's segment it overlaps most (one-to-one, Hungarian on intersection over union), so a
/// segment that persists keeps its colour while the stream plays or a slider moves.
#include <cstdint>
#include <vector>

namespace rasor {

class LabelTracker {
 public:
  /// Pairs below this intersection over union are different segments.
  static constexpr double kMinIou = 0.2;

  /// Maps per-point labels (0 = none, 1..N segments) to colour ids (0 stays 0). Matching needs
  /// the same number of points as the previous call (same sensor grid); otherwise, and on the
  /// first call, colour ids are the labels themselves.
  std::vector<std::uint32_t> track(const std::vector<std::uint32_t>& labels);
  /// Forgets the previous frame (e.g. a different scan was opened).
  void reset() { previous_.clear(); }

 private:
  std::vector<std::uint32_t> previous_;
};

}  // namespace rasor
