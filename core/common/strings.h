#pragma once
/// Small string helpers shared by the file readers.
#include <string>

namespace rasor {

/// ASCII lower case (file extensions, names); other bytes unchanged.
std::string lower(std::string s);

}  // namespace rasor
