#include "core/segmentation/factories.h"
#include "core/segmentation/segmenter.h"
#include "core/segmentation/lookup.h"

#include <algorithm>
#include <cstdlib>
#include <cstdio>

namespace rasor {

namespace {

struct Registered {
  int position;
  SegmenterRegistration::Factory factory;
};

/// Filled by static initializers, before main; a function-local static, so the order in which
/// units initialize does not matter.
std::vector<Registered>& registered() {
  static std::vector<Registered> list;
  return list;
}

bool& registryBuilt() {
  static bool built = false;
  return built;
}

}  // namespace

SegmenterRegistration::SegmenterRegistration(int position, Factory factory) {
  if (registryBuilt()) {
    // Only a static initializer that asks the registry for algorithms before every module has
    // registered gets here: a programming error that would silently hide an algorithm.
    std::fputs("rasor: an algorithm registered after the registry was built\n", stderr);
    std::abort();
  }
  registered().push_back({position, factory});
}

SegmenterRegistry::SegmenterRegistry() {
  registryBuilt() = true;
  algorithms_.push_back(makeEuclideanSegmenter());
  algorithms_.push_back(makeCbsSegmenter());
  algorithms_.push_back(makeLccpSegmenter());
  algorithms_.push_back(makeSciSegmenter());
  algorithms_.push_back(makeSpcSegmenter());
  std::vector<Registered> above = registered();
  std::stable_sort(above.begin(), above.end(), [](const Registered& a, const Registered& b) { return a.position < b.position; });
  for (const Registered& r : above) algorithms_.push_back(r.factory());
}

const SegmenterRegistry& SegmenterRegistry::instance() {
  static const SegmenterRegistry registry;
  return registry;
}

std::vector<std::string> SegmenterRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& a : algorithms_) out.push_back(a->name());
  return out;
}

const Segmenter* SegmenterRegistry::find(const std::string& name) const {
  for (const auto& a : algorithms_)
    if (a->name() == name) return a.get();
  return nullptr;
}

const Segmenter& SegmenterRegistry::get(const std::string& name) const {
  if (const auto* s = find(name)) return *s;
  std::string known;
  for (const auto& n : names()) known += (known.empty() ? "" : ", ") + n;
  throw AlgorithmError("", "algorithm", "unknown algorithm '" + name.substr(0, 60) + "'; known: " + known);
}

}  // namespace rasor

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/common/json.h"
#include "core/common/error.h"
#include "core/common/input_file.h"

namespace rasor {

const Segmenter& segmenterNamedIn(const std::string& name, const std::string& source) {
  try {
    return SegmenterRegistry::instance().get(name);
  } catch (const AlgorithmError& e) {
    throw AlgorithmError(source, e.field(), e.problem());
  }
}

bool isParameterSetFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::path(path).extension() != ".json" || !std::filesystem::is_regular_file(path, ec)) return false;
  try {
    const nlohmann::json j = readJsonFile(path);
    return j.is_object() && j.contains("algorithm") && j.contains("params");
  } catch (const Error&) {
    return false;  // unreadable or not JSON: not a parameter set
  }
}

ParameterSet loadParameterSetFile(const std::string& path) {
  const nlohmann::json j = readJsonFile(path);
  if (!j.is_object() || !j.contains("algorithm") || !j["algorithm"].is_string())
    throw FormatError(path, "algorithm", "a parameter set needs an \"algorithm\" name");
  const Segmenter* s = SegmenterRegistry::instance().find(j["algorithm"].get<std::string>());
  if (!s) segmenterNamedIn(j["algorithm"].get<std::string>(), path);  // throws with the known names
  return ParameterSet::load(path, s->name(), s->schema());
}

ParameterSet buildParameterSet(const std::string& algorithm, const std::string& params_file,
                               const std::vector<std::string>& assignments) {
  const Segmenter& s = segmenterNamedIn(algorithm, "--algorithm");
  ParameterSet set = params_file.empty() ? s.defaults() : ParameterSet::load(params_file, algorithm, s.schema());
  for (const auto& a : assignments) set.assign(s.schema(), a);
  // After all assignments: one --set may repair what another breaks (h_min then h_max).
  if (!assignments.empty()) set.checkRules(s.schema(), "--set");
  return set;
}

}  // namespace rasor
