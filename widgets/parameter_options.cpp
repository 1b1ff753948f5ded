#include "widgets/parameter_options.h"

#include "core/segmentation/segmenter.h"

namespace rasor {

ParameterSet parameterSetFromOptions(const std::string& algorithm, const std::string& params_file,
                                     const std::vector<std::string>& assignments, const std::string& fallback) {
  std::string name = algorithm;
  if (name.empty() && !params_file.empty() && isParameterSetFile(params_file))
    name = loadParameterSetFile(params_file).algorithm();
  if (name.empty()) name = fallback;
  ParameterSet set = buildParameterSet(name, params_file, assignments);
  if (!assignments.empty()) set.setName((set.name().empty() ? std::string("default") : set.name()) + " + --set");
  return set;
}

}  // namespace rasor
