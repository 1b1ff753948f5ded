#pragma once
/// One XGBoost booster (C API) shared by the grouping model's pair classifier and the selector's
/// scene classifier: training from a FeatureMatrix, prediction, and the model as UBJSON bytes.
/// Errors of the library become AlgorithmError (training, prediction) or FormatError (loading).
#include <string>
#include <utility>
#include <vector>

#include "core/ml/matrix.h"

namespace rasor::ml {

class Booster {
 public:
  Booster() = default;
  ~Booster();
  Booster(const Booster&) = delete;
  Booster& operator=(const Booster&) = delete;

  bool trained() const { return handle_ != nullptr; }
  /// Trains a fresh booster: `params` in order (the seed among them), then `rounds` iterations.
  void train(const FeatureMatrix& x, const std::vector<float>& labels, const std::vector<std::pair<std::string, std::string>>& params,
             int rounds);
  /// Raw prediction output for every row (rows x outputs values, row-major).
  std::vector<float> predict(const FeatureMatrix& x) const;
  /// The model as UBJSON bytes.
  std::string save() const;
  /// Restores save()'s bytes (one thread for prediction); FormatError(source, key, "invalid
  /// <what>: ...") when they are not a model.
  void load(const std::string& bytes, const std::string& source, const std::string& key, const std::string& what);
  /// Number of features the model was trained on (0 when untrained or unknown).
  int features() const;

 private:
  void* handle_ = nullptr;
};

}  // namespace rasor::ml
