#pragma once
/// Chi-square over fixed-size blocks of histogram bins, shared by the full descriptor distance
/// (vfh.cpp) and the k-NN over the compact scan index (recognizer.cpp).
#include <Eigen/Core>

namespace rasor::detail {

/// Chi-square terms of bins [0, N) of a and b: fixed-size Eigen arrays so the sum runs in SIMD
/// packets on any x86-64 (a scalar loop's sequential float sum cannot be vectorised).
/// t == 0 implies d == 0, so 0 / (t + tiny) avoids a branch.
template <int N>
float chiBlock(const float* a, const float* b) {
  const Eigen::Map<const Eigen::Array<float, N, 1>> x(a), y(b);
  return ((x - y).square() / (x + y + 1e-30f)).sum();
}

}  // namespace rasor::detail
