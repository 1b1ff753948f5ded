#pragma once
/// `grouping`: learned grouping of surface patches into objects (after Richtsfeld et al. 2012).
/// The scan is over-segmented into small smooth patches on the voxel grid (support planes found
/// by RANSAC and removed first), every pair of patches that touch, or that only a nearer
/// occluder or a depth shadow separates in the image, gets 29 relation features (colour
/// histograms, normals and convexity at the boundary, co-planarity / co-cylindricity, distances,
/// sizes, heights above the support), a trained classifier gives P(same object), and a greedy
/// correlation clustering joins patches while the evidence is positive. The classifier comes
/// from the shipped default model (`resources/models/grouping-default.rgm`, trained on the 45
/// mOSD learn scans); rasor::grouping::segment() takes any other model. See core/grouping/.
/// This adapter lives in core/grouping, above core/segmentation, and registers itself there
/// (SegmenterRegistration); the registry cannot name it without a dependency cycle.
#include "core/segmentation/segmenter.h"

namespace rasor {

class GroupingSegmenter : public Segmenter {
 public:
  std::string name() const override { return "grouping"; }
  std::string description() const override {
    return "Learned grouping of surface patches (pair classifier + correlation clustering; occlusion-aware)";
  }
  const ParameterSchema& schema() const override;
  Segmentation segment(const Scan& scan, const ParameterSet& params, ProgressSink* progress) const override;
};


}  // namespace rasor
