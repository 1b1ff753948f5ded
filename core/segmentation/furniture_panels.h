#pragma once
/// Furniture panels, shared by every algorithm: the side of a drawer, an open box or a shelf, a
/// cabinet front or a screen is one plane standing perpendicular on a support. Algorithms cut it
/// from its neighbours at the concave corners, exactly as they cut two touching boxes, and it then
/// passes for an object. Objects show a second face (their top, seen from above) or bend. The
/// parameters are declared once here and bound into each algorithm's set, like the object limits
/// (object_limits.h).
///
/// A candidate is a panel when
///  - at least `inliers` of its voxels lie within kPanelBand of one plane (fitted by least
///    squares, then refitted twice on the voxels within the band, so a strip of floor or rim
///    joined to the panel does not tilt it),
///  - it is at least `min_length` long (majorLength): a book or a board standing on the table is
///    shorter and stays an object,
///  - and at least `min_width` across (the same measure along its second axis): a panel is a
///    surface, not a band; the visible band of a can lying behind an occluder is nearly flat and
///    0.3 m long, but 8 cm across (learn32),
///  - and that plane is perpendicular (|cos| <= kPanelPerpendicular) to one of the support planes,
///    which one of its voxels touches (within kPanelBand).
/// Measured (24 Dec): of the object candidates at least 0.3 m long and 0.1 m across on mOSD learn,
/// at most 88 % of the voxels lie in the band (the five algorithms' candidates; 84 % for
/// grouping's); grouping's drawer and box sides of the generated scenes, 96.7 % and more.
/// No "up" is used: in some scenes the largest support is a cabinet front or a wall.
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "core/common/point_types.h"
#include "core/params/binding.h"
#include "core/segmentation/segmenter.h"

namespace rasor {

/// Distance to the panel's plane, and to a support plane for touching it (m): the inlier band of
/// grouping's support planes.
constexpr float kPanelBand = 0.015f;
/// A panel's plane and the support's: |cos| of their normals at most this (about 17 deg off perpendicular).
constexpr double kPanelPerpendicular = 0.3;

struct PanelRule {
  double inliers = 0;      ///< fraction of voxels within kPanelBand of the plane; 0 = off
  float min_length = 0.f;  ///< m (majorLength)
  float min_width = 0.f;   ///< m (the extent along the second axis, measured as majorLength)
  bool under_support = false;  ///< what lies under a support, inside its hull, is background (UnderSupport)
  bool join_rims = false;      ///< an open container's outer wall joins its inside (container_rims.h)
};

/// Whether a support plane (unit normal towards the sensor) faces the sensor's up (-y) within
/// 60 deg: a floor, a table or a shelf board. A Kinect is held upright, if tilted, while the
/// largest support may be a cabinet front, a shelf's side or a wall.
inline bool facesSensorUp(const Eigen::Vector4f& plane) { return -plane[1] >= 0.5f; }

/// What carries a support, or is its edge. On a support plane that facesSensorUp and holds at
/// least 0.1 m^2 (voxels times the cell area):
///  - a candidate with 90 % of its voxels more than kPanelBand below the plane, whose highest
///    voxel reaches within 10 cm of it, and with half of its voxels inside the support's hull (a
///    GridHull of its voxels), is a table's legs or frame, seen below its front edge;
///  - a candidate no higher than kPanelBand above the plane, at most 5 cm below it (both without
///    its highest and lowest 10 % of voxels: the rim's noise), with half of its voxels more than
///    half the band below it and within 3 cm of the hull, is the support's own edge (a table
///    top's front face, seen below its near rim).
/// Seen from above the table, nothing a robot looks for stands there (whatever stands on a
/// support lies above its plane); objects on the floor in front of a table lie outside its hull.
/// Hulls are built on first use.
class UnderSupport {
 public:
  /// @param supports voxel indices of each support surface; @param planes their planes
  /// @param cell hull cell edge (m), e.g. the voxel size
  UnderSupport(const Cloud& cloud, std::vector<std::vector<int>> supports, std::vector<Eigen::Vector4f> planes,
               float cell);
  ~UnderSupport();
  bool operator()(const std::vector<int>& idx);

