#pragma once
/// A PreprocessCache that hands every run the first run's preprocessing, as a sweep does for all
/// parameter sets of one scan (tests use it with sets that agree on the preprocessing).
#include <memory>
#include <string>
#include <vector>

#include "core/preprocess/preprocess.h"
#include "core/segmentation/segmenter.h"

namespace rasor::test {

struct SharedPreprocessing : PreprocessCache {
  std::shared_ptr<const Preprocessed> pre;
  std::shared_ptr<const Preprocessed> lookup(const Cloud& input, const PreprocessParams& params) override {
    if (!pre) pre = std::make_shared<const Preprocessed>(preprocessUncached(input, params));
    return pre;
  }
};

/// Segments `scan` with every set twice, fresh and through `shared`; "" when every pair agrees
/// (labels, segment labels, segment count), else the index of the first set that differs.
inline std::string firstDifference(const Segmenter& seg, const Scan& scan, const std::vector<ParameterSet>& sets,
                                   SharedPreprocessing& shared) {
  for (std::size_t i = 0; i < sets.size(); ++i) {
    const Segmentation fresh = seg.segment(scan, sets[i], nullptr);
    Segmentation cached;
    {
      ScopedPreprocessCache use(&shared);
      cached = seg.segment(scan, sets[i], nullptr);
    }
    if (fresh.labels != cached.labels || fresh.segment_labels != cached.segment_labels || fresh.segments.size() != cached.segments.size())
      return "set " + std::to_string(i) + " differs with shared preprocessing";
  }
  return "";
}

}  // namespace rasor::test
