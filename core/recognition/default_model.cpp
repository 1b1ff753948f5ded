#include "core/recognition/default_model.h"

#include <cstdio>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "core/common/build_info.h"
#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/synth/virtual_kinect.h"

namespace rasor {

ModelRecipe defaultModelRecipe() {
  ModelRecipe r;
  r.objects = {"KAFFEEMASCHINE", "KAFFEEKANNE", "PRINGLES", "PFANNER", "CHOCLAIT-CHIPS"};
  r.turntable.step_deg = 12.f;
  r.turntable.elevations_deg = {10.f, 20.f, 30.f, 40.f, 50.f};
  return r;
}

std::string defaultModelPath() { return resourceRoot() + "/resources/models/default.vfh"; }

namespace {

nlohmann::json recipeJson(const ModelRecipe& r) {
  const auto& t = r.turntable;
  const auto& o = r.train;
  const auto& d = o.descriptor;
  return {{"objects", r.objects},
          {"turntable", {{"step_deg", t.step_deg}, {"elevations_deg", t.elevations_deg}, {"distance", t.distance}, {"seed", t.seed}}},
          {"train",
           {{"phi_range_deg", o.phi_range_deg},
            {"theta_range_deg", o.theta_range_deg},
            {"fallback_neighbours", o.fallback_neighbours},
            {"min_relative_sigma", o.min_relative_sigma},
            {"min_colour_sigma", o.min_colour_sigma}}},
          {"descriptor",
           {{"leaf", d.leaf}, {"normal_k", d.normal_k}, {"normal_cell", d.normal_cell}, {"min_points", d.min_points}, {"size_component", d.size_component}}}};
}

}  // namespace

std::string recipeHash(const ModelRecipe& recipe) {
  const std::uint32_t version = kModelFormatVersion;
  std::uint64_t h = fnv1a(&version, sizeof version);
  const std::string options = recipeJson(recipe).dump();
  h = fnv1a(options.data(), options.size(), h);
  for (const auto& name : recipe.objects) {
    const std::string path = synth::objectModelPath(name);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path, "", "cannot read object model file");
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    h = fnv1a(name.data(), name.size(), h);
    h = fnv1a(bytes.data(), bytes.size(), h);
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

VfhModel trainRecipe(const ModelRecipe& recipe, ProgressSink* progress) {
  const auto views = synth::turntableViews(recipe.turntable);
  std::vector<TrainingView> all;
  all.reserve(recipe.objects.size() * views.size());
  std::size_t done = 0;
  for (const auto& obj : recipe.objects)
    for (const auto& v : views) {
      checkCancel(progress);
      const Scan s = synth::renderTurntableView(obj, v, recipe.turntable);
      all.push_back(makeTrainingView(s, obj, v.phi_deg, v.theta_deg, recipe.train.descriptor));
      if (progress) progress->report(double(++done) / double(recipe.objects.size() * views.size()), "turntable views");
    }
  VfhModel m = trainModel(all, recipe.train, progress);
  m.training["recipe"] = recipeJson(recipe);
  m.training["source_hash"] = recipeHash(recipe);
  return m;
}

}  // namespace rasor
