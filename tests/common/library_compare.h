#pragma once
/// One algorithm on one scan of a library scene (scenes/), with its defaults and with one setting
/// changed, and the overlap F of both against the scan's ground truth: the shape of the tests
/// that show a rule at work on the scene it was made for.
#include <string>

#include "core/common/build_info.h"
#include "core/io/scene.h"
#include "core/scoring/metrics.h"
#include "core/segmentation/segmenter.h"

namespace rasor::test {

struct Compared {
  Segmentation on, off;  ///< defaults; defaults with `setting`
  double f = 0, f_off = 0;
};

/// `scene_file` relative to scenes/ (e.g. "box/box-4.json"), scan `index` (rendered with noise
/// as the library renders it), `setting` as `key=value`.
inline Compared compareSetting(const std::string& algorithm, const std::string& scene_file, int index,
                               const std::string& setting) {
  const Scene scene = openScene(sourceDir() + "/scenes/" + scene_file, index + 1);
  const Scan scan = scene.scan(static_cast<std::size_t>(index));
  const Segmenter& s = SegmenterRegistry::instance().get(algorithm);
  ParameterSet off = s.defaults();
  off.assign(s.schema(), setting);
  Compared c;
  c.on = s.segment(scan, s.defaults(), nullptr);
  c.off = s.segment(scan, off, nullptr);
  const auto gt = scan.groundTruthObjects();
  c.f = evaluateSegmentation(gt, c.on.labels, c.on.width, c.on.height).overlap_f;
  c.f_off = evaluateSegmentation(gt, c.off.labels, c.off.width, c.off.height).overlap_f;
  return c;
}

}  // namespace rasor::test
