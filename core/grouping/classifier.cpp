#include "core/grouping/classifier.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/common/error.h"
#include "core/ml/opencv_ml.h"
#include "core/ml/xgboost.h"

namespace rasor::grouping {
namespace {

void requireTwoClasses(const std::vector<int>& y, const std::string& backend) {
  const auto pos = std::count(y.begin(), y.end(), 1);
  if (y.empty() || pos == 0 || pos == static_cast<long>(y.size()))
    throw AlgorithmError("", backend, "training needs pairs of both kinds (same object and different objects)");
}

/// Platt scaling: P = 1 / (1 + exp(-(a raw + b))), fitted by Newton's method on the training
/// outputs. Turns a margin (SVM, boosting sum, linear score) into a probability and fixes its sign.
struct Platt {
  double a = 1, b = 0;
  void fit(const std::vector<double>& raw, const std::vector<int>& y) {
    // Targets as Platt (1999) recommends, so a separable set does not drive a to infinity.
    const double np = double(std::count(y.begin(), y.end(), 1)), nn = double(y.size()) - np;
    const double tp = (np + 1) / (np + 2), tn = 1 / (nn + 2);
    a = 0;
    b = std::log((tn * nn + tp * np) / std::max(1.0, nn + np - (tn * nn + tp * np)));
    for (int it = 0; it < 100; ++it) {
      double g0 = 0, g1 = 0, h00 = 1e-9, h01 = 0, h11 = 1e-9;
      for (std::size_t i = 0; i < raw.size(); ++i) {
        const double t = y[i] ? tp : tn;
        const double p = 1 / (1 + std::exp(-(a * raw[i] + b)));
        const double d = p - t, w = p * (1 - p);
        g0 += d * raw[i];
        g1 += d;
        h00 += w * raw[i] * raw[i];
        h01 += w * raw[i];
        h11 += w;
      }
      const double det = h00 * h11 - h01 * h01;
      if (std::abs(det) < 1e-18) break;
      const double da = (h11 * g0 - h01 * g1) / det, db = (h00 * g1 - h01 * g0) / det;
      a -= da;
      b -= db;
      if (std::abs(da) + std::abs(db) < 1e-10) break;
    }
  }
  double operator()(double raw) const { return 1 / (1 + std::exp(-(a * raw + b))); }
};

/// Common part of the OpenCV ml backends: text serialisation through cv::FileStorage (in
/// memory, no timestamps, so the same model gives the same bytes) plus the Platt parameters.
template <typename Model>
class OpenCvClassifier : public PairClassifier {
 public:
  std::string serialize() const override {
    if (!model_) throw AlgorithmError("", name(), "classifier is not trained");
    const std::string text = ml::writeModel(*model_);
    std::string out(16, '\0');
    std::memcpy(&out[0], &platt_.a, 8);
    std::memcpy(&out[8], &platt_.b, 8);
    return out + text;
  }
  void deserialize(const std::string& bytes, const std::string& source) override {
    if (bytes.size() < 17) throw FormatError(source, "classifier", "the " + name() + " classifier bytes are truncated");
    std::memcpy(&platt_.a, bytes.data(), 8);
    std::memcpy(&platt_.b, bytes.data() + 8, 8);
    model_ = ml::readModel<Model>(bytes.substr(16), source, "classifier", name() + " classifier");
  }

 protected:
  /// Raw outputs (margins) of the model for every row.
  std::vector<double> raw(const FeatureMatrix& x) const {
    if (!model_) throw AlgorithmError("", name(), "classifier is not trained");
    std::vector<double> out(x.rows);
    if (x.rows == 0) return out;
    cv::Mat res;
    model_->predict(ml::asMat(x), res, cv::ml::StatModel::RAW_OUTPUT);
    res.convertTo(res, CV_64F);
    for (int r = 0; r < x.rows; ++r) out[r] = res.at<double>(r, 0);
    return out;
  }
  void calibrate(const FeatureMatrix& x, const std::vector<int>& y) { platt_.fit(raw(x), y); }
  std::vector<double> calibrated(const FeatureMatrix& x) const {
    auto r = raw(x);
    for (double& v : r) v = platt_(v);
    return r;
  }
  static cv::Ptr<cv::ml::TrainData> data(const FeatureMatrix& x, const std::vector<int>& y, const std::vector<int>& order,
                                         bool regression) {
    return ml::trainData(x, y, order, regression);
  }
  cv::Ptr<Model> model_;
  Platt platt_;
};

/// Random forest (OpenCV RTrees) as a regression of the 0/1 label: the mean of the trees is the
/// fraction of "same" training pairs in the leaves, a probability without calibration.
class RTreesClassifier : public OpenCvClassifier<cv::ml::RTrees> {
 public:
  std::string name() const override { return "rtrees"; }
  void train(const FeatureMatrix& x, const std::vector<int>& y, std::uint64_t seed) override {
    requireTwoClasses(y, name());
    auto m = cv::ml::RTrees::create();
    m->setMaxDepth(14);
    m->setMinSampleCount(4);
    m->setRegressionAccuracy(0);
    m->setActiveVarCount(0);  // sqrt(features)
    m->setCalculateVarImportance(false);
    m->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, 80, 0));
    m->train(data(x, y, ml::seededOrder(x.rows, seed, 0), true));
    model_ = m;
    platt_ = Platt{};
  }
  std::vector<double> probabilities(const FeatureMatrix& x) const override {
    if (!model_) throw AlgorithmError("", name(), "classifier is not trained");
    std::vector<double> out(x.rows);
    if (x.rows == 0) return out;
    cv::Mat res;
    model_->predict(ml::asMat(x), res);
    for (int r = 0; r < x.rows; ++r) out[r] = std::clamp(double(res.at<float>(r, 0)), 0.0, 1.0);
    return out;
  }
};

