#include "core/selection/classifier.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "core/common/base64.h"
#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/ml/opencv_ml.h"
#include "core/ml/xgboost.h"

namespace rasor {

namespace {

/// Per-feature mean and standard deviation of the training rows (sigma 1 for constant features).
struct Standardizer {
  std::vector<double> mean, sigma;

  void fit(const std::vector<std::vector<double>>& x) {
    const std::size_t d = x.front().size();
    mean.assign(d, 0.0);
    sigma.assign(d, 0.0);
    for (const auto& r : x)
      for (std::size_t j = 0; j < d; ++j) mean[j] += r[j];
    for (auto& m : mean) m /= double(x.size());
    for (const auto& r : x)
      for (std::size_t j = 0; j < d; ++j) sigma[j] += (r[j] - mean[j]) * (r[j] - mean[j]);
    for (auto& s : sigma) s = std::sqrt(s / double(x.size()));
    for (auto& s : sigma)
      if (!(s > 1e-12)) s = 1.0;
  }
  std::vector<double> apply(const std::vector<double>& r) const {
    std::vector<double> out(r.size());
    for (std::size_t j = 0; j < r.size() && j < mean.size(); ++j) out[j] = (r[j] - mean[j]) / sigma[j];
    return out;
  }
  nlohmann::json toJson() const { return {{"mean", mean}, {"sigma", sigma}}; }
  void fromJson(const nlohmann::json& j, const std::string& source) {
    mean = j.at("mean").get<std::vector<double>>();
    sigma = j.at("sigma").get<std::vector<double>>();
    if (mean.empty() || sigma.size() != mean.size())
      throw FormatError(source, "classifier.standardize", "mean has " + std::to_string(mean.size()) + " values and sigma " +
                                                              std::to_string(sigma.size()) + ": both need one per feature");
    for (std::size_t i = 0; i < mean.size(); ++i)
      if (!std::isfinite(mean[i]) || !std::isfinite(sigma[i]) || !(sigma[i] > 0))
        throw FormatError(source, "classifier.standardize", "feature " + std::to_string(i) + " needs a finite mean and a finite sigma > 0");
  }
};

double dist2(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t j = 0; j < a.size(); ++j) s += (a[j] - b[j]) * (a[j] - b[j]);
  return s;
}

/// Validates training input and returns the scores with NaN and negative values as 0.
std::vector<std::vector<double>> profiles(const std::vector<std::vector<double>>& x, const std::vector<std::vector<double>>& scores,
                                          const std::string& kind) {
  const std::string who = "classifier " + kind;
  if (x.empty() || x.size() != scores.size()) throw ParameterError(who, "training", "needs one score row per feature row, at least one");
  for (const auto& r : x)
    if (r.size() != x.front().size()) throw ParameterError(who, "training", "feature rows differ in length");
  if (scores.front().empty()) throw ParameterError(who, "training", "needs at least one candidate");
  std::vector<std::vector<double>> out;
  for (const auto& r : scores) {
    if (r.size() != scores.front().size()) throw ParameterError(who, "training", "score rows differ in length");
    std::vector<double> p(r.size(), 0.0);
    for (std::size_t c = 0; c < r.size(); ++c) p[c] = std::isfinite(r[c]) && r[c] > 0 ? r[c] : 0.0;
    out.push_back(std::move(p));
  }
  return out;
}

/// Index of the largest value (the lowest index among ties); -1 when all are <= 0.
int argmax(const std::vector<double>& v) {
  int b = -1;
  for (std::size_t c = 0; c < v.size(); ++c)
    if (v[c] > 0 && (b < 0 || v[c] > v[b] + 1e-12)) b = static_cast<int>(c);
  return b;
}

/// Column means of the scores; the argmax is the best single candidate.
int bestSingle(const std::vector<std::vector<double>>& prof) {
  std::vector<double> mean(prof.front().size(), 0.0);
  for (const auto& r : prof)
    for (std::size_t c = 0; c < r.size(); ++c) mean[c] += r[c];
  return std::max(0, argmax(mean));
}

void checkLength(const std::vector<double>& x, const Standardizer& s, const std::string& kind) {
  if (x.size() != s.mean.size())
    throw ParameterError("classifier " + kind, "features",
                         std::to_string(x.size()) + " features, trained on " + std::to_string(s.mean.size()));
}

/// Every row `rows[i]` has `n` finite values.
void checkRows(const std::vector<std::vector<double>>& rows, std::size_t n, const std::string& source, const std::string& key) {
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].size() != n)
      throw FormatError(source, key + "[" + std::to_string(i) + "]", "has " + std::to_string(rows[i].size()) + " values, expected " + std::to_string(n));
    for (double v : rows[i])
      if (!std::isfinite(v)) throw FormatError(source, key + "[" + std::to_string(i) + "]", "holds a value that is not finite");
  }
}

