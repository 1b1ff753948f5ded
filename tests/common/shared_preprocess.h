#pragma once
/// A PreprocessCache that hands every run the first run's preprocessing, as a sweep does for all
/// parameter sets of one scan (tests use it with sets that agree on the preprocessing).
#include <memory>

#include "core/preprocess/preprocess.h"

namespace rasor::test {

struct SharedPreprocessing : PreprocessCache {
  std::shared_ptr<const Preprocessed> pre;
  std::shared_ptr<const Preprocessed> lookup(const Cloud& input, const PreprocessParams& params) override {
    if (!pre) pre = std::make_shared<const Preprocessed>(preprocessUncached(input, params));
    return pre;
  }
};

}  // namespace rasor::test