/// Gentle AdaBoost of depth-3 trees (OpenCV Boost); the weighted vote, Platt-calibrated.
class BoostClassifier : public OpenCvClassifier<cv::ml::Boost> {
 public:
  std::string name() const override { return "boost"; }
  void train(const FeatureMatrix& x, const std::vector<int>& y, std::uint64_t seed) override {
    requireTwoClasses(y, name());
    auto m = cv::ml::Boost::create();
    m->setBoostType(cv::ml::Boost::GENTLE);
    m->setWeakCount(150);
    m->setMaxDepth(3);
    m->setWeightTrimRate(0);
    m->setUseSurrogates(false);
    m->train(data(x, y, ml::seededOrder(x.rows, seed, 0), false));
    model_ = m;
    calibrate(x, y);
  }
  std::vector<double> probabilities(const FeatureMatrix& x) const override { return calibrated(x); }
};

/// RBF support vector machine (OpenCV SVM, C = 2, gamma = 1 / features) on a seeded subset of at
/// most 6000 pairs (training is quadratic); the decision value, Platt-calibrated.
class SvmClassifier : public OpenCvClassifier<cv::ml::SVM> {
 public:
  std::string name() const override { return "svm"; }
  void train(const FeatureMatrix& x, const std::vector<int>& y, std::uint64_t seed) override {
    requireTwoClasses(y, name());
    auto m = cv::ml::SVM::create();
    m->setType(cv::ml::SVM::C_SVC);
    m->setKernel(cv::ml::SVM::RBF);
    m->setC(2);
    m->setGamma(1.0 / std::max(1, x.cols));
    m->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER | cv::TermCriteria::EPS, 20000, 1e-4));
    m->train(data(x, y, ml::seededOrder(x.rows, seed, 6000), false));
    model_ = m;
    calibrate(x, y);
  }
  std::vector<double> probabilities(const FeatureMatrix& x) const override { return calibrated(x); }
};

/// Logistic regression (OpenCV LogisticRegression, batch gradient descent, L2); the linear score
/// from its learnt weights, Platt-calibrated (which also fixes OpenCV's label order).
class LogRegClassifier : public OpenCvClassifier<cv::ml::LogisticRegression> {
 public:
  std::string name() const override { return "logreg"; }
  void train(const FeatureMatrix& x, const std::vector<int>& y, std::uint64_t seed) override {
    requireTwoClasses(y, name());
    auto m = cv::ml::LogisticRegression::create();
    m->setLearningRate(0.1);
    m->setIterations(2000);
    m->setRegularization(cv::ml::LogisticRegression::REG_L2);
    m->setTrainMethod(cv::ml::LogisticRegression::BATCH);
    const auto order = ml::seededOrder(x.rows, seed, 0);
    auto d = data(x, y, order, true);  // LogisticRegression wants float labels
    m->train(d);
    model_ = m;
    calibrate(x, y);
  }
  std::vector<double> probabilities(const FeatureMatrix& x) const override { return calibrated(x); }
};

/// Gradient-boosted trees (XGBoost C API, binary:logistic, hist, one thread so every run gives
/// the same trees).
class XgbClassifier : public PairClassifier {
 public:
  std::string name() const override { return "xgboost"; }
  void train(const FeatureMatrix& x, const std::vector<int>& y, std::uint64_t seed) override {
    requireTwoClasses(y, name());
    booster_.train(x, std::vector<float>(y.begin(), y.end()),
                   {{"objective", "binary:logistic"}, {"tree_method", "hist"}, {"nthread", "1"}, {"max_depth", "6"},
                    {"eta", "0.1"}, {"subsample", "0.8"}, {"colsample_bytree", "0.8"}, {"min_child_weight", "2"},
                    {"verbosity", "0"}, {"seed", std::to_string(seed % 2147483647ull)}},
                   200);
  }
  std::vector<double> probabilities(const FeatureMatrix& x) const override {
    if (!booster_.trained()) throw AlgorithmError("", name(), "classifier is not trained");
    std::vector<double> out(x.rows);
    const std::vector<float> res = booster_.predict(x);
    for (int r = 0; r < x.rows && r < static_cast<int>(res.size()); ++r) out[r] = res[r];
    return out;
  }
  std::string serialize() const override {
    if (!booster_.trained()) throw AlgorithmError("", name(), "classifier is not trained");
    return booster_.save();
  }
  void deserialize(const std::string& bytes, const std::string& source) override {
    booster_.load(bytes, source, "classifier", "xgboost classifier");
  }

 private:
  ml::Booster booster_;
};

}  // namespace

std::vector<std::string> classifierBackends() { return {"xgboost", "rtrees", "boost", "svm", "logreg"}; }

std::unique_ptr<PairClassifier> makeClassifier(const std::string& backend) {
  if (backend == "rtrees") return std::make_unique<RTreesClassifier>();
  if (backend == "boost") return std::make_unique<BoostClassifier>();
  if (backend == "svm") return std::make_unique<SvmClassifier>();
  if (backend == "logreg") return std::make_unique<LogRegClassifier>();
  if (backend == "xgboost") return std::make_unique<XgbClassifier>();
  std::string known;
  for (const auto& b : classifierBackends()) known += (known.empty() ? "" : ", ") + b;
  throw AlgorithmError("", backend, "unknown grouping classifier backend; known: " + known);
}

}  // namespace rasor::grouping
