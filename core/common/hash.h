#pragma once
/// FNV-1a, the one non-cryptographic hash of the project: model file checksums and cache keys.
#include <cstddef>
#include <cstdint>

namespace rasor {

constexpr std::uint64_t kFnvOffset = 1469598103934665603ull;

/// 64-bit FNV-1a of `n` bytes at `data`, continuing from `h` (chain calls to hash several parts).
inline std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h = kFnvOffset) {
  const auto* c = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ull;
  return h;
}

}  // namespace rasor
