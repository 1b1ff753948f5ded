#pragma once
/// `cbs`: Colour-based Segmentation (Zhan et al., as the thesis implements it) with the thesis'
/// small-region pooling and a geometric refinement of the merged regions.
///
/// All stages work on the voxel grid of the shared preprocessing (one neighbour graph, built once
/// on a dense cell grid, serves every stage). The three distances (`distance`, `region_distance`,
/// `small_cluster_tolerance`) are set for the 1 cm grid; on another grid they scale with the
/// voxel size, so every neighbourhood keeps its voxel count and no stage grows faster than the
/// voxels (metric distances gave a 5 mm voxel four times the neighbours of 1 cm: n^2).
///  1. Region growing: a region spreads from voxel q to a neighbour r when ||q - r|| <= `distance`
///     and their RGB colours (0-255 per channel, Euclidean) differ by less than
///     `point_color_threshold`. Region statistics (size, mean colour) are computed once per
///     finished region, not per added point.
///  2. Merging: two regions are adjacent when a voxel of one lies within `region_distance` of a
///     voxel of the other; touching beats centroid distance, which would keep a small patch away
///     from the large table it lies in. Adjacent regions whose mean colours differ by less than
///     `region_color_threshold` merge; means are recomputed and the step repeats until nothing
///     merges.
///  3. Support (from the data alone): a merged region of at least `support_min_size` voxels of which
///     at least `support_inlier_ratio` lies on one RANSAC plane (`support_margin`) whose second
///     principal spread is at least `support_min_extent` is support: its plane inliers are the
///     support segment (table, shelf, floor, wall), the rest of it goes to the pool. Tabletop
///     objects are never that wide and flat at once.
///  4. Small-region pooling (thesis extension): regions below `min_segment_size` are pooled and
///     clustered regardless of colour with `small_cluster_tolerance`, so objects that colour
///     shattered (strong print) come back whole instead of being dropped or glued to a neighbour.
///     With `facet_angle` > 0 the pool (and with `split_regions` every object region too) is cut
///     into smooth facets (voxel normals within the angle) for step 6 to reassemble.
///  5. Support fragments: a segment with at least `support_fraction` of its voxels within
///     `support_margin` of a support plane, inside its footprint, is support too (a piece of
///     table split off by a shadow, not something standing on it).
///  6. Convex refinement (`convex_merge`): object pieces that meet in a convex or flat edge join
///     (faces of one box split by shading or print, facets of a cylinder); a concave edge (a box
///     standing on another, a pot on a tin) keeps them apart. Convexity is judged as in LCCP on
///     patches `edge_patch_hops` voxels deep on both sides of the contact. Pieces under
///     `min_facet_size` first join the neighbour they touch most. With `colour_guard`, flat edges
///     never join two different colour regions (flush objects of different colour stay apart, at
///     the price of splitting some printed faces).
///  7. Pooled segments below `min_pooled_size` are noise; segments larger than `max_object_size`
///     voxels or longer than `max_object_length` are background. Everything else is an object
///     candidate.
///
/// Deterministic: seeds in voxel order, order-independent merge decisions, RANSAC seeded by
/// `seed`; single-threaded.
#include <cstdint>

#include "core/segmentation/furniture_panels.h"
#include "core/segmentation/object_limits.h"
#include "core/segmentation/segmenter.h"

namespace rasor {

/// The parameters of `cbs` (declared with their specs in cbs.cpp); lengths in m, colours on the
/// 0-255 RGB scale, angles in deg, sizes in voxels.
struct CbsConfig {
  float distance;                                        ///< stage 1
  double point_color_threshold, region_color_threshold;  ///< stages 1, 2
  float region_distance;                                 ///< stage 2
  int min_segment;                                       ///< stage 4: smaller merged regions are pooled
  float pool_tolerance;
  int min_pooled;
  float facet_angle;
  bool split_regions;
  int normal_hops, min_facet_size;
  bool convex_merge;  ///< stage 6
  float concavity_tolerance;
  bool colour_guard;
  int edge_patch_hops;
  int support_min_size;  ///< stage 3
  double support_inlier_ratio;
  float support_min_extent, support_margin;
  double support_fraction;  ///< stage 5
  ObjectLimits limits;      ///< stage 7
  PanelRule panels;  ///< furniture panels are background (furniture_panels.h)
  std::uint32_t seed;
};

class CbsSegmenter : public AlgorithmSegmenter<CbsConfig> {
 public:
  CbsSegmenter();
  std::string name() const override { return "cbs"; }
  std::string description() const override {
    return "Colour region growing, merging, small-region pooling, convex refinement; large planes are support";
  }

 protected:
  VoxelSegments segmentVoxels(VoxelFrame& frame, const CbsConfig& c) const override;
};

}  // namespace rasor
