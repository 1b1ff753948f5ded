#pragma once
/// Parameter schemas and parameter sets. Each algorithm declares its parameters exactly once as a
/// ParameterSchema; the GUI sliders, JSON parameter-set validation, `rasor-cli --set key=value`
/// and sweep grids are all built from that one declaration.
#include <nlohmann/json_fwd.hpp>

#include <functional>
#include <map>
#include <string>
#include <variant>
#include <vector>

namespace rasor {

enum class ParamType { Int, Double, Bool, Choice };

/// Name of a ParamType as used in JSON ("int", "double", "bool", "choice").
const char* toString(ParamType t);

/// One declared parameter.
struct ParameterSpec {
  std::string key;    ///< stable identifier used in JSON and on the command line
  std::string label;  ///< short human-readable name (GUI)
  std::string unit;   ///< unit of the value ("m", "deg", "points", "" for none)
  ParamType type = ParamType::Double;
  double min = 0, max = 1, step = 0.01;  ///< numeric range (inclusive) and slider step
  double default_number = 0;             ///< default for Int/Double/Bool (Bool: 0 or 1)
  std::vector<std::string> choices;      ///< allowed values for Choice; first = default unless set
  std::string default_choice;
  std::string help;  ///< one-sentence explanation (tooltip, --help)
  std::string group = "algorithm";  ///< "preprocess" or "algorithm", for panel layout
};

/// A numeric (Int, Double, Bool) spec in one call, for the algorithms' schema tables.
ParameterSpec numberSpec(const char* key, const char* label, const char* unit, ParamType type, double min, double max,
                         double step, double def, const char* help);
/// A Choice spec; `def` must be one of `choices`.
ParameterSpec choiceSpec(const char* key, const char* label, std::vector<std::string> choices, const char* def,
                         const char* help);

/// A parameter value: numbers (Int, Double, Bool as 0/1) or a choice string.
using ParamValue = std::variant<double, std::string>;

class ParameterSet;

/// A rule between several parameters of one schema (e.g. h_min below h_max). Checked wherever a
/// complete set is validated: JSON files, `--set` after all assignments, the GUI, sweep grids.
struct ParameterRule {
  std::string key;  ///< the key an error names (one of the keys the rule reads)
  /// "" when the set satisfies the rule, else the problem, phrased for a user.
  std::function<std::string(const ParameterSet&)> check;
};

/// The declared parameters of one algorithm, in display order.
class ParameterSchema {
 public:
  ParameterSchema() = default;
  explicit ParameterSchema(std::vector<ParameterSpec> specs);

  const std::vector<ParameterSpec>& specs() const { return specs_; }
  /// Spec for a key or nullptr.
  const ParameterSpec* find(const std::string& key) const;
  /// Spec for a key; throws ParameterError listing the known keys.
  const ParameterSpec& at(const std::string& key, const std::string& source = "") const;
  /// Comma-separated list of keys (for error messages).
  std::string keyList() const;
  /// Appends specs (e.g. the shared preprocessing parameters).
  ParameterSchema& append(const std::vector<ParameterSpec>& more);
  /// Adds a cross-field rule.
  ParameterSchema& addRule(ParameterRule rule);
  const std::vector<ParameterRule>& rules() const { return rules_; }
  /// Throws ParameterError naming `source` and the rule's key for the first rule `set` breaks.
  void checkRules(const ParameterSet& set, const std::string& source = "") const;

  /// Checks type and range; throws ParameterError naming key, value and allowed range.
  ParamValue validate(const ParameterSpec& spec, const ParamValue& value, const std::string& source = "") const;
  /// JSON description of the schema (for `rasor-cli algorithms`).
  nlohmann::json toJson() const;

 private:
  std::vector<ParameterSpec> specs_;
  std::vector<ParameterRule> rules_;
};

/// A complete, validated assignment of values for one algorithm's schema.
class ParameterSet {
 public:
  ParameterSet() = default;
  /// All defaults of the schema.
  ParameterSet(std::string algorithm, const ParameterSchema& schema);

  const std::string& algorithm() const { return algorithm_; }
  const std::string& name() const { return name_; }
  void setName(std::string n) { name_ = std::move(n); }

  /// Numeric value (Int, Double, Bool); throws ParameterError for unknown keys.
  double number(const std::string& key) const;
  int integer(const std::string& key) const { return static_cast<int>(number(key)); }
  bool flag(const std::string& key) const { return number(key) != 0.0; }
  const std::string& choice(const std::string& key) const;
  const ParamValue& value(const std::string& key) const;
  const std::map<std::string, ParamValue>& values() const { return values_; }

  /// Sets a value after validating it against the schema.
  void set(const ParameterSchema& schema, const std::string& key, const ParamValue& v, const std::string& source = "");
  /// Parses "key=value" (as on the command line) and sets it.
  void assign(const ParameterSchema& schema, const std::string& assignment, const std::string& source = "--set");

  /// Type of a key's value (as declared by the schema the set was made from).
  ParamType type(const std::string& key) const;
  /// Checks the schema's cross-field rules (see ParameterSchema::checkRules).
  void checkRules(const ParameterSchema& schema, const std::string& source = "") const { schema.checkRules(*this, source); }

  /// `{"algorithm":..., "name":..., "params":{...}}`; ints are written as JSON integers, bools as
  /// true/false, doubles as numbers, choices as strings.
  nlohmann::json toJson() const;
  /// Parses and validates; missing keys take defaults; unknown keys, wrong types, out-of-range
  /// values and broken cross-field rules throw ParameterError naming `source` and the key.
  static ParameterSet fromJson(const nlohmann::json& j, const std::string& algorithm, const ParameterSchema& schema,
                               const std::string& source);
  /// Reads a parameter-set file; IoError / FormatError / ParameterError naming the file.
  static ParameterSet load(const std::string& path, const std::string& algorithm, const ParameterSchema& schema);
  /// Writes atomically (temporary file + rename).
  void save(const std::string& path) const;

  bool operator==(const ParameterSet& o) const { return algorithm_ == o.algorithm_ && values_ == o.values_; }
  bool operator!=(const ParameterSet& o) const { return !(*this == o); }

 private:
  std::string algorithm_;
  std::string name_ = "default";
  std::map<std::string, ParamValue> values_;
  std::map<std::string, ParamType> types_;
};

/// Parses a value string for a spec (numbers, true/false, choice names).
ParamValue parseValue(const ParameterSpec& spec, const std::string& text, const std::string& source);

}  // namespace rasor