/// An integer member of `j` in [lo, hi]; FormatError naming the key otherwise (never a silent
/// narrowing of 1e20 or 2.5).
long long intIn(const nlohmann::json& j, const char* key, long long lo, long long hi, const std::string& source) {
  if (!j.contains(key) || !j[key].is_number_integer())
    throw FormatError(source, std::string("classifier.") + key, "must be an integer");
  const long long v = j[key].get<long long>();
  if (v < lo || v > hi)
    throw FormatError(source, std::string("classifier.") + key, std::to_string(v) + " is outside " + std::to_string(lo) + " to " + std::to_string(hi));
  return v;
}

template <typename F>
void parse(const std::string& source, const std::string& kind, F&& f) {
  try {
    f();
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(source, "classifier", "bad " + kind + " classifier: " + e.what());
  }
}

class KnnClassifier : public SceneClassifier {
 public:
  explicit KnnClassifier(int k) : k_(std::max(1, k)) {}
  std::string kind() const override { return "knn"; }
  void train(const std::vector<std::vector<double>>& x, const std::vector<std::vector<double>>& scores) override {
    profiles_ = profiles(x, scores, kind());
    std_.fit(x);
    rows_.clear();
    for (const auto& r : x) rows_.push_back(std_.apply(r));
    fallback_ = bestSingle(profiles_);
  }
  int predict(const std::vector<double>& x) const override {
    checkLength(x, std_, kind());
    const auto q = std_.apply(x);
    std::vector<std::pair<double, std::size_t>> d;
    for (std::size_t i = 0; i < rows_.size(); ++i) d.emplace_back(dist2(q, rows_[i]), i);
    std::sort(d.begin(), d.end());
    std::vector<double> mean(profiles_.front().size(), 0.0);
    for (std::size_t i = 0; i < d.size() && i < std::size_t(k_); ++i) {
      const double w = 1.0 / (std::sqrt(d[i].first) + 1e-6);
      for (std::size_t c = 0; c < mean.size(); ++c) mean[c] += w * profiles_[d[i].second][c];
    }
    const int b = argmax(mean);
    return b >= 0 ? b : fallback_;
  }
  int candidates() const override { return profiles_.empty() ? 0 : static_cast<int>(profiles_.front().size()); }
  nlohmann::json toJson() const override {
    return {{"kind", kind()}, {"k", k_}, {"standardize", std_.toJson()}, {"rows", rows_}, {"profiles", profiles_}, {"fallback", fallback_}};
  }
  void fromJson(const nlohmann::json& j, const std::string& source) override {
    parse(source, kind(), [&] {
      k_ = static_cast<int>(intIn(j, "k", 1, 100000, source));
      std_.fromJson(j.at("standardize"), source);
      rows_ = j.at("rows").get<std::vector<std::vector<double>>>();
      profiles_ = j.at("profiles").get<std::vector<std::vector<double>>>();
      fallback_ = static_cast<int>(intIn(j, "fallback", 0, 1000000, source));
    });
    if (rows_.empty() || rows_.size() != profiles_.size()) throw FormatError(source, "classifier", "knn classifier needs one profile per row");
    checkRows(rows_, std_.mean.size(), source, "classifier.rows");
    if (profiles_.front().empty()) throw FormatError(source, "classifier.profiles", "needs at least one candidate");
    checkRows(profiles_, profiles_.front().size(), source, "classifier.profiles");
    if (fallback_ < 0 || fallback_ >= candidates()) throw FormatError(source, "classifier", "knn fallback names no candidate");
  }

 private:
  int k_;
  Standardizer std_;
  std::vector<std::vector<double>> rows_, profiles_;
  int fallback_ = 0;
};

