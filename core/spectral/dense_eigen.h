#pragma once
/// The one instantiation of Eigen's dense symmetric eigensolver for dynamic double matrices.
/// SelfAdjointEigenSolver<MatrixXd>::compute costs about 8 s of compile time in every unit that
/// instantiates it (and once more for every expression type passed in); nystrom, sparse_graph
/// and the spectral tests share this one instead.
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace rasor::spectral {

/// Eigen-decomposition of the dense symmetric matrix `a` (only its lower triangle is read):
/// eigenvalues ascending, eigenvectors as columns; check info() for success.
Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> symmetricEigen(const Eigen::MatrixXd& a);

}  // namespace rasor::spectral
