#include "core/selection/auto_segmenter.h"

#include <omp.h>

#include <cmath>
#include <exception>
#include <iomanip>
#include <mutex>
#include <sstream>

#include "core/common/error.h"
#include "core/common/timer.h"
#include "core/preprocess/preprocess.h"
#include "core/selection/grouping_available.h"
#include "core/selection/scene_features.h"

namespace rasor {

namespace {

/// One preprocessing per distinct crop/voxel parameters for the candidates of one scan; asks
/// the cache of the calling thread first (a sweep's per-scan cache). Any other cloud a candidate
/// preprocesses (a segment it describes or refines) is not the scan's and is computed normally.
class CandidateCache : public PreprocessCache {
 public:
  CandidateCache(const Cloud* scan_cloud, PreprocessCache* outer) : scan_cloud_(scan_cloud), outer_(outer) {}
  std::shared_ptr<const Preprocessed> lookup(const Cloud& input, const PreprocessParams& params) override {
    if (&input != scan_cloud_) return nullptr;
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [p, pre] : done_)
      if (samePreprocessing(p, params)) return pre;
    std::shared_ptr<const Preprocessed> pre = outer_ ? outer_->lookup(input, params) : nullptr;
    if (!pre) pre = std::make_shared<const Preprocessed>(preprocessUncached(input, params));
    done_.emplace_back(params, pre);
    return pre;
  }

 private:
  const Cloud* scan_cloud_;
  PreprocessCache* outer_;
  std::mutex mutex_;
  std::vector<std::pair<PreprocessParams, std::shared_ptr<const Preprocessed>>> done_;
};

ParameterBinding<AutoConfig> autoBinding() {
  std::vector<std::pair<std::string, std::string>> options;
  for (const std::string& k : AutoChooser::kinds()) options.emplace_back(k, k);
  ParameterBinding<AutoConfig> b;
  b.choice(&AutoConfig::chooser, "chooser", "Chooser", options, "consensus",
           "How the candidate segmentations are compared without ground truth: consensus = "
           "learned agreement and plausibility score, scene = the scene-description "
           "classifier, single = the candidate best on average in training.");
  return b;
}

/// Forwards only cancellation: candidates run on several threads, and a caller's sink need not
/// take reports from more than one.
class CancelOnlySink : public ProgressSink {
 public:
  explicit CancelOnlySink(const ProgressSink* outer) : outer_(outer) {}
  bool cancelled() const override { return outer_ && outer_->cancelled(); }

 private:
  const ProgressSink* outer_;
};

}  // namespace

std::vector<ParameterSet> withPreprocessing(const std::vector<ParameterSet>& candidates, const ParameterSet& preprocess) {
  std::vector<ParameterSet> out;
  for (const ParameterSet& c : candidates) {
    ParameterSet s = c;
    const Segmenter& alg = SegmenterRegistry::instance().get(c.algorithm());
    for (const ParameterSpec& spec : preprocessSpecs()) s.set(alg.schema(), spec.key, preprocess.value(spec.key), "auto");
    out.push_back(std::move(s));
  }
  return out;
}

