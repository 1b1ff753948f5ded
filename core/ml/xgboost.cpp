#include "core/ml/xgboost.h"

#include <xgboost/c_api.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "core/common/error.h"

namespace rasor::ml {
namespace {

void check(int rc) {
  if (rc != 0) {
    const std::string why = XGBGetLastError();
    throw AlgorithmError("", "xgboost", why.substr(0, std::min<std::size_t>(300, why.find('\n'))));
  }
}

/// Owns a DMatrix for the duration of one call.
struct Matrix {
  DMatrixHandle h = nullptr;
  explicit Matrix(const FeatureMatrix& x) { check(XGDMatrixCreateFromMat(x.data.data(), x.rows, x.cols, NAN, &h)); }
  ~Matrix() {
    if (h) XGDMatrixFree(h);
  }
  Matrix(const Matrix&) = delete;
  Matrix& operator=(const Matrix&) = delete;
};

}  // namespace

Booster::~Booster() {
  if (handle_) XGBoosterFree(handle_);
}

void Booster::train(const FeatureMatrix& x, const std::vector<float>& labels,
                    const std::vector<std::pair<std::string, std::string>>& params, int rounds) {
  Matrix d(x);
  check(XGDMatrixSetFloatInfo(d.h, "label", labels.data(), labels.size()));
  if (handle_) XGBoosterFree(handle_);
  handle_ = nullptr;
  check(XGBoosterCreate(&d.h, 1, &handle_));
  for (const auto& [k, v] : params) check(XGBoosterSetParam(handle_, k.c_str(), v.c_str()));
  for (int it = 0; it < rounds; ++it) check(XGBoosterUpdateOneIter(handle_, it, d.h));
}

std::vector<float> Booster::predict(const FeatureMatrix& x) const {
  if (!handle_) throw AlgorithmError("", "xgboost", "classifier is not trained");
  if (x.rows == 0) return {};
  Matrix d(x);
  bst_ulong len = 0;
  const float* res = nullptr;
  check(XGBoosterPredict(handle_, d.h, 0, 0, 0, &len, &res));
  return std::vector<float>(res, res + len);
}

std::string Booster::save() const {
  if (!handle_) throw AlgorithmError("", "xgboost", "classifier is not trained");
  bst_ulong len = 0;
  const char* buf = nullptr;
  check(XGBoosterSaveModelToBuffer(handle_, "{\"format\": \"ubj\"}", &len, &buf));
  return std::string(buf, len);
}

void Booster::load(const std::string& bytes, const std::string& source, const std::string& key, const std::string& what) {
  BoosterHandle b = nullptr;
  if (XGBoosterCreate(nullptr, 0, &b) != 0) throw AlgorithmError(source, "xgboost", std::string(XGBGetLastError()).substr(0, 300));
  if (bytes.empty() || XGBoosterLoadModelFromBuffer(b, bytes.data(), bytes.size()) != 0) {
    std::string why = bytes.empty() ? "no bytes" : XGBGetLastError();
    why = why.substr(0, why.find('\n'));  // the first line, not XGBoost's stack trace
    XGBoosterFree(b);
    throw FormatError(source, key, "invalid " + what + ": " + why.substr(0, 200));
  }
  XGBoosterSetParam(b, "nthread", "1");
  if (handle_) XGBoosterFree(handle_);
  handle_ = b;
}

int Booster::features() const {
  bst_ulong n = 0;
  if (!handle_ || XGBoosterGetNumFeature(handle_, &n) != 0) return 0;
  return static_cast<int>(n);
}

}  // namespace rasor::ml
