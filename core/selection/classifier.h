#pragma once
/// Exchangeable classifiers for automatic algorithm selection: one interface, several kinds,
/// chosen by name and stored as JSON, so a selector file says which classifier it holds and a new
/// kind plugs in with one line in makeClassifier(). Features are standardised (zero mean, unit
/// variance over the training set) inside the classifier, so callers pass raw SceneFeatures.
///
/// Why hand-written and not OpenCV's ml module: the training sets are a few dozen scenes with a
/// dozen features, where k-nearest neighbours and nearest centroids are a few lines each and
/// deterministic; OpenCV would add a large dependency for no measurable gain at this size.
#include <nlohmann/json.hpp>

#include <memory>
#include <string>
#include <vector>

namespace rasor {

class SceneClassifier {
 public:
  virtual ~SceneClassifier() = default;
  /// Name used in files and on the command line ("knn", "centroid", "single").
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
std::unique_ptr<SceneClassifier> makeClassifier(const std::string& kind, int k = 3);

}  // namespace rasor
