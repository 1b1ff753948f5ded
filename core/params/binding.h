#pragma once
/// Typed parameters: an option struct (an algorithm's `Config`, the preprocessing parameters,
/// the recognition options) declares each parameter once, as one of its fields bound to the spec
/// (key, label, unit, range, step, default, help, group). The schema and the reader of a
/// ParameterSet come from that one table, so the struct and the schema cannot diverge and the
/// code that uses a value names a field, not a string key (a misspelled field does not compile).
///
///   struct Config { float tolerance; int min_size; bool remove_plane; Mode mode; };
///   const ParameterBinding<Config>& binding() {
///     static const auto b = ParameterBinding<Config>()
///         .number(&Config::tolerance, "cluster_tolerance", "Cluster tolerance", "m", 0.005, 0.2, 0.005, 0.02, "...")
///         .number(&Config::min_size, "min_cluster_size", "Minimum cluster size", "voxels", 1, 1e5, 1, 50, "...")
///         .flag(&Config::remove_plane, "remove_plane", "Remove dominant plane", true, "...")
///         .choice(&Config::mode, "mode", "Mode", {{"fast", Mode::Fast}, {"exact", Mode::Exact}}, "fast", "...")
///         .rule("min_cluster_size", [](const Config& c) { return c.min_size > 0 ? "" : "must be positive"; });
///     return b;
///   }
///   const Config c = binding().read(set);   // values of a validated set, typed
///
/// Bound fields take their defaults from the table only: leave them without initializers, so
/// there is no second default that could drift. Fields derived from bound ones (radians from
/// degrees, nested option structs) are filled by `derive`.
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/common/error.h"
#include "core/params/schema.h"

namespace rasor {

template <typename Config>
class ParameterBinding {
  template <typename Field>
  static decltype(auto) ref(Config& c, const Field& f) {
    if constexpr (std::is_member_object_pointer_v<Field>) return (c.*f);
    else return f(c);
  }

 public:
  /// The type of the value a field (member pointer or accessor) refers to.
  template <typename Field>
  using FieldType = std::remove_reference_t<decltype(ref(std::declval<Config&>(), std::declval<const Field&>()))>;

  ParameterBinding() : table_(std::make_shared<Table>()) {}

  /// Group of the specs added after this call ("preprocess", "algorithm", "recognition", ...).
  ParameterBinding& group(const char* name) {
    mutableTable().group = name;
    return *this;
  }

  /// A numeric parameter. A floating-point field gives a Double, an integral one an Int.
  /// `field` is a data member pointer or a callable returning a reference into the Config
  /// (e.g. `[](Config& c) -> float& { return c.box_min.x(); }`).
  template <typename Field>
  ParameterBinding& number(Field field, const char* key, const char* label, const char* unit, double min, double max,
                           double step, double def, const char* help) {
    using T = FieldType<Field>;
    static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>, "number() binds a numeric field; use flag()");
    const ParamType type = std::is_floating_point_v<T> ? ParamType::Double : ParamType::Int;
    return add(numberSpec(key, label, unit, type, min, max, step, def, help),
               [field, k = std::string(key)](const ParameterSet& s, Config& c) { ref(c, field) = static_cast<T>(s.number(k)); });
  }

  /// A Bool parameter bound to a bool field.
  template <typename Field>
  ParameterBinding& flag(Field field, const char* key, const char* label, bool def, const char* help) {
    using T = FieldType<Field>;
    static_assert(std::is_same_v<T, bool>, "flag() binds a bool field");
    return add(numberSpec(key, label, "", ParamType::Bool, 0, 1, 1, def ? 1 : 0, help),
               [field, k = std::string(key)](const ParameterSet& s, Config& c) { ref(c, field) = s.flag(k); });
  }

  /// A Choice parameter: each name maps to a value of the field (an enum, or the name itself).
  /// `options` are listed in this order; `def` must be one of the names.
  template <typename Field>
  ParameterBinding& choice(Field field, const char* key, const char* label,
                           std::vector<std::pair<std::string, FieldType<Field>>> options, const char* def,
                           const char* help) {
    std::vector<std::string> names;
    for (const auto& o : options) names.push_back(o.first);
    bool known = false;
    for (const auto& n : names) known |= n == def;
    if (!known) throw ParameterError("schema", key, std::string("default '") + def + "' is not one of its choices");
    return add(choiceSpec(key, label, names, def, help),
               [field, k = std::string(key), options](const ParameterSet& s, Config& c) {
                 const std::string& v = s.choice(k);
                 for (const auto& o : options)
                   if (o.first == v) {
                     ref(c, field) = o.second;
                     return;
                   }
                 throw ParameterError(s.algorithm(), k, "'" + v + "' is not one of its choices");
               });
  }

  /// A cross-field rule: `check` returns "" when the values agree, else the problem. The error
  /// names `key`. Part of the schema, so every validated set is checked.
  template <typename Check>
  ParameterBinding& rule(const char* key, Check check) {
    mutableTable().rules.push_back({key, std::function<std::string(const Config&)>(check)});
    return *this;
  }

  /// Fills fields derived from the bound ones; runs at the end of every read().
  template <typename Derive>
  ParameterBinding& derive(Derive d) {
    mutableTable().derive.push_back(std::function<void(Config&)>(d));
    return *this;
  }

  /// The declared specs, in declaration order.
  const std::vector<ParameterSpec>& specs() const { return table_->specs; }

  /// The schema: `prefix`'s specs and rules (e.g. the shared preprocessing), then this table's.
  ParameterSchema schema(const ParameterSchema& prefix = ParameterSchema()) const {
    ParameterSchema out = prefix;
    out.append(table_->specs);
    const std::shared_ptr<const Table> t = table_;
    for (const auto& r : t->rules) {
      auto check = r.second;
      out.addRule({r.first, [t, check](const ParameterSet& s) { return check(readWith(*t, s)); }});
    }
    return out;
  }

  /// The typed values of a set whose schema includes this table (validated: ranges and rules).
  Config read(const ParameterSet& set) const { return readWith(*table_, set); }

 private:
  struct Table {
    std::string group = "algorithm";
    std::vector<ParameterSpec> specs;
    std::vector<std::function<void(const ParameterSet&, Config&)>> readers;
    std::vector<std::pair<std::string, std::function<std::string(const Config&)>>> rules;
    std::vector<std::function<void(Config&)>> derive;
  };

  static Config readWith(const Table& t, const ParameterSet& set) {
    Config c{};
    for (const auto& r : t.readers) r(set, c);
    for (const auto& d : t.derive) d(c);
    return c;
  }

  /// Tables are shared by copies (schemas' rules keep them alive); copy on write while building.
  Table& mutableTable() {
    if (table_.use_count() > 1) table_ = std::make_shared<Table>(*table_);
    return *table_;
  }

  ParameterBinding& add(ParameterSpec spec, std::function<void(const ParameterSet&, Config&)> reader) {
    Table& t = mutableTable();
    for (const auto& s : t.specs)
      if (s.key == spec.key) throw ParameterError("schema", spec.key, "declared twice");
    spec.group = t.group;
    t.specs.push_back(std::move(spec));
    t.readers.push_back(std::move(reader));
    return *this;
  }

  std::shared_ptr<Table> table_;
};

}  // namespace rasor
