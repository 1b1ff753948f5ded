#pragma once
/// Export of sweep results as an ASlib scenario (the algorithm-selection library format of
/// Bischl et al. 2016, read by tools such as AutoFolio, LLAMA and ASAP): one folder with
/// description.txt, algorithm_runs.arff, feature_values.arff, feature_runstatus.arff,
/// feature_costs.arff and cv.arff.
///
/// Mapping: an ASlib algorithm is one (algorithm, parameter set) of the sweeps ("cbs/cbs-54");
/// an instance is one scan ("learn12#0"); the performance measures are the chosen sweep score
/// (maximised) and the segmentation time in ms (runtime, minimised); the features are RASOR's
/// scene description (scene_features.h) of each scan, one feature step; cv.arff's folds are the
/// scene groups (mOSD categories or scene groups), i.e. leave-one-category-out.
#include <string>
#include <vector>

#include "core/common/progress.h"
#include "core/experiments/store.h"

namespace rasor {

struct AslibSummary {
  std::size_t algorithms = 0, instances = 0, runs = 0, folds = 0;
};

/// Writes the scenario into `out_dir` (created; files written atomically). Every sweep must hold
/// `score`; scans are matched across sweeps by their source. Throws Error naming the sweep folder
/// when a score is missing, IoError when a scan cannot be read for its features.
AslibSummary exportAslib(const std::vector<StoredSweep>& sweeps, const std::string& score, const std::string& out_dir,
                         const std::string& scenario_id, ProgressSink* progress = nullptr);

}  // namespace rasor
