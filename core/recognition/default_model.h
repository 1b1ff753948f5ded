#pragma once
/// The default recognition model that ships in resources/models/default.vfh: the recipe it is
/// trained from (five known objects on the virtual turntable), training it, and the hash of its
/// inputs that the file records so a test can tell a stale file without retraining.
///
/// The recipe: 12 deg turntable steps at the sensor elevations 10-50 deg, which the scene
/// library's cameras and objects span (750 views); TrainOptions defaults. Training renders the
/// views in memory and is deterministic (seeded noise, serial sums), so `make model` writes the
/// same bytes every time from the same sources.
#include <cstdint>
#include <string>
#include <vector>

#include "core/common/progress.h"
#include "core/recognition/model.h"
#include "core/synth/turntable.h"

namespace rasor {

struct ModelRecipe {
  std::vector<std::string> objects;  ///< object model names (resources/objects/NAME.json)
  synth::TurntableOptions turntable;
  TrainOptions train;
};

/// The recipe of resources/models/default.vfh.
ModelRecipe defaultModelRecipe();

/// Path of the shipped default model (in the source tree this binary was built from).
std::string defaultModelPath();

/// FNV-1a (hex) over what a recipe's model is built from: the model format version, every
/// object model file's bytes, the turntable and training options. Code changes (renderer,
/// descriptor) are not covered; `make model` followed by a byte comparison catches those.
/// IoError when an object model file cannot be read.
std::string recipeHash(const ModelRecipe& recipe);

/// Renders the recipe's turntable views and trains the model; training["recipe"] records the
/// options and training["source_hash"] recipeHash(recipe).
VfhModel trainRecipe(const ModelRecipe& recipe, ProgressSink* progress = nullptr);

}  // namespace rasor
