#pragma once
/// Reading JSON input files with errors that name the file and the key path of the problem
/// ("scene.json: objects[2].pose.position: must be 3 numbers"). Every JSON file RASOR reads
/// (parameter sets, sweep definitions, scenes, scene descriptions, selectors, model headers)
/// goes through readJsonFile; validation of nested content through JsonNode.
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace rasor {

/// Parses a JSON file. IoError when it is missing or unreadable, FormatError "invalid JSON"
/// (with the parser's position) when it is malformed; both name `path`.
nlohmann::json readJsonFile(const std::string& path);
/// Parses JSON text from `source` (a file name or description for errors); FormatError naming it.
nlohmann::json parseJson(const std::string& text, const std::string& source);

/// A JSON value with the key path that leads to it. Every accessor checks the type (and range)
/// and throws FormatError(source, path, problem) otherwise. Holds references: the value and the
/// source string must outlive the node.
struct JsonNode {
  const nlohmann::json& j;
  std::string path;  ///< "objects[2].pose", "" for the root
  const std::string& source;

  [[noreturn]] void fail(const std::string& problem) const;

  bool has(const char* key) const { return j.is_object() && j.contains(key); }
  /// The child `key`; fails with "is missing" when absent.
  JsonNode operator[](const char* key) const;
  /// Element i of an array.
  JsonNode at(std::size_t i) const;
  /// `path.key`.
  std::string join(const std::string& key) const { return path.empty() ? key : path + "." + key; }

  void requireObject() const;
  void requireArray() const;
  /// Rejects keys not in `keys` ("comment" is always allowed); `what` names the kind of object.
  void allowKeys(const std::vector<const char*>& keys, const std::string& what = "") const;

  std::string string() const;
  bool boolean() const;
  /// A finite number.
  float number() const;
  /// A finite number in [lo, hi].
  float number(float lo, float hi) const;
  float positive() const;
  /// An integer in [lo, hi].
  long long integer(long long lo, long long hi) const;
  /// An array of `n` finite numbers (all > 0 with `positive_only`); `what` ends the message.
  std::vector<float> numbers(std::size_t n, bool positive_only, const char* what) const;
  Eigen::Vector3f vec3() const;
  /// A non-zero vector, normalised.
  Eigen::Vector3f direction() const;
};

}  // namespace rasor
