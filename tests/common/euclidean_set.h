#pragma once
// The euclidean defaults with one cluster tolerance: the knob the widget tests turn to get
// results that differ (0.02 m separates the synthetic tabletop's boxes, 0.10 m joins them).
#include "core/segmentation/segmenter.h"

namespace rasor::test {

inline ParameterSet euclideanWith(double tolerance) {
  const Segmenter& s = SegmenterRegistry::instance().get("euclidean");
  ParameterSet p = s.defaults();
  p.set(s.schema(), "cluster_tolerance", tolerance);
  return p;
}

}  // namespace rasor::test
