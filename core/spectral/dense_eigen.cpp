#include "core/spectral/dense_eigen.h"

namespace rasor::spectral {

Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> symmetricEigen(const Eigen::MatrixXd& a) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(a);
}

}  // namespace rasor::spectral
