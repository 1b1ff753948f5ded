#pragma once
/// `lccp`: supervoxels (VCCS, Papon et al., CVPR 2013) followed by Locally Convex Connected Patches
/// (Stein et al., CVPR 2014), RASOR's own on the preprocessing voxel grid (core/geometry/
/// supervoxels.h; parameter `supervoxels` = pcl runs PCL's classes instead). Geometry only: patches are joined across convex edges and cut at concave ones, so
/// objects standing on a table or touching each other come apart where their surfaces fold inwards.
///
/// Support vs objects (decided by the algorithm, never by ground truth):
///  0. With `support_first` (RASOR's supervoxels), the dominant plane is found first (seeded
///     RANSAC, `support_first_distance`). Its inliers further than `support_first_band` from every
///     voxel off the plane are its interior; when rule 1 calls the interior support, the interior
///     grows no supervoxels. After LCCP it is joined to every segment that meets it flat (a
///     supervoxel at its border on the plane, normal within `concavity_tolerance`), as LCCP would
///     have joined them, and the rules below judge that segment like any other. Over a flat
///     interior LCCP only joins supervoxel after supervoxel; on mOSD the interior is 65-88 % of
///     the voxels. Near the band's edge the supervoxels differ a little from a full run, which
///     can join or cut touching objects differently (learn F 0.958 -> 0.959 with the rule).
///  1. A segment is *support* when it is a large plane: the RMS distance of its voxels to their
///     least-squares plane is at most `support_max_rms` and its smaller in-plane extent (spread
///     along the second principal axis) is at least `support_min_extent`. Objects of tabletop size
///     are never that wide and flat at once; tables, shelves and walls are.
///  1b. A segment beyond the object limits (rule 4) that is not flat may be a support joined to
///     what stands on it (LCCP joins a coffee machine's base plate to the table across a convex
///     edge). When `split_supports` is on, the largest connected piece (1.5 voxels) of its RANSAC
///     plane (`support_margin`, seeded by `seed`) is support if it is as wide as rule 1 asks, and
///     the rest of the segment falls apart into its connected pieces, judged like any segment.
///  2. A remaining segment is also support ("support fragment") when at least 90 % of its voxels lie
///     within `support_margin` of one support plane and 98 % within 2 x `support_margin`: a sliver
///     of the table that LCCP split off, not something standing on it.
///  3. Segments with fewer than `min_object_size` voxels are fragments. LCCP cuts at every concave
///     edge, so the inside of a bowl or pot comes back as a mosaic of one-supervoxel segments; the
///     fragments are pooled and Euclidean-clustered (`fragment_tolerance`), and each cluster joins
///     the object candidate it touches most, becomes an object of its own when it has at least
///     `min_object_size` voxels, and is background noise otherwise.
///  4. An object candidate with more than `max_object_size` voxels, or longer than
///     `max_object_length` along its main axis, is background: walls, floors and furniture fronts
///     that LCCP joined across a convex edge (a shelf board with its front) and that are therefore
///     not flat enough for rule 1 (core/segmentation/object_limits.h, shared by every algorithm).
///  Everything else is an object candidate.
/// Defaults: one fixed set for all 45 mOSD learn scans, from a one-parameter-at-a-time sweep around
/// PCL's example values (with PCL's supervoxels). The sanity criterion is what keeps the table
/// apart from the objects (F 0.53 -> 0.92); 3.5 cm seeds, fragment pooling with 4 cm tolerance and
/// a 100-voxel minimum object brought it to overlap F 0.954, %75 0.944. RASOR's supervoxels come
/// out about 40 % more numerous for the same seed spacing (learn41: 1040 against PCL's 630), so
/// their default spacing is 4 cm: F 0.956, %75 0.944 (3.5 cm: 0.945 / 0.926; 4.5 cm: 0.939 / 0.896).
#include "core/segmentation/furniture_panels.h"
#include "core/segmentation/object_limits.h"
#include "core/segmentation/segmenter.h"

namespace rasor {

/// The parameters of `lccp` (declared with their specs in lccp.cpp).
struct LccpConfig {
  /// Whose supervoxels and convexity merging: RASOR's (core/geometry/supervoxels.h) or PCL's.
  enum class Supervoxels { Rasor, Pcl } supervoxels;
  // Supervoxels.
  float voxel_resolution, seed_resolution;  ///< m
  float colour_importance, spatial_importance, normal_importance;
  int refine_iterations;
  // LCCP.
  float concavity_tolerance;  ///< deg
  bool smoothness_check;
  float smoothness_threshold;
  bool sanity_check, extended_convexity;
  int k_factor, min_segment_size;
  // Support / object decision (rules above).
  float support_max_rms, support_min_extent, support_margin;  ///< m
  int min_object_size;                                         ///< voxels
  ObjectLimits limits;                                         ///< rule 4
  PanelRule panels;  ///< furniture panels are background (furniture_panels.h)
  bool merge_fragments;
  float fragment_tolerance;  ///< m
  bool split_supports;       ///< rule 1b
  bool support_first;             ///< rule 0 (RASOR's supervoxels only)
  float support_first_distance;   ///< m: rule 0's plane inlier distance
  float support_first_band;       ///< m: plane voxels this near anything off it still grow supervoxels
  std::uint32_t seed;        ///< RANSAC seed of rules 0 and 1b
};

class LccpSegmenter : public AlgorithmSegmenter<LccpConfig> {
 public:
  LccpSegmenter();
  std::string name() const override { return "lccp"; }
  std::string description() const override {
    return "Supervoxels + Locally Convex Connected Patches; large planes are support";
  }

 protected:
  VoxelSegments segmentVoxels(VoxelFrame& frame, const LccpConfig& c) const override;
};

}  // namespace rasor