class CentroidClassifier : public SceneClassifier {
 public:
  std::string kind() const override { return "centroid"; }
  void train(const std::vector<std::vector<double>>& x, const std::vector<std::vector<double>>& scores) override {
    const auto prof = profiles(x, scores, kind());
    n_ = static_cast<int>(prof.front().size());
    std_.fit(x);
    std::map<int, std::pair<std::vector<double>, int>> sums;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const int l = argmax(prof[i]);
      if (l < 0) continue;  // nobody won this scene
      auto& s = sums[l];
      const auto r = std_.apply(x[i]);
      if (s.first.empty()) s.first.assign(r.size(), 0.0);
      for (std::size_t j = 0; j < r.size(); ++j) s.first[j] += r[j];
      ++s.second;
    }
    centroids_.clear();
    labels_.clear();
    for (auto& [l, s] : sums) {
      for (auto& v : s.first) v /= double(s.second);
      centroids_.push_back(s.first);
      labels_.push_back(l);
    }
    if (centroids_.empty()) {  // no winner anywhere: the best single candidate everywhere
      centroids_.push_back(std::vector<double>(x.front().size(), 0.0));
      labels_.push_back(bestSingle(prof));
    }
  }
  int predict(const std::vector<double>& x) const override {
    checkLength(x, std_, kind());
    const auto q = std_.apply(x);
    int best = labels_.front();
    double bd = INFINITY;
    for (std::size_t c = 0; c < centroids_.size(); ++c) {
      const double d = dist2(q, centroids_[c]);
      if (d < bd) bd = d, best = labels_[c];
    }
    return best;
  }
  int candidates() const override { return n_; }
  nlohmann::json toJson() const override {
    return {{"kind", kind()}, {"candidates", n_}, {"standardize", std_.toJson()}, {"centroids", centroids_}, {"labels", labels_}};
  }
  void fromJson(const nlohmann::json& j, const std::string& source) override {
    parse(source, kind(), [&] {
      n_ = static_cast<int>(intIn(j, "candidates", 1, 1000000, source));
      std_.fromJson(j.at("standardize"), source);
      centroids_ = j.at("centroids").get<std::vector<std::vector<double>>>();
      labels_ = j.at("labels").get<std::vector<int>>();
    });
    if (centroids_.empty() || centroids_.size() != labels_.size())
      throw FormatError(source, "classifier", "centroid classifier needs one label per centroid");
    checkRows(centroids_, std_.mean.size(), source, "classifier.centroids");
    for (int l : labels_)
      if (l < 0 || l >= n_) throw FormatError(source, "classifier", "a centroid label names no candidate");
  }

 private:
  int n_ = 0;
  Standardizer std_;
  std::vector<std::vector<double>> centroids_;
  std::vector<int> labels_;
};

class SingleClassifier : public SceneClassifier {
 public:
  std::string kind() const override { return "single"; }
  void train(const std::vector<std::vector<double>>& x, const std::vector<std::vector<double>>& scores) override {
    const auto prof = profiles(x, scores, kind());
    n_ = static_cast<int>(prof.front().size());
    features_ = x.front().size();
    choice_ = bestSingle(prof);
  }
  int predict(const std::vector<double>& x) const override {
    if (x.size() != features_)
      throw ParameterError("classifier single", "features", std::to_string(x.size()) + " features, trained on " + std::to_string(features_));
    return choice_;
  }
  int candidates() const override { return n_; }
  nlohmann::json toJson() const override { return {{"kind", kind()}, {"candidates", n_}, {"features", features_}, {"choice", choice_}}; }
  void fromJson(const nlohmann::json& j, const std::string& source) override {
    parse(source, kind(), [&] {
      n_ = static_cast<int>(intIn(j, "candidates", 1, 1000000, source));
      features_ = static_cast<std::size_t>(intIn(j, "features", 1, 1000000, source));
      choice_ = static_cast<int>(intIn(j, "choice", 0, 1000000, source));
    });
    if (choice_ < 0 || choice_ >= n_) throw FormatError(source, "classifier", "the single choice names no candidate");
  }

 private:
  int n_ = 0, choice_ = 0;
  std::size_t features_ = 0;
};

