#include "core/params/schema.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/common/atomic_file.h"
#include "core/common/json.h"
#include "core/common/error.h"
#include "core/common/input_file.h"

namespace rasor {

using nlohmann::json;

const char* toString(ParamType t) {
  switch (t) {
    case ParamType::Int: return "int";
    case ParamType::Double: return "double";
    case ParamType::Bool: return "bool";
    case ParamType::Choice: return "choice";
  }
  return "?";
}

namespace {
std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}
}  // namespace

ParameterSchema::ParameterSchema(std::vector<ParameterSpec> specs) : specs_(std::move(specs)) {
  for (auto& s : specs_)
    if (s.type == ParamType::Choice && s.default_choice.empty() && !s.choices.empty()) s.default_choice = s.choices.front();
}

ParameterSchema& ParameterSchema::append(const std::vector<ParameterSpec>& more) {
  for (const auto& s : more) specs_.push_back(s);
  return *this;
}

ParameterSchema& ParameterSchema::addRule(ParameterRule rule) {
  rules_.push_back(std::move(rule));
  return *this;
}

void ParameterSchema::checkRules(const ParameterSet& set, const std::string& source) const {
  for (const auto& r : rules_) {
    const std::string problem = r.check(set);
    if (!problem.empty()) throw ParameterError(source, r.key, problem);
  }
}

const ParameterSpec* ParameterSchema::find(const std::string& key) const {
  for (const auto& s : specs_)
    if (s.key == key) return &s;
  return nullptr;
}

std::string ParameterSchema::keyList() const {
  std::string out;
  for (const auto& s : specs_) out += (out.empty() ? "" : ", ") + s.key;
  return out;
}

const ParameterSpec& ParameterSchema::at(const std::string& key, const std::string& source) const {
  if (const auto* s = find(key)) return *s;
  throw ParameterError(source, key, "unknown parameter; known keys: " + keyList());
}

ParamValue ParameterSchema::validate(const ParameterSpec& spec, const ParamValue& value, const std::string& source) const {
  if (spec.type == ParamType::Choice) {
    const auto* s = std::get_if<std::string>(&value);
    if (!s) throw ParameterError(source, spec.key, "expects one of the names {" + [&] {
      std::string c; for (auto& x : spec.choices) c += (c.empty() ? "" : ", ") + x; return c; }() + "}, got a number");
    for (const auto& c : spec.choices)
      if (c == *s) return value;
    std::string c;
    for (auto& x : spec.choices) c += (c.empty() ? "" : ", ") + x;
    throw ParameterError(source, spec.key, "'" + *s + "' is not one of {" + c + "}");
  }
  const auto* d = std::get_if<double>(&value);
  if (!d) throw ParameterError(source, spec.key, std::string("expects a ") + toString(spec.type) + ", got text");
  if (!std::isfinite(*d)) throw ParameterError(source, spec.key, "value is not finite");
  if (spec.type == ParamType::Bool) {
    if (*d != 0.0 && *d != 1.0) throw ParameterError(source, spec.key, "expects true or false, got " + num(*d));
    return value;
  }
  if (spec.type == ParamType::Int && std::floor(*d) != *d)
    throw ParameterError(source, spec.key, "expects an integer, got " + num(*d));
  if (*d < spec.min || *d > spec.max)
    throw ParameterError(source, spec.key, num(*d) + (spec.unit.empty() ? "" : " " + spec.unit) + " is out of range [" + num(spec.min) +
                                               ", " + num(spec.max) + "]");
  return value;
}

json ParameterSchema::toJson() const {
  json arr = json::array();
  for (const auto& s : specs_) {
    json j = {{"key", s.key}, {"label", s.label}, {"unit", s.unit}, {"type", toString(s.type)}, {"help", s.help}, {"group", s.group}};
    if (s.type == ParamType::Choice) {
      j["choices"] = s.choices;
      j["default"] = s.default_choice;
    } else if (s.type == ParamType::Bool) {
      j["default"] = s.default_number != 0.0;
    } else {
      j["min"] = s.min;
      j["max"] = s.max;
      j["step"] = s.step;
      if (s.type == ParamType::Int) j["default"] = static_cast<long long>(s.default_number);
      else j["default"] = s.default_number;
    }
    arr.push_back(j);
  }
  return arr;
}

ParameterSet::ParameterSet(std::string algorithm, const ParameterSchema& schema) : algorithm_(std::move(algorithm)) {
  for (const auto& s : schema.specs()) {
    if (s.type == ParamType::Choice) values_[s.key] = s.default_choice;
    else values_[s.key] = s.default_number;
    types_[s.key] = s.type;
  }
}

ParamType ParameterSet::type(const std::string& key) const {
  auto it = types_.find(key);
  if (it == types_.end()) throw ParameterError(algorithm_, key, "parameter is not part of this set");
  return it->second;
}

const ParamValue& ParameterSet::value(const std::string& key) const {
  auto it = values_.find(key);
  if (it == values_.end()) throw ParameterError(algorithm_, key, "parameter is not part of this set");
  return it->second;
}

double ParameterSet::number(const std::string& key) const {
  const auto& v = value(key);
  if (const auto* d = std::get_if<double>(&v)) return *d;
  throw ParameterError(algorithm_, key, "is a choice, not a number");
}

