#include "core/segmentation/grouping.h"

#include "core/grouping/grouping.h"

namespace rasor {

const ParameterSchema& GroupingSegmenter::schema() const { return grouping::groupingSchema(); }

Segmentation GroupingSegmenter::segment(const Scan& scan, const ParameterSet& params, ProgressSink* progress) const {
  return grouping::segment(scan, params, grouping::defaultModel(), progress);
}

std::unique_ptr<Segmenter> makeGroupingSegmenter() { return std::make_unique<GroupingSegmenter>(); }

}  // namespace rasor
