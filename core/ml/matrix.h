#pragma once
/// Feature matrices handed to the library learners (OpenCV ml, XGBoost) of core/ml.
#include <cstddef>
#include <vector>

namespace rasor::ml {

/// Row-major feature matrix: rows samples, cols features (already standardised by the caller).
struct FeatureMatrix {
  int rows = 0, cols = 0;
  std::vector<float> data;
  const float* row(int r) const { return data.data() + static_cast<std::size_t>(r) * cols; }
};

}  // namespace rasor::ml
