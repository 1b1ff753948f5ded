#include "core/segmentation/factories.h"
#include "core/segmentation/segmenter.h"

namespace rasor {

SegmenterRegistry::SegmenterRegistry() {
  algorithms_.push_back(makeEuclideanSegmenter());
  algorithms_.push_back(makeCbsSegmenter());
  algorithms_.push_back(makeLccpSegmenter());
  algorithms_.push_back(makeSciSegmenter());
  algorithms_.push_back(makeSpcSegmenter());
  algorithms_.push_back(makeAutoSegmenter());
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
  throw AlgorithmError("", name, "unknown algorithm; known: " + known);
}

}  // namespace rasor

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace rasor {

bool isParameterSetFile(const std::string& path) {
  if (std::filesystem::path(path).extension() != ".json" || !std::filesystem::is_regular_file(path)) return false;
  std::ifstream in(path);
  const auto j = nlohmann::json::parse(in, nullptr, false);
  return j.is_object() && j.contains("algorithm") && j.contains("params");
}

ParameterSet loadParameterSetFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError(path, "", std::filesystem::exists(path) ? "cannot read file" : "file does not exist");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw FormatError(path, "", std::string("invalid JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("algorithm") || !j["algorithm"].is_string())
    throw FormatError(path, "algorithm", "a parameter set needs an \"algorithm\" name");
  const Segmenter* s = SegmenterRegistry::instance().find(j["algorithm"].get<std::string>());
  if (!s) SegmenterRegistry::instance().get(j["algorithm"].get<std::string>());  // throws with the known names
  return ParameterSet::load(path, s->name(), s->schema());
}

ParameterSet buildParameterSet(const std::string& algorithm, const std::string& params_file,
                               const std::vector<std::string>& assignments) {
  const Segmenter& s = SegmenterRegistry::instance().get(algorithm);
  ParameterSet set = params_file.empty() ? s.defaults() : ParameterSet::load(params_file, algorithm, s.schema());
  for (const auto& a : assignments) set.assign(s.schema(), a);
  return set;
}

}  // namespace rasor
