#pragma once
/// Counter-based random numbers for the virtual Kinect: every value is a pure function of
/// (key, counter), so pixels rendered by different OpenMP threads in any order draw exactly the
/// same numbers, and a scan is byte-identical for the same (seed, scan index).
#include <cmath>
#include <cstdint>

#include "core/common/math.h"
#include "core/common/random.h"

namespace rasor::synth {

/// SplitMix64 (core/common/random.h): the basis of every hash here.
inline std::uint64_t mix64(std::uint64_t z) { return splitMix64(z); }

/// Hashes a sequence of integers into one key (order matters).
inline std::uint64_t hashKey(std::uint64_t a, std::uint64_t b = 0, std::uint64_t c = 0, std::uint64_t d = 0) {
  std::uint64_t h = mix64(a ^ 0x243f6a8885a308d3ull);
  h = mix64(h ^ b);
  h = mix64(h ^ (c + 0x13198a2e03707344ull));
  return mix64(h ^ (d + 0xa4093822299f31d0ull));
}

/// Uniform float in [0, 1) from a 64-bit hash.
inline float unitFloat(std::uint64_t h) { return static_cast<float>(h >> 40) * (1.0f / 16777216.0f); }

/// A stream of random numbers for one key (one pixel, one scan, ...). Cheap to create.
class CounterRng {
 public:
  explicit CounterRng(std::uint64_t key) : key_(key) {}
  std::uint64_t next() { return mix64(key_ + 0x9e3779b97f4a7c15ull * ++counter_); }
  /// Uniform in [0, 1).
  float uniform() { return unitFloat(next()); }
  /// Approximately standard normal from one hash: the sum of four 16-bit uniforms, scaled to unit
  /// variance (Irwin-Hall, tails cut at +-3.46). Several times cheaper than gaussian(); used
  /// where the exact tail does not matter (colour noise, clamped jitter).
  float approxGaussian() {
    const std::uint64_t h = next();
    const float sum = static_cast<float>((h & 0xffff) + ((h >> 16) & 0xffff) + ((h >> 32) & 0xffff) + (h >> 48));
    return (sum * (1.0f / 65536.0f) - 2.0f) * 1.7320508f;
  }
  /// Standard normal (Box-Muller; the second value of each pair is kept for the next call).
  float gaussian() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const float u1 = 1.0f - uniform();  // (0, 1]: log stays finite
    const float u2 = uniform();
    const float r = std::sqrt(-2.0f * std::log(u1));
    const float a = 2.f * kPiF * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }

 private:
  std::uint64_t key_;
  std::uint64_t counter_ = 0;
  float spare_ = 0.f;
  bool has_spare_ = false;
};

}  // namespace rasor::synth
