#include "core/selection/classifier.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/common/error.h"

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

}  // namespace

std::vector<std::string> classifierKinds() { return {"knn", "centroid", "single"}; }

std::unique_ptr<SceneClassifier> makeClassifier(const std::string& kind, int k) {
  if (kind == "knn") return std::make_unique<KnnClassifier>(k);
  if (kind == "centroid") return std::make_unique<CentroidClassifier>();
  if (kind == "single") return std::make_unique<SingleClassifier>();
  throw ParameterError("classifier", kind, "unknown classifier (known: knn, centroid, single)");
}

}  // namespace rasor
