#pragma once
/// Seeded random numbers that are the same on every platform: SplitMix64 (Steele, Lea, Flood),
/// instead of <random> distributions, whose output differs between standard libraries. A
/// parameter set or scene seed must give the same result everywhere.
#include <cstdint>

namespace rasor {

/// The SplitMix64 step: adds the golden-ratio increment, then the bijective 64-bit finaliser
/// (good avalanche). The basis of every seeded generator and hash in RASOR.
inline std::uint64_t splitMix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

/// A sequential SplitMix64 generator.
class SplitMix {
 public:
  explicit SplitMix(std::uint64_t seed) : state_(seed * 0x9e3779b97f4a7c15ull + 0x632be59bd9b4e019ull) {}
  std::uint64_t next() {
    const std::uint64_t z = splitMix64(state_);
    state_ += 0x9e3779b97f4a7c15ull;
    return z;
  }
  /// Uniform in [0, 1) with 53 bits.
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
  /// Uniform integer in [0, n); n > 0. The modulo bias is below 2^-40 for the sizes used here.
  std::uint64_t below(std::uint64_t n) { return next() % n; }

 private:
  std::uint64_t state_;
};

/// Derives an independent seed for sub-task `salt` (block, restart) from a parameter-set seed.
inline std::uint64_t deriveSeed(std::uint64_t seed, std::uint64_t salt) {
  SplitMix g(seed ^ (salt * 0xd1b54a32d192ed03ull));
  return g.next();
}

}  // namespace rasor
