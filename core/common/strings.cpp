#include "core/common/strings.h"

#include <cctype>

namespace rasor {

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace rasor
