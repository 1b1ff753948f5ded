#pragma once
/// The texts drawn in the 3-D view: annotation picks ("1. MUG") and recognised names ("BOWL")
/// both sit at segment centroids, so drawn separately they overlap. One label per segment says
/// both ("1. MUG · seen BOWL").
#include <QString>
#include <QVector3D>

#include <vector>

#include "widgets/cloud_view.h"

namespace rasor {

/// An annotation entry placed in the view: its name at its segment's centroid (sensor frame, m)
/// and its 1-based place in the annotation list.
struct PickLabel {
  QVector3D position;
  QString name;
  int number = 0;
};

/// A pick and a recognised name closer than this belong to the same segment (m): both are
/// centroids of it, which differ only by the segmenter's voxel grid.
constexpr float kSameSegmentM = 0.08f;

/// The labels to draw: pick and recognised name pairs closer than `same_segment_m` are matched
/// closest first (each at most once); a matched pick ("number. name") adds the recognised name
/// to its text unless it is the same name; recognised names no pick took stay labels of their
/// own. Recognised labels come first, picks after in their order.
std::vector<TextLabel> mergeLabels(const std::vector<PickLabel>& picks, const std::vector<TextLabel>& recognised,
                                   float same_segment_m = kSameSegmentM);

}  // namespace rasor
