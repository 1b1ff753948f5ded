#pragma once
// Hand-made selector training data for the tests: candidates are algorithms' defaults under a
// name, scenes are rows of (group, first feature values, candidate scores) with every other
// scene feature 0.
#include <string>
#include <vector>

#include "core/segmentation/segmenter.h"
#include "core/selection/selector.h"

namespace rasor::test {

/// `algorithm`'s defaults named `name`.
inline ParameterSet namedDefaults(const std::string& algorithm, const std::string& name) {
  ParameterSet p = SegmenterRegistry::instance().get(algorithm).defaults();
  p.setName(name);
  return p;
}

struct SelectorRow {
  std::string group;
  std::vector<double> features;  ///< the first scene features; the rest are 0
  std::vector<double> scores;    ///< one per candidate
};

/// Selector data scored by overlap F, one scene per row ("scene-0", "scene-1", ...).
inline SelectorData selectorData(std::vector<ParameterSet> candidates, const std::vector<SelectorRow>& rows) {
  SelectorData d;
  d.score = "overlap_f";
  d.candidates = std::move(candidates);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    SelectorScene s;
    s.name = "scene-" + std::to_string(i);
    s.group = rows[i].group;
    s.features.values = std::vector<double>(SceneFeatures::names().size(), 0.0);
    for (std::size_t f = 0; f < rows[i].features.size(); ++f) s.features.values[f] = rows[i].features[f];
    s.scores = rows[i].scores;
    d.scenes.push_back(s);
  }
  return d;
}

}  // namespace rasor::test
