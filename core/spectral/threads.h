#pragma once
/// Keeps Eigen's and Spectra's internal OpenMP parallelism off inside a scope. Their products
/// here are small (m x 30 blocks, sparse factors), where a second thread costs more in start-up
/// and spin-waiting than it saves, several times more on a loaded machine. omp_set_num_threads
/// only changes the calling thread's setting, so other threads are unaffected.
#include <omp.h>

namespace rasor::spectral {

class SerialEigenScope {
 public:
  SerialEigenScope() : saved_(omp_get_max_threads()) { omp_set_num_threads(1); }
  ~SerialEigenScope() { omp_set_num_threads(saved_); }
  SerialEigenScope(const SerialEigenScope&) = delete;
  SerialEigenScope& operator=(const SerialEigenScope&) = delete;

 private:
  int saved_;
};

}  // namespace rasor::spectral
