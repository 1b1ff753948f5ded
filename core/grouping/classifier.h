#pragma once
/// Exchangeable binary classifiers that learn P(same object) for a pair of surface patches.
/// Every backend trains on standardised feature rows, predicts a probability in [0, 1] and
/// serialises itself to bytes, so a grouping model file can carry any of them.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/ml/matrix.h"

namespace rasor::grouping {

/// Row-major feature matrix (core/ml), already standardised.
using FeatureMatrix = ml::FeatureMatrix;

class PairClassifier {
 public:
  virtual ~PairClassifier() = default;
  /// Backend name ("rtrees", "boost", "svm", "logreg", "xgboost").
  virtual std::string name() const = 0;
  /// Trains on `x` with labels `y` (1 = same object, 0 = different). Same data and seed, same
  /// bytes from serialize(). Throws AlgorithmError when the data cannot be learned (one class only).
  virtual void train(const FeatureMatrix& x, const std::vector<int>& y, std::uint64_t seed) = 0;
  /// P(same object) for every row of `x`.
  virtual std::vector<double> probabilities(const FeatureMatrix& x) const = 0;
  /// The trained classifier as bytes (the backend's own format).
  virtual std::string serialize() const = 0;
  /// Restores from serialize()'s bytes; throws FormatError naming `source` when they are not valid.
  virtual void deserialize(const std::string& bytes, const std::string& source) = 0;
};

/// Names of every backend, the default first.
std::vector<std::string> classifierBackends();
/// A fresh, untrained classifier; AlgorithmError listing the backends for an unknown name.
std::unique_ptr<PairClassifier> makeClassifier(const std::string& backend);

}  // namespace rasor::grouping
