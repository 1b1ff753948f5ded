#include "core/grouping/segmenter.h"

#include "core/grouping/grouping.h"

namespace rasor {

const ParameterSchema& GroupingSegmenter::schema() const { return grouping::groupingSchema(); }

Segmentation GroupingSegmenter::segment(const Scan& scan, const ParameterSet& params, ProgressSink* progress) const {
  return grouping::segment(scan, params, grouping::defaultModel(), progress);
}

namespace {
const SegmenterRegistration registration(10, [] { return std::unique_ptr<Segmenter>(std::make_unique<GroupingSegmenter>()); });
}  // namespace

}  // namespace rasor

/// Keeps this object (and so the registration) in every link of rasor_grouping (core/CMakeLists.txt).
extern "C" void rasor_link_grouping_segmenter() {}
