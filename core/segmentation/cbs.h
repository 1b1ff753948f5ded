#pragma once
/// `cbs`: Colour-based Segmentation (Zhan et al.) with the thesis' small-region pooling.
///
/// Stages, all on the voxel grid of the shared preprocessing:
///  1. Region growing: a region spreads from voxel q to a neighbour r when ||q - r|| <= `distance`
///     and their RGB colours (0-255 per channel, Euclidean) differ by less than
///     `point_color_threshold`. Region statistics (size, centroid, mean colour) are computed once
///     per finished region.
///  2. Merging and refinement: two regions are adjacent when at least one voxel of each lies within
///     `region_distance` of the other (they touch; centroid distance would wrongly separate a small
///     patch from a large table it lies in). Adjacent regions whose mean colours differ by less than
///     `region_color_threshold` are merged; means are recomputed and the step repeats until nothing
///     merges.
///  3. Small-region pooling (thesis extension): every region smaller than `min_segment_size` voxels
///     goes into one pool which is Euclidean-clustered with `small_cluster_tolerance`; clusters of
///     at least `min_pooled_size` voxels become extra segments (strongly textured objects, which
///     fall apart into many tiny colour patches, come back whole), the rest is dropped as noise.
///
/// Support vs objects (decided from the data alone):
///  - A segment is *support* when it is a large plane: at least `support_min_size` voxels, RMS
///    distance to its least-squares plane at most `support_max_rms`, and its second principal
///    extent (standard deviation along the second in-plane axis) at least `support_min_extent`.
///    Tabletop objects are never that wide and that flat at once; tables, shelves, floors and walls
///    are.
///  - A remaining segment is a *support fragment* when at least `support_fraction` of its voxels
///    lie within `support_margin` of a support plane (and within that plane's footprint, grown by
///    a few centimetres): a piece of the table split off by a shadow or texture, not something
///    standing on it, whose voxels would mostly rise above the plane.
///  - Segments larger than `max_object_size` voxels are background (furniture, clutter heaps).
///  Everything else is an object candidate.
#include "core/segmentation/segmenter.h"

namespace rasor {

class CbsSegmenter : public Segmenter {
 public:
  CbsSegmenter();
  std::string name() const override { return "cbs"; }
  std::string description() const override {
    return "Colour-based region growing, merging and refinement, small-region pooling; large planes are support";
  }
  const ParameterSchema& schema() const override { return schema_; }
  Segmentation segment(const Scan& scan, const ParameterSet& params, ProgressSink* progress) const override;

 private:
  ParameterSchema schema_;
};

}  // namespace rasor
