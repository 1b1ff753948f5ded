#pragma once
/// Whole-file writes that never leave a half-written file behind: the content goes to
/// `path + ".part"` first and is renamed into place only when complete.
#include <functional>
#include <string>

namespace rasor {

/// Writes `text` (any bytes) to `path` through a temporary file and a rename. Throws IoError
/// naming `path`.
void writeFileAtomic(const std::string& path, const std::string& text);

/// The same for writers that produce a file themselves (PCL's PCD writer): `write` writes the
/// temporary file it is given and throws (or returns false) on failure; the temporary file is
/// removed then and IoError names `path`.
void writeAtomically(const std::string& path, const std::function<bool(const std::string& tmp)>& write);

}  // namespace rasor