 private:
  struct Shape;
  const Cloud& cloud_;
  std::vector<std::vector<int>> supports_;
  std::vector<Eigen::Vector4f> planes_;
  float cell_;
  std::vector<std::unique_ptr<Shape>> shapes_;
  std::vector<float> heights_;  ///< scratch: a candidate's voxel heights above a support (m)
};

/// Declares `panel_inliers`, `panel_min_length` and `panel_min_width` for the PanelRule member `rule`.
template <typename Config>
ParameterBinding<Config>& bindPanelRule(ParameterBinding<Config>& b, PanelRule Config::*rule) {
  return b
      .number([rule](Config& c) -> double& { return (c.*rule).inliers; }, "panel_inliers", "Panel flatness", "", 0, 1,
              0.01, 0.9,
              "An object candidate with at least this fraction of its voxels within 1.5 cm of one plane that stands "
              "perpendicular on a support is a furniture panel (the side of a drawer, box or shelf; a cabinet front), "
              "not an object; 0 turns it off.")
      .number([rule](Config& c) -> float& { return (c.*rule).min_length; }, "panel_min_length", "Panel length", "m", 0,
              2, 0.01, 0.3,
              "Panels are at least this long, longer than the face of a book or a board standing on the table, which "
              "stays an object.")
      .number([rule](Config& c) -> float& { return (c.*rule).min_width; }, "panel_min_width", "Panel width", "m", 0, 1,
              0.01, 0.1,
              "Panels are at least this wide across their length: a nearly flat band, such as the visible part of a "
              "can lying behind another object, stays an object.")
      .flag([rule](Config& c) -> bool& { return (c.*rule).under_support; }, "under_support", "Nothing under supports",
            true,
            "A candidate 90 % below a support facing the sensor's up and half inside its hull carries it (a table's "
            "legs and frame seen below its edge), not an object.")
      .flag([rule](Config& c) -> bool& { return (c.*rule).join_rims; }, "join_rims", "Join container rims", true,
            "A bowl's or cup's outer wall, cut from its inside at the rim, joins it when both rims lie on one "
            "circle above the support and both parts lie under it.");
}

/// True when at least `inliers` of the voxels `idx` lie within kPanelBand of one plane, fitted as
/// described above; the plane (unit normal) goes to `plane`.
bool panelPlane(const Cloud& cloud, const std::vector<int>& idx, double inliers, Eigen::Vector4f& plane);

/// True when the voxel set `idx` of `cloud` is a panel on one of `supports` (planes
/// ax + by + cz + d = 0 with unit normals).
bool isFurniturePanel(const Cloud& cloud, const std::vector<int>& idx, const std::vector<Eigen::Vector4f>& supports,
                      const PanelRule& rule);

/// Pieces of one wall: occluders cut a box's back wall or a shelf's back into pieces shorter
/// than a panel. Upright flat Object segments (90 % in the band of one plane that does not
/// facesSensorUp) whose planes coincide (normals within 10 deg, each centroid within kPanelBand
/// of the other's plane) and that lie at least 3 cm apart are judged together against
/// `supports`; when they make a panel, all turn Background. Returns how many.
int wallPiecesToBackground(const Cloud& cloud, const PanelRule& rule, const std::vector<Eigen::Vector4f>& supports,
                           VoxelSegments& segments);

/// Flat pieces that the field-of-view crop (PreprocessParams::crop) cut out of a larger surface:
/// a flat candidate (90 % of its voxels within kPanelBand of its plane) with voxels along two or
/// more faces of the crop box (within 1.5 voxel edges of a face; per face at least 3 voxels and
/// 2 % of the candidate) is the corner of a wall or a board reaching beyond the box, not an
/// object. Turns those Object segments into Background; returns how many.
int cropPiecesToBackground(const Cloud& voxels, const PreprocessParams& pre, VoxelSegments& segments);

/// Turns every Object segment that is a panel on one of the Support segments' (least-squares)
/// planes, or (with `under_support`) that lies under one of them, into Background, and (with
/// `join_rims`) joins open containers' outer walls to their insides (joinContainerRims); when
/// any was, notes how many (the same words in every algorithm's diagnostics). `cell`: hull cell (m).
void applyPanelRule(const Cloud& cloud, const PanelRule& rule, VoxelSegments& segments, Diagnostics& diagnostics,
                    float cell = 0.01f);

}  // namespace rasor
