#pragma once
/// Exchangeable classifiers for automatic algorithm selection: one interface, several kinds,
/// chosen by name and stored as JSON, so a selector file says which classifier it holds and a new
/// kind plugs in with one line in makeClassifier(). Features are standardised (zero mean, unit
/// variance over the training set) inside the classifier, so callers pass raw SceneFeatures.
///
/// Two families behind the one interface: hand-written ones that learn from every candidate's
/// score (knn, centroid, single), and established learners from OpenCV's ml module and XGBoost
/// (core/ml, shared with the grouping model) that learn each scene's best candidate as a class.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace rasor {

class SceneClassifier {
 public:
  virtual ~SceneClassifier() = default;
  /// Name used in files and on the command line (classifierKinds()).
  virtual std::string kind() const = 0;
  /// Learns from feature rows `x` (equal length) and, per row, the score of every candidate
  /// (`scores[i][c]`, equal length; NaN and negative values count as 0). Absolute scores, not
  /// row percentages: the selector is judged by the mean score of its choices, and a set that is
  /// at 99 % on most scenes but fails badly on a few would win on percentages and lose on
  /// means. Throws ParameterError for empty or ragged input.
  virtual void train(const std::vector<std::vector<double>>& x, const std::vector<std::vector<double>>& scores) = 0;
  /// Candidate for one feature vector (length as in training).
  virtual int predict(const std::vector<double>& x) const = 0;
  /// Number of candidates it was trained for.
  virtual int candidates() const = 0;
  virtual nlohmann::json toJson() const = 0;
  /// Restores a trained classifier; FormatError naming `source` when `j` is not one.
  virtual void fromJson(const nlohmann::json& j, const std::string& source) = 0;
};

/// Known kinds, in listing order.
std::vector<std::string> classifierKinds();
/// A fresh classifier of `kind`; ParameterError listing the kinds for an unknown one.
///  - "knn": the k nearest training scenes' scores, averaged with weights 1 / distance;
///    the candidate with the best average wins. Learns "which set does well on scenes like
///    this" rather than the noisy single winner of each scene.
///  - "centroid": the nearest centroid of the scenes each candidate won.
///  - "single": ignores the scene, always the candidate with the best mean score (the
///    baseline every selector must beat: one fixed algorithm and set).
/// Library classifiers, trained on each scene's best candidate as its class (scenes no candidate
/// wins are left out; with fewer than two classes they always answer the one class):
///  - "opencv-knn": cv::ml::KNearest, majority vote of the k nearest scenes (k = `k`);
///  - "svm": cv::ml::SVM, C-SVC with an RBF kernel (C = 10, gamma = 1 / features), one-vs-one;
///  - "rtrees": cv::ml::RTrees, 100 trees of depth <= 8, sqrt(features) per split;
///  - "boost": cv::ml::Boost (binary only in OpenCV), one gentle-AdaBoost model of 100 depth-2
///    trees per class against the rest; the class with the largest vote wins;
///  - "xgboost": XGBoost multi:softprob, 50 rounds of depth-3 trees, one thread.
/// `seed` reaches every random choice of the libraries (row order, OpenCV's generator, XGBoost's
/// seed): the same data and seed give the same model bytes.
std::unique_ptr<SceneClassifier> makeClassifier(const std::string& kind, int k = 3, std::uint64_t seed = 1);

}  // namespace rasor
