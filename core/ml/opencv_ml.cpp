#include "core/ml/opencv_ml.h"

#include <cstring>
#include <numeric>
#include <random>

namespace rasor::ml {

cv::Mat asMat(const FeatureMatrix& x) { return cv::Mat(x.rows, x.cols, CV_32F, const_cast<float*>(x.data.data())); }

std::vector<int> seededOrder(int n, std::uint64_t seed, int keep) {
  // A second training in the same process must give the same model.
  cv::theRNG().state = seed ? seed : 1;
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(seed);
  for (int i = n - 1; i > 0; --i) std::swap(order[i], order[std::uniform_int_distribution<int>(0, i)(rng)]);
  if (keep > 0 && keep < n) order.resize(keep);
  return order;
}

cv::Ptr<cv::ml::TrainData> trainData(const FeatureMatrix& x, const std::vector<int>& y, const std::vector<int>& order,
                                     bool regression) {
  cv::Mat samples(static_cast<int>(order.size()), x.cols, CV_32F);
  cv::Mat responses(static_cast<int>(order.size()), 1, regression ? CV_32F : CV_32S);
  for (std::size_t k = 0; k < order.size(); ++k) {
    std::memcpy(samples.ptr<float>(static_cast<int>(k)), x.row(order[k]), sizeof(float) * x.cols);
    if (regression)
      responses.at<float>(static_cast<int>(k), 0) = static_cast<float>(y[order[k]]);
    else
      responses.at<int>(static_cast<int>(k), 0) = y[order[k]];
  }
  return cv::ml::TrainData::create(samples, cv::ml::ROW_SAMPLE, responses);
}

std::string writeModel(const cv::ml::StatModel& model) {
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "model" << "{";
  model.write(fs);
  fs << "}";
  return fs.releaseAndGetString();
}

}  // namespace rasor::ml
