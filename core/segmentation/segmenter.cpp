#include "core/segmentation/segmenter.h"

#include "core/segmentation/furniture_panels.h"

namespace rasor {

void appendExpanded(const Preprocessed& pre, VoxelSegments&& segments, Segmentation& result) {
  std::vector<std::vector<int>> sets;
  sets.reserve(segments.size());
  for (auto& v : segments) sets.push_back(std::move(v.voxels));
  auto expanded = pre.expand(sets);
  result.segments.reserve(result.segments.size() + expanded.size());
  for (std::size_t s = 0; s < expanded.size(); ++s) {
    Segment seg;
    seg.indices = std::move(expanded[s]);
    seg.kind = segments[s].kind;
    result.segments.push_back(std::move(seg));
  }
}

Segmentation VoxelSegmenter::segment(const Scan& scan, const ParameterSet& params, ProgressSink* progress) const {
  // A set assembled in code (not loaded or parsed) is checked here too, before any work.
  schema().checkRules(params, name());
  Segmentation result;
  result.width = scan.cloud->width;
  result.height = scan.cloud->height;
  const Stopwatch started;
  const PreprocessParams pp = preprocessParams(params);
  const Preprocessed pre = preprocess(*scan.cloud, pp);
  VoxelFrame frame(scan, pre, pp, result, progress, started);
  frame.stage("preprocess", 0.1);
  VoxelSegments voxel_segments = voxelStep(frame, params);
  if (const int n = cropPiecesToBackground(*pre.cloud, pp, voxel_segments))
    result.diagnostics.notes.push_back(std::to_string(n) + (n == 1 ? " piece" : " pieces") +
                                       " of a surface cut by the crop box as background");

  appendExpanded(pre, std::move(voxel_segments), result);
  result.finalizeLabels(scan.cloud->size());
  frame.stage("labels", 1.0);
  return result;
}

}  // namespace rasor
