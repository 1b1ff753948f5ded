#pragma once
/// Glue shared by every classifier built on OpenCV's ml module (the grouping model's pair
/// classifiers and the selector's scene classifiers): matrix conversion, seeding and the model
/// text format. Includes OpenCV: only units compiled with OPENCV_INCLUDE_DIR may include it
/// (core/CMakeLists.txt lists them).
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/error.h"
#include "core/ml/matrix.h"

namespace rasor::ml {

/// A CV_32F view of `x` (no copy; valid while `x` lives).
cv::Mat asMat(const FeatureMatrix& x);

/// Training rows in a seeded order. OpenCV's learners draw from the calling thread's
/// cv::theRNG() and otherwise from fixed internal generators, so this resets theRNG to `seed`
/// and the row order is how the seed reaches the rest. `keep` > 0 keeps only the first `keep`.
std::vector<int> seededOrder(int n, std::uint64_t seed, int keep = 0);

/// OpenCV training data of the rows `order` of `x` with labels `y`: float responses for
/// regression (`regression`), integer class labels otherwise.
cv::Ptr<cv::ml::TrainData> trainData(const FeatureMatrix& x, const std::vector<int>& y, const std::vector<int>& order,
                                     bool regression);

/// The model as cv::FileStorage YAML text (in memory, no timestamps: the same model gives the
/// same bytes), under the node "model".
std::string writeModel(const cv::ml::StatModel& model);

/// Restores a model written by writeModel. FormatError(source, key, "invalid <what>...") when the
/// text is not such a model or it is untrained; never lets a cv::Exception through.
template <typename Model>
cv::Ptr<Model> readModel(const std::string& text, const std::string& source, const std::string& key, const std::string& what) {
  try {
    cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    if (!fs.isOpened() || fs["model"].empty()) throw FormatError(source, key, "invalid " + what + ": no model node");
    auto m = Model::create();
    m->read(fs["model"]);
    if (!m->isTrained()) throw FormatError(source, key, "the " + what + " is not trained");
    return m;
  } catch (const cv::Exception& e) {
    throw FormatError(source, key, "invalid " + what + ": " + e.msg.substr(0, e.msg.find('\n')));
  }
}

}  // namespace rasor::ml
