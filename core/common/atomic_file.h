#pragma once
/// Whole-file writes that never leave a half-written file behind.
#include <string>

namespace rasor {

/// Writes `text` to `path` through a temporary file and a rename. Throws IoError naming `path`.
void writeFileAtomic(const std::string& path, const std::string& text);

}  // namespace rasor
