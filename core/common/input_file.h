#pragma once
/// Checks made before any input file is opened, shared by every loader.
#include <cstdint>
#include <string>

namespace rasor {

/// Largest input file any loader reads as a whole (text formats: JSON, ASCII PCD/PLY headers):
/// 1 GiB, far beyond any real scene, selector or sweep definition.
constexpr std::uintmax_t kMaxTextFileBytes = std::uintmax_t(1) << 30;

/// Throws IoError naming `path` unless it is an existing regular file (symlinks followed).
/// Opening a FIFO or a device blocks or never ends, and a symlink loop would only fail later
/// with a generic message, so this runs before any stream is opened. Returns the size in bytes.
std::uintmax_t requireRegularFile(const std::string& path);

/// Reads a whole regular file of at most `max_bytes` bytes (IoError / FormatError naming it).
std::string readFileLimited(const std::string& path, std::uintmax_t max_bytes = kMaxTextFileBytes);

}  // namespace rasor
