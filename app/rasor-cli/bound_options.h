#pragma once
/// Command-line options generated from a ParameterBinding: one option per declared parameter
/// (`-k` for one-letter keys, `--size-tolerance` for `size_tolerance`), validated by the schema
/// (range, type) exactly like `--set` and JSON files, help and default from the spec.
#include <CLI/CLI.hpp>

#include <memory>
#include <sstream>
#include <string>

#include "core/params/binding.h"

namespace rasor::cli {

/// Adds the options of `binding`; every given value updates `target` (which starts at the
/// binding's defaults). Bad values throw ParameterError naming the option.
template <typename Config>
void addBoundOptions(CLI::App* cmd, const ParameterBinding<Config>& binding, Config& target) {
  const auto schema = std::make_shared<const ParameterSchema>(binding.schema());
  const auto set = std::make_shared<ParameterSet>("options", *schema);
  target = binding.read(*set);
  for (const ParameterSpec& spec : schema->specs()) {
    std::string name = spec.key;
    for (char& c : name) c = c == '_' ? '-' : c;
    name = (name.size() == 1 ? "-" : "--") + name;
    std::ostringstream def;
    if (spec.type == ParamType::Choice) def << spec.default_choice;
    else if (spec.type == ParamType::Bool) def << (spec.default_number != 0 ? "true" : "false");
    else def << spec.default_number;
    cmd->add_option_function<std::string>(
           name,
           [schema, set, binding, &target, key = spec.key, name](const std::string& v) {
             set->assign(*schema, key + "=" + v, name);
             target = binding.read(*set);
           },
           spec.help + (spec.unit.empty() ? "" : " (" + spec.unit + ")"))
        ->default_str(def.str());
  }
}

}  // namespace rasor::cli