const std::string& ParameterSet::choice(const std::string& key) const {
  const auto& v = value(key);
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  throw ParameterError(algorithm_, key, "is a number, not a choice");
}

void ParameterSet::set(const ParameterSchema& schema, const std::string& key, const ParamValue& v, const std::string& source) {
  const auto& spec = schema.at(key, source);
  values_[key] = schema.validate(spec, v, source);
  types_[key] = spec.type;
}

ParamValue parseValue(const ParameterSpec& spec, const std::string& text, const std::string& source) {
  if (spec.type == ParamType::Choice) return text;
  if (spec.type == ParamType::Bool) {
    if (text == "true" || text == "1" || text == "on" || text == "yes") return 1.0;
    if (text == "false" || text == "0" || text == "off" || text == "no") return 0.0;
    throw ParameterError(source, spec.key, "expects true or false, got '" + text + "'");
  }
  try {
    std::size_t used = 0;
    const double d = std::stod(text, &used);
    if (used != text.size()) throw std::invalid_argument(text);
    return d;
  } catch (const std::exception&) {
    throw ParameterError(source, spec.key, std::string("expects a ") + toString(spec.type) + ", got '" + text + "'");
  }
}

void ParameterSet::assign(const ParameterSchema& schema, const std::string& assignment, const std::string& source) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ParameterError(source, assignment, "expected key=value");
  const std::string key = assignment.substr(0, eq);
  const auto& spec = schema.at(key, source);
  set(schema, key, parseValue(spec, assignment.substr(eq + 1), source), source);
}

ParameterSpec numberSpec(const char* key, const char* label, const char* unit, ParamType type, double min, double max,
                         double step, double def, const char* help) {
  ParameterSpec s;
  s.key = key; s.label = label; s.unit = unit; s.type = type;
  s.min = min; s.max = max; s.step = step; s.default_number = def; s.help = help;
  return s;
}

ParameterSpec choiceSpec(const char* key, const char* label, std::vector<std::string> choices, const char* def,
                         const char* help) {
  ParameterSpec s;
  s.key = key; s.label = label; s.type = ParamType::Choice;
  s.choices = std::move(choices); s.default_choice = def; s.help = help;
  return s;
}

json ParameterSet::toJson() const {
  json params = json::object();
  for (const auto& [k, v] : values_) {
    const auto t = types_.find(k);
    const ParamType type = t == types_.end() ? ParamType::Double : t->second;
    if (const auto* s = std::get_if<std::string>(&v)) params[k] = *s;
    else if (type == ParamType::Bool) params[k] = std::get<double>(v) != 0.0;
    else if (type == ParamType::Int) params[k] = static_cast<long long>(std::get<double>(v));
    else params[k] = std::get<double>(v);
  }
  return {{"algorithm", algorithm_}, {"name", name_}, {"params", params}};
}

ParameterSet ParameterSet::fromJson(const json& j, const std::string& algorithm, const ParameterSchema& schema,
                                    const std::string& source) {
  if (!j.is_object()) throw FormatError(source, "", "parameter set must be a JSON object");
  ParameterSet set(algorithm, schema);
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "algorithm" && it.key() != "name" && it.key() != "params" && it.key() != "description")
      throw ParameterError(source, it.key(), "unknown top-level key (expected algorithm, name, description, params)");
  if (j.contains("algorithm")) {
    if (!j["algorithm"].is_string()) throw FormatError(source, "algorithm", "must be a string");
    if (j["algorithm"].get<std::string>() != algorithm)
      throw ParameterError(source, "algorithm", "set is for '" + j["algorithm"].get<std::string>() + "', not '" + algorithm + "'");
  }
  if (j.contains("name")) {
    if (!j["name"].is_string()) throw FormatError(source, "name", "must be a string");
    set.name_ = j["name"].get<std::string>();
  }
  if (!j.contains("params")) {
    schema.checkRules(set, source);
    return set;
  }
  const auto& p = j["params"];
  if (!p.is_object()) throw FormatError(source, "params", "must be an object of key: value");
  for (auto it = p.begin(); it != p.end(); ++it) {
    const auto& spec = schema.at(it.key(), source);
    const auto& v = it.value();
    ParamValue pv;
    if (v.is_string()) pv = v.get<std::string>();
    else if (v.is_boolean()) pv = v.get<bool>() ? 1.0 : 0.0;
    else if (v.is_number()) pv = v.get<double>();
    else throw ParameterError(source, it.key(), std::string("expects a ") + toString(spec.type) + ", got " + v.type_name());
    set.values_[spec.key] = schema.validate(spec, pv, source);
  }
  schema.checkRules(set, source);
  return set;
}

ParameterSet ParameterSet::load(const std::string& path, const std::string& algorithm, const ParameterSchema& schema) {
  const json j = readJsonFile(path);
  auto set = fromJson(j, algorithm, schema, path);
  if (!j.contains("name")) set.name_ = std::filesystem::path(path).stem().string();
  return set;
}

void ParameterSet::save(const std::string& path) const { writeFileAtomic(path, toJson().dump(2) + "\n"); }

}  // namespace rasor
