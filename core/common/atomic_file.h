#pragma once
/// Whole-file writes that never leave a half-written file behind.
#include <string>

namespace rasor {

/// Writes `text` to `path` through `path + ".part"`, fsync and a rename: the target is either
/// the old file or the complete new one. Every write, the fsync, the close and the rename are
/// checked; on any failure (ENOSPC, EIO, missing folder, ...) the temporary file is removed and
/// IoError names `path` and the system's reason. The single writer of whole files in RASOR.
void writeFileAtomic(const std::string& path, const std::string& text);

}  // namespace rasor
