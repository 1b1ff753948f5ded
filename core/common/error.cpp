#include "core/common/error.h"

namespace rasor {
namespace {
std::string compose(const std::string& source, const std::string& field, const std::string& problem) {
  std::string msg;
  if (!source.empty()) msg += source + ": ";
  if (!field.empty()) msg += field + ": ";
  msg += problem;
  return msg;
}
}  // namespace

Error::Error(std::string source, std::string field, std::string problem)
    : std::runtime_error(compose(source, field, problem)),
      source_(std::move(source)),
      field_(std::move(field)),
      problem_(std::move(problem)) {}

}  // namespace rasor
