#pragma once
/// Experiment definitions for parameter sweeps (thesis 4.2.2): one algorithm, a base parameter
/// set, a grid of values per varied key, the scenes and how many scans of each, and the scores to
/// record. Everything is validated against the algorithm's schema when the definition is parsed,
/// so a typo or an out-of-range value fails before any experiment runs.
///
/// JSON format (paths relative to the definition file):
/// ```json
/// {
///   "name": "cbs-mosd",                       // optional, default: file stem
///   "algorithm": "cbs",
///   "base": {"distance": 0.02},               // key: value, or a parameter-set file name
///   "grid": {
///     "point_color_threshold": [10, 20, 30],  // a list of values
///     "distance": {"min": 0.01, "max": 0.03, "step": 0.01}   // or an inclusive range
///   },
///   "scenes": ["../data/mosd/learn", "scenes/box/*.json", "learn0.pcd"],
///   "scans_per_scene": 3,                     // optional, 0 = all (recorded) / 1 (synthetic)
///   "scores": ["overlap_f", "percent75"]      // names from scoreNames(), or {"name":..., ...options}
/// }
/// ```
/// Scene entries: a folder with scene.json, a scene.json or scene-description .json is one scene;
/// a .pcd/.ply file is one scene with one scan (mOSD: every file is its own arrangement); a folder
/// without scene.json holds scenes: its sub-folders with scene.json and its scene descriptions,
/// or else every scan file as its own scene. Globs (`*`, `?`) match file names in one folder.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "core/io/scene.h"
#include "core/params/schema.h"

namespace rasor {

/// Values of one varied parameter.
struct GridAxis {
  std::string key;
  std::vector<ParamValue> values;  ///< validated against the schema, in the order given
};

/// One scene of a sweep and the scans of it that are used.
struct SweepScene {
  Scene scene;
  std::string name;   ///< unique row name ("learn0", "box-1")
  std::string group;  ///< scene group for profile boundaries (mOSD category, scene group)
  std::size_t scans = 0;  ///< scans used: the first `scans` of the scene
};

struct ExperimentDefinition {
  std::string name;
  std::string algorithm;
  std::string source;  ///< file it was read from ("" when parsed from memory)
  ParameterSet base;
  std::vector<GridAxis> grid;
  std::vector<std::string> scene_entries;  ///< as written (resolved relative to `base_dir`)
  std::string base_dir;
  int scans_per_scene = 0;
  nlohmann::json scores = nlohmann::json::array();  ///< score specs, normalised to objects
  nlohmann::json raw;  ///< the definition as read (stored with the results)

  /// Number of parameter sets the grid expands to (product of the axis sizes; 1 for no grid).
  std::size_t gridSize() const;
  /// Canonical JSON used to decide whether a results folder belongs to this definition.
  nlohmann::json canonical() const;
};

/// Parses and validates a definition: unknown algorithm (AlgorithmError), unknown keys, bad types
/// or values outside the schema range (ParameterError naming `source`, the key and the range),
/// empty grids or scene lists, unknown scores (FormatError / ParameterError).
ExperimentDefinition parseExperimentDefinition(const nlohmann::json& j, const std::string& source,
                                               const std::string& base_dir);
/// Reads a definition file; IoError / FormatError naming the file.
ExperimentDefinition loadExperimentDefinition(const std::string& path);

/// Expands a range axis: min, min+step, ... <= max (with a tolerance of step/1000, so 0.01 steps
/// reach their end despite rounding). Throws ParameterError for step <= 0 or max < min.
std::vector<double> expandRange(double min, double max, double step, const std::string& source, const std::string& key);

/// All parameter sets of the grid: the base set with every combination of axis values, the last
/// axis varying fastest. Set i is named "<algorithm>-<i>".
std::vector<ParameterSet> expandGrid(const ExperimentDefinition& def);

/// The scenes of the definition in the order given (entries expanded in natural name order);
/// throws IoError naming the entry when it matches nothing or a scene has no scan.
std::vector<SweepScene> resolveScenes(const ExperimentDefinition& def);

/// Short text of a parameter value ("0.02", "rgb").
std::string formatValue(const ParamValue& v);

}  // namespace rasor