CandidateRun runCandidates(const Scan& scan, const std::vector<ParameterSet>& sets, ProgressSink* progress,
                           bool features, const grouping::Model* model) {
  CandidateRun run;
  run.segmentations.resize(sets.size());
  CandidateCache cache(scan.cloud.get(), currentPreprocessCache());
  CancelOnlySink cancel(progress);
  std::exception_ptr failure;
  std::mutex failure_mutex;
  Stopwatch sw;
  const int n = static_cast<int>(sets.size());
#if RASOR_HAVE_GROUPING
  // The grouping model's evidence does not depend on any candidate: a grouping candidate on the
  // default patch graph hands over the one it builds; otherwise it is one more task of the parallel
  // stage (task -1, started first: it is among the longest) instead of a serial step after it.
  const bool with_evidence = features && model;
  grouping::Evidence ev;
  int evidence_from = -1;
  if (with_evidence)
    for (int c = 0; c < n && evidence_from < 0; ++c)
      if (sets[c].algorithm() == "grouping" && grouping::defaultPatchGraph(sets[c])) evidence_from = c;
  const int first = with_evidence && evidence_from < 0 ? -1 : 0;
#else
  const bool with_evidence = false;
  const int first = 0;
#endif
#pragma omp parallel for schedule(dynamic, 1)
  for (int c = first; c < n; ++c) {
    try {
      ScopedPreprocessCache use(&cache);
#if RASOR_HAVE_GROUPING
      if (c < 0) {
        ev = grouping::evidence(scan, *model);
        continue;
      }
      if (model && sets[c].algorithm() == "grouping") {
        run.segmentations[c] = grouping::segment(scan, sets[c], *model, &cancel, c == evidence_from ? &ev : nullptr);
        continue;
      }
#endif
      run.segmentations[c] = SegmenterRegistry::instance().get(sets[c].algorithm()).segment(scan, sets[c], &cancel);
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
  run.candidates_ms = sw.lap();
  if (!features) return run;
  std::vector<const std::vector<std::uint32_t>*> labels;
  for (const auto& s : run.segmentations) labels.push_back(&s.labels);
  std::vector<double> agreement;
#if RASOR_HAVE_GROUPING
  if (with_evidence)
    for (const auto& s : run.segmentations) agreement.push_back(grouping::agreement(ev, s));
#endif
  run.features = candidateFeatures(labels, agreement);
  run.features_ms = sw.lap();
  return run;
}

AutoSegmenter::AutoSegmenter(std::shared_ptr<const AutoChooser> chooser, std::shared_ptr<const grouping::Model> model)
    : chooser_(std::move(chooser)),
      model_(std::move(model)),
      binding_(autoBinding()),
      schema_(binding_.schema(preprocessBinding().schema())) {}

std::string AutoSegmenter::description() const {
  return "Runs several complementary algorithms and parameter sets, scores each segmentation without ground truth "
         "(agreement between candidates, segment plausibility, scene description; weights fitted on mOSD learn) "
         "and returns the best";
}

const AutoChooser& AutoSegmenter::chooser() const { return chooser_ ? *chooser_ : AutoChooser::shipped(); }

Segmentation AutoSegmenter::segment(const Scan& scan, const ParameterSet& params, ProgressSink* progress) const {
  const AutoChooser& ch = chooser();
  const std::string kind = binding_.read(params).chooser;
  checkCancel(progress);
  Stopwatch sw;
  const std::vector<ParameterSet> sets = withPreprocessing(ch.candidates(), params);
  const grouping::Model* model = model_.get();
#if RASOR_HAVE_GROUPING
  if (!model) model = &grouping::defaultModel();
#endif
  if (kind == "consensus" && ch.neverSwitches()) {
    // A chooser that never leaves its default (the one shipped since 24 Dec late night) would
    // return the default's segmentation whatever the others scored: run only that one.
    const int d = ch.defaultCandidate();
    CandidateRun run = runCandidates(scan, {sets[d]}, progress, false, model);
    Segmentation out = std::move(run.segmentations[0]);
    out.timings = {{"auto: " + ch.labels()[d] + " (the chooser never switches)", run.candidates_ms}};
    out.diagnostics.notes.push_back("auto (consensus) chose " + ch.labels()[d]);
    out.diagnostics.notes.push_back("the chooser never leaves " + ch.labels()[d] +
                                    " (margin: never, fitted on mOSD learn), so no other candidate ran");
    return out;
  }
  CandidateRun run = runCandidates(scan, sets, progress, true, model);
  checkCancel(progress);
  std::vector<double> scene;
  if (kind == "scene") scene = describeScene(scan).values;
  // The consensus gains are kept for the note that says why.
  const std::vector<double> gain = kind == "consensus" ? ch.predictedGain(run.features) : std::vector<double>();
  const int chosen = kind == "consensus" ? ch.choiceFromGain(gain) : ch.choose(kind, run.features, scene);
  const double choose_ms = sw.ms() - run.candidates_ms - run.features_ms;
  Segmentation out = std::move(run.segmentations[chosen]);
  // The candidates' own stage timings overlap in the parallel stage; auto reports its wall-clock
  // stages, so totalMs() is the time of the whole call.
  out.timings = {{"auto: candidates (" + std::to_string(sets.size()) + (model ? ") and grouping evidence" : ")") + ", parallel",
                  run.candidates_ms},
                 {"auto: consensus features", run.features_ms},
                 {"auto: choice", choose_ms}};
  out.diagnostics.notes.push_back("auto (" + kind + ") chose " + ch.labels()[chosen]);
  if (kind == "consensus") {
    // Why: every candidate's predicted gain over the default, against the margin to beat.
    std::ostringstream why;
    why << std::showpos << std::fixed << std::setprecision(3) << "predicted F gain over "
        << ch.labels()[ch.defaultCandidate()] << ":";
    for (std::size_t c = 0; c < gain.size(); ++c)
      if (static_cast<int>(c) != ch.defaultCandidate())
        why << " " << ch.labels()[c] << " " << (std::abs(gain[c]) < 5e-4 ? 0.0 : gain[c]);  // never "-0.000"
    why << std::noshowpos << " (switches above " << ch.margin() << ")";
    out.diagnostics.notes.push_back(why.str());
  }
  return out;
}

namespace {
const SegmenterRegistration registration(20, [] { return std::unique_ptr<Segmenter>(std::make_unique<AutoSegmenter>()); });
}  // namespace

}  // namespace rasor

/// Keeps this object (and so the registration) in every link of rasor_selection (core/CMakeLists.txt).
extern "C" void rasor_link_auto_segmenter() {}
