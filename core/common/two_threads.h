#pragma once
/// Two independent parts of one job on two threads, the way the shared stages split their work
/// (preprocessing's halves of the points, the two label images, supervoxel adjacency's two runs
/// of cell layers).
#include <omp.h>

#include <exception>

namespace rasor {

/// Calls part(0) and part(1), on two OpenMP threads when `parallel` and the caller's OpenMP
/// setting allows more than one (sweep and cross-validation workers run one experiment per thread
/// with one OpenMP thread each), else one after the other. The parts must write disjoint data.
/// An exception may not leave an OpenMP region: each part's is caught there and the first is
/// rethrown after both ran.
template <typename Part>
void inTwoParts(bool parallel, Part&& part) {
  std::exception_ptr failed[2];
#pragma omp parallel for num_threads(2) schedule(static, 1) if (parallel && omp_get_max_threads() > 1)
  for (int k = 0; k < 2; ++k) {
    try {
      part(k);
    } catch (...) {
      failed[k] = std::current_exception();
    }
  }
  for (const auto& e : failed)
    if (e) std::rethrow_exception(e);
}

}  // namespace rasor
