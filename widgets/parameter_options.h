#pragma once
/// `rasor --algorithm NAME --params FILE --set key=value`: the parameter set the GUI starts with,
/// built by the same function as `rasor-cli segment` (buildParameterSet: the file, then every
/// assignment, then the schema's cross-field rules), so both accept and reject the same input.
#include <string>
#include <vector>

#include "core/params/schema.h"

namespace rasor {

/// The set for `algorithm` ("" = the algorithm named in `params_file` when it is a parameter-set
/// file, else `fallback`) from `params_file` ("" = the schema defaults) and `assignments`
/// ("key=value"). With assignments the set's name says so ("NAME + --set"), so the parameter-set
/// box does not show it as the unchanged file or defaults. Throws rasor::Error naming the file or
/// the option and key (unknown algorithm, unreadable file, unknown key, out of range, broken rule).
ParameterSet parameterSetFromOptions(const std::string& algorithm, const std::string& params_file,
                                     const std::vector<std::string>& assignments, const std::string& fallback);

}  // namespace rasor