/// Classifiers from libraries (OpenCV ml, XGBoost). Each training scene is labelled with its best
/// candidate (scenes no candidate wins are left out) and the library learns that label from the
/// standardised description. The labels that occur are the classes; fewer than two classes leave
/// nothing to learn and the classifier always answers the one class (or the best single
/// candidate). The trained model is stored as base64 of the library's own bytes with their FNV-1a
/// checksum: XGBoost 1.7's model reader reads past the end of a truncated buffer, so damaged bytes
/// must be caught before they reach a library.
class LibraryClassifier : public SceneClassifier {
 public:
  LibraryClassifier(std::string kind, int k, std::uint64_t seed) : kind_(std::move(kind)), k_(std::max(1, k)), seed_(seed) {}
  std::string kind() const override { return kind_; }

  void train(const std::vector<std::vector<double>>& x, const std::vector<std::vector<double>>& scores) override {
    const auto prof = profiles(x, scores, kind_);
    n_ = static_cast<int>(prof.front().size());
    std_.fit(x);
    fallback_ = bestSingle(prof);
    std::vector<int> winner(x.size());
    std::map<int, int> class_of;
    for (std::size_t i = 0; i < x.size(); ++i)
      if ((winner[i] = argmax(prof[i])) >= 0) class_of[winner[i]] = 0;
    classes_.clear();
    for (auto& [label, c] : class_of) {
      c = static_cast<int>(classes_.size());
      classes_.push_back(label);
    }
    models_.clear();
    cv_.clear();
    xgb_.reset();
    if (classes_.size() < 2) return;
    ml::FeatureMatrix m;
    m.cols = static_cast<int>(std_.mean.size());
    std::vector<int> y;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (winner[i] < 0) continue;
      for (double v : std_.apply(x[i])) m.data.push_back(static_cast<float>(v));
      y.push_back(class_of.at(winner[i]));
      ++m.rows;
    }
    fit(m, y);
  }

  int predict(const std::vector<double>& x) const override {
    checkLength(x, std_, kind_);
    if (classes_.size() < 2) return classes_.empty() ? fallback_ : classes_.front();
    const int c = predictClass(row(std_.apply(x)));
    if (c < 0 || c >= static_cast<int>(classes_.size()))
      throw AlgorithmError("", "classifier " + kind_, "the model predicts class " + std::to_string(c) + " of " + std::to_string(classes_.size()));
    return classes_[c];
  }
  int candidates() const override { return n_; }

  nlohmann::json toJson() const override {
    nlohmann::json models = nlohmann::json::array(), sums = nlohmann::json::array();
    for (const auto& b : models_) {
      models.push_back(base64Encode(b));
      sums.push_back(checksum(b));
    }
    nlohmann::json j = {{"kind", kind_},        {"candidates", n_},       {"seed", seed_},   {"standardize", std_.toJson()},
                        {"classes", classes_}, {"fallback", fallback_}, {"models", models}, {"checksums", sums}};
    if (kind_ == "opencv-knn") j["k"] = k_;
    return j;
  }

  void fromJson(const nlohmann::json& j, const std::string& source) override {
    std::vector<std::string> encoded, sums;
    parse(source, kind_, [&] {
      n_ = static_cast<int>(intIn(j, "candidates", 1, 1000000, source));
      if (kind_ == "opencv-knn") k_ = static_cast<int>(intIn(j, "k", 1, 100000, source));
      if (!j.contains("seed") || !j["seed"].is_number_unsigned()) throw FormatError(source, "classifier.seed", "must be an unsigned integer");
      seed_ = j["seed"].get<std::uint64_t>();
      std_.fromJson(j.at("standardize"), source);
      classes_ = j.at("classes").get<std::vector<int>>();
      fallback_ = static_cast<int>(intIn(j, "fallback", 0, n_ - 1, source));
      encoded = j.at("models").get<std::vector<std::string>>();
      sums = j.at("checksums").get<std::vector<std::string>>();
    });
    for (std::size_t i = 0; i < classes_.size(); ++i)
      if (classes_[i] < 0 || classes_[i] >= n_ || (i && classes_[i] <= classes_[i - 1]))
        throw FormatError(source, "classifier.classes", "must be increasing candidate indices below " + std::to_string(n_));
    const std::size_t want = classes_.size() < 2 ? 0 : kind_ == "boost" ? classes_.size() : 1;
    if (encoded.size() != want)
      throw FormatError(source, "classifier.models", "holds " + std::to_string(encoded.size()) + " models; the " + kind_ + " classifier of " +
                                                         std::to_string(classes_.size()) + " classes needs " + std::to_string(want));
    if (sums.size() != encoded.size())
      throw FormatError(source, "classifier.checksums", "needs one checksum per model (" + std::to_string(encoded.size()) + ")");
    models_.clear();
    cv_.clear();
    xgb_.reset();
    const int features = static_cast<int>(std_.mean.size());
    for (std::size_t i = 0; i < encoded.size(); ++i) {
      const std::string key = "classifier.models[" + std::to_string(i) + "]";
      auto bytes = base64Decode(encoded[i]);
      if (!bytes) throw FormatError(source, key, "is not base64");
      if (checksum(*bytes) != sums[i]) throw FormatError(source, key, "is damaged or truncated (FNV-1a checksum mismatch)");
      load(*bytes, source, key, features);
      models_.push_back(std::move(*bytes));
    }
    // A trial prediction: the model must run on this many features and name one of the classes.
    if (want) {
      int c = -1;
      try {
        c = predictClass(row(std::vector<double>(features, 0.0)));
      } catch (const Error& e) {
        throw FormatError(source, "classifier.models", "the " + kind_ + " model does not run: " + e.problem());
      }
      if (c < 0 || c >= static_cast<int>(classes_.size()))
        throw FormatError(source, "classifier.models", "the " + kind_ + " model predicts class " + std::to_string(c) + " of " +
                                                           std::to_string(classes_.size()));
    }
  }

 private:
  static std::string checksum(const std::string& bytes) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a(bytes.data(), bytes.size())));
    return buf;
  }

  static ml::FeatureMatrix row(const std::vector<double>& v) {
    ml::FeatureMatrix m;
    m.rows = 1;
    m.cols = static_cast<int>(v.size());
    for (double d : v) m.data.push_back(static_cast<float>(d));
    return m;
  }

  void fit(const ml::FeatureMatrix& m, const std::vector<int>& y) {
    const int nc = static_cast<int>(classes_.size());
    if (kind_ == "xgboost") {
      xgb_ = std::make_shared<ml::Booster>();
      xgb_->train(m, std::vector<float>(y.begin(), y.end()),
                  {{"objective", "multi:softprob"}, {"num_class", std::to_string(nc)}, {"tree_method", "exact"},
                   {"nthread", "1"}, {"max_depth", "3"}, {"eta", "0.3"}, {"min_child_weight", "1"},
                   {"verbosity", "0"}, {"seed", std::to_string(seed_ % 2147483647ull)}},
                  50);
      models_ = {xgb_->save()};
      return;
    }
    const auto order = ml::seededOrder(m.rows, seed_);
    if (kind_ == "boost") {  // binary only in OpenCV: one model per class against the rest
      for (int c = 0; c < nc; ++c) {
        std::vector<int> yc(y.size());
        for (std::size_t i = 0; i < y.size(); ++i) yc[i] = y[i] == c ? 1 : 0;
        ml::seededOrder(0, seed_ + static_cast<std::uint64_t>(c));  // each model its own generator state
        auto b = cv::ml::Boost::create();
        b->setBoostType(cv::ml::Boost::GENTLE);
        b->setWeakCount(100);
        b->setMaxDepth(2);
        b->setMinSampleCount(2);
        b->setWeightTrimRate(0);
        b->setUseSurrogates(false);
        b->train(ml::trainData(m, yc, order, false));
        cv_.push_back(b);
      }
    } else {
      cv::Ptr<cv::ml::StatModel> model;
      if (kind_ == "opencv-knn") {
        auto knn = cv::ml::KNearest::create();
        knn->setIsClassifier(true);
        knn->setAlgorithmType(cv::ml::KNearest::BRUTE_FORCE);
        knn->setDefaultK(std::min(k_, m.rows));
        model = knn;
      } else if (kind_ == "svm") {
        auto svm = cv::ml::SVM::create();
        svm->setType(cv::ml::SVM::C_SVC);
        svm->setKernel(cv::ml::SVM::RBF);
        svm->setC(10);
        svm->setGamma(1.0 / std::max(1, m.cols));
        svm->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER | cv::TermCriteria::EPS, 20000, 1e-6));
        model = svm;
      } else {  // rtrees
        auto rt = cv::ml::RTrees::create();
        rt->setMaxDepth(8);
        rt->setMinSampleCount(2);
        rt->setActiveVarCount(0);  // sqrt(features)
        rt->setCalculateVarImportance(false);
        rt->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, 100, 0));
        model = rt;
      }
      model->train(ml::trainData(m, y, order, false));
      cv_.push_back(model);
    }
    for (const auto& c : cv_) models_.push_back(ml::writeModel(*c));
  }

  template <typename Model>
  void loadCv(const std::string& bytes, const std::string& source, const std::string& key, int features) {
    auto m = ml::readModel<Model>(bytes, source, key, kind_ + " model");
    if (m->getVarCount() != features)
      throw FormatError(source, key, "the " + kind_ + " model takes " + std::to_string(m->getVarCount()) + " features, the standardisation " +
                                         std::to_string(features));
    cv_.push_back(m);
  }

  void load(const std::string& bytes, const std::string& source, const std::string& key, int features) {
    if (kind_ == "xgboost") {
      auto b = std::make_shared<ml::Booster>();
      b->load(bytes, source, key, "xgboost model");
      if (b->features() != features)
        throw FormatError(source, key, "the xgboost model takes " + std::to_string(b->features()) + " features, the standardisation " +
                                           std::to_string(features));
      xgb_ = b;
    } else if (kind_ == "opencv-knn") {
      loadCv<cv::ml::KNearest>(bytes, source, key, features);
    } else if (kind_ == "svm") {
      loadCv<cv::ml::SVM>(bytes, source, key, features);
    } else if (kind_ == "rtrees") {
      loadCv<cv::ml::RTrees>(bytes, source, key, features);
    } else {
      loadCv<cv::ml::Boost>(bytes, source, key, features);
    }
  }

  /// Class index (into classes_) for one standardised row.
  int predictClass(const ml::FeatureMatrix& q) const {
    const int nc = static_cast<int>(classes_.size());
    try {
      if (kind_ == "xgboost") {
        if (!xgb_) throw AlgorithmError("", "classifier " + kind_, "not trained");
        const std::vector<float> p = xgb_->predict(q);
        if (static_cast<int>(p.size()) != nc)
          throw AlgorithmError("", "classifier " + kind_, "the model gives " + std::to_string(p.size()) + " class probabilities, expected " +
                                                              std::to_string(nc));
        return static_cast<int>(std::max_element(p.begin(), p.end()) - p.begin());
      }
      if (cv_.empty()) throw AlgorithmError("", "classifier " + kind_, "not trained");
      if (kind_ == "boost") {
        int best = -1;
        float best_raw = -INFINITY;
        for (std::size_t c = 0; c < cv_.size(); ++c) {
          const float raw = cv_[c]->predict(ml::asMat(q), cv::noArray(), cv::ml::StatModel::RAW_OUTPUT);
          if (best < 0 || raw > best_raw) best = static_cast<int>(c), best_raw = raw;
        }
        return best;
      }
      const float label = cv_.front()->predict(ml::asMat(q));
      return std::isfinite(label) ? static_cast<int>(std::lround(label)) : -1;
    } catch (const cv::Exception& e) {
      throw AlgorithmError("", "classifier " + kind_, "OpenCV: " + e.msg);
    }
  }

  std::string kind_;
  int k_;
  std::uint64_t seed_;
  int n_ = 0, fallback_ = 0;
  Standardizer std_;
  std::vector<int> classes_;            ///< candidate of each class
  std::vector<std::string> models_;     ///< the library's bytes (one per class for boost)
  std::vector<cv::Ptr<cv::ml::StatModel>> cv_;
  std::shared_ptr<ml::Booster> xgb_;
};

}  // namespace

std::vector<std::string> classifierKinds() { return {"knn", "centroid", "single", "opencv-knn", "svm", "rtrees", "boost", "xgboost"}; }

std::unique_ptr<SceneClassifier> makeClassifier(const std::string& kind, int k, std::uint64_t seed) {
  if (kind == "knn") return std::make_unique<KnnClassifier>(k);
  if (kind == "centroid") return std::make_unique<CentroidClassifier>();
  if (kind == "single") return std::make_unique<SingleClassifier>();
  for (const char* lib : {"opencv-knn", "svm", "rtrees", "boost", "xgboost"})
    if (kind == lib) return std::make_unique<LibraryClassifier>(kind, k, seed);
  std::string known;
  for (const auto& n : classifierKinds()) known += (known.empty() ? "" : ", ") + n;
  throw ParameterError("classifier", kind, "unknown classifier (known: " + known + ")");
}

}  // namespace rasor
