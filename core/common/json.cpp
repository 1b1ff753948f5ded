#include "core/common/json.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/common/error.h"
#include "core/common/input_file.h"

namespace rasor {

using nlohmann::json;

json readJsonFile(const std::string& path) {
  // Regular files only and a size ceiling: a FIFO would block, a symlink loop fail obscurely.
  return parseJson(readFileLimited(path), path);
}

json parseJson(const std::string& text, const std::string& source) {
  try {
    return json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for numbers like 1e400
    throw FormatError(source, "", std::string("invalid JSON: ") + e.what());
  }
}

void JsonNode::fail(const std::string& problem) const { throw FormatError(source, path, problem); }

JsonNode JsonNode::operator[](const char* key) const {
  if (!has(key)) JsonNode{j, join(key), source}.fail("is missing");
  return JsonNode{j.at(key), join(key), source};
}

JsonNode JsonNode::at(std::size_t i) const { return JsonNode{j.at(i), path + "[" + std::to_string(i) + "]", source}; }

void JsonNode::requireObject() const {
  if (!j.is_object()) fail("must be an object");
}

void JsonNode::requireArray() const {
  if (!j.is_array()) fail("must be an array");
}

void JsonNode::allowKeys(const std::vector<const char*>& keys, const std::string& what) const {
  requireObject();
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key() == "comment") continue;
    if (std::find_if(keys.begin(), keys.end(), [&](const char* k) { return it.key() == k; }) != keys.end()) continue;
    std::string allowed;
    for (const char* k : keys) allowed += std::string(allowed.empty() ? "" : ", ") + k;
    JsonNode{it.value(), join(it.key()), source}.fail("unknown key" + (what.empty() ? "" : " for a " + what) +
                                                      " (allowed: " + allowed + ")");
  }
}

std::string JsonNode::string() const {
  if (!j.is_string()) fail("must be a string");
  return j.get<std::string>();
}

bool JsonNode::boolean() const {
  if (!j.is_boolean()) fail("must be true or false");
  return j.get<bool>();
}

float JsonNode::number() const {
  if (!j.is_number()) fail("must be a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail("must be a finite number");
  return static_cast<float>(v);
}

float JsonNode::number(float lo, float hi) const {
  const float v = number();
  if (v < lo || v > hi) {
    std::ostringstream os;
    os << "must be between " << lo << " and " << hi << " (got " << v << ")";
    fail(os.str());
  }
  return v;
}

float JsonNode::positive() const {
  const float v = number();
  if (!(v > 0.f)) fail("must be a positive number");
  return v;
}

long long JsonNode::integer(long long lo, long long hi) const {
  if (!j.is_number_integer() && !j.is_number_unsigned()) fail("must be an integer");
  const long long v = j.is_number_unsigned() ? static_cast<long long>(j.get<unsigned long long>()) : j.get<long long>();
  if (v < lo || v > hi) fail("must be an integer between " + std::to_string(lo) + " and " + std::to_string(hi));
  return v;
}

std::vector<float> JsonNode::numbers(std::size_t n, bool positive_only, const char* what) const {
  const std::string msg = "must be " + std::to_string(n) + (positive_only ? " positive numbers" : " numbers") + what;
  if (!j.is_array() || j.size() != n) fail(msg);
  std::vector<float> out;
  for (const auto& e : j) {
    if (!e.is_number() || !std::isfinite(e.get<double>())) fail(msg);
    const float v = e.get<float>();
    if (positive_only && !(v > 0.f)) fail(msg);
    out.push_back(v);
  }
  return out;
}

Eigen::Vector3f JsonNode::vec3() const {
  const auto v = numbers(3, false, "");
  return {v[0], v[1], v[2]};
}

Eigen::Vector3f JsonNode::direction() const {
  const Eigen::Vector3f v = vec3();
  if (v.norm() < 1e-9f) fail("must be a non-zero vector");
  return v.normalized();
}

}  // namespace rasor
