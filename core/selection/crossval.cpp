#include "core/selection/crossval.h"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "core/common/build_info.h"
#include "core/common/error.h"
#include "core/common/strings.h"
#include "core/common/timer.h"
#include "core/io/scene.h"
#include "core/preprocess/preprocess.h"
#include "core/scoring/evaluate.h"
#include "core/scoring/metrics.h"
#include "core/segmentation/segmenter.h"
#include "core/selection/auto_chooser.h"
#include "core/selection/auto_segmenter.h"
#include "core/selection/grouping_available.h"
#include "core/selection/scene_features.h"

namespace rasor {

namespace fs = std::filesystem;

namespace {

/// Algorithms that are no fixed method: auto chooses among the others, grouping carries a model
/// fitted on all learn scans (the protocol trains its own per fold).
bool fixedAlgorithm(const std::string& name) { return name != "auto" && name != "grouping"; }

/// "learn12" -> 12 for natural order; -1 otherwise.
int learnNumber(const std::string& stem) {
  if (stem.rfind("learn", 0) != 0 || stem.size() == 5) return -1;
  for (std::size_t i = 5; i < stem.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(stem[i]))) return -1;
  return std::stoi(stem.substr(5));
}

Scan loadProtocolScan(const ProtocolScan& s) {
  if (fs::path(s.path).extension() == ".json") return openScene(s.path, static_cast<int>(s.index) + 1).scan(s.index);
  return loadScan(s.path);
}

}  // namespace

void buildPool(ProtocolData& data, const std::vector<std::string>& algorithms,
               const std::vector<std::string>& auto_candidates) {
  data.pool.clear();
  data.pool_labels.clear();
  data.auto_candidates.clear();
  std::vector<fs::path> files;
  const fs::path dir = fs::path(resourceRoot()) / "resources" / "parameter-sets";
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const std::string& alg : algorithms) {
    const Segmenter& s = SegmenterRegistry::instance().get(alg);
    ParameterSet d = s.defaults();
    d.setName(alg);
    data.pool.push_back(d);
    data.pool_labels.push_back(alg);
    for (const auto& f : files) {
      if (!isParameterSetFile(f.string())) continue;
      ParameterSet set = loadParameterSetFile(f.string());
      if (set.algorithm() != alg) continue;
      set.setName(f.stem().string());
      data.pool.push_back(set);
      data.pool_labels.push_back(f.stem().string());
    }
  }
  for (const std::string& label : auto_candidates) {
    const ParameterSet set = candidateSet(label);
    std::size_t k = 0;
    while (k < data.pool.size() && data.pool[k] != set) ++k;
    if (k == data.pool.size()) {
      data.pool.push_back(set);
      data.pool_labels.push_back(label);
    }
    data.auto_candidates.push_back(k);
  }
}

unsigned categoryBit(const std::string& category) {
  const auto& cats = mosdCategories();
  for (std::size_t k = 0; k < cats.size(); ++k)
    if (cats[k] == category) return 1u << k;
  return 0;
}

unsigned ProtocolData::contextFor(unsigned training, std::size_t i) const {
  if (!contextual()) return 0;
  const unsigned bit = categoryBit(scans.at(i).category);
  return (bit & training) ? (training & ~bit) : training;
}

const ScanScore& ProtocolData::score(std::size_t set, std::size_t i, unsigned context) const {
  if (pool.at(set).algorithm() == "grouping") {
    const auto& m = grouping_scores.at(i);
    const auto it = m.find(context);
    if (it == m.end()) throw Error(scans[i].name, "context", "no grouping result for this context");
    return it->second;
  }
  return scores.at(set).at(i);
}

void computeProtocolData(ProtocolData& data, int jobs, ProgressSink* progress) {
  Stopwatch clock;
  const std::size_t n = data.scans.size();
  data.scores.assign(data.pool.size(), std::vector<ScanScore>(n));
  data.features.assign(n, {});
  data.grouping_scores.assign(n, {});
  data.scene.assign(n, {});
  if (data.scan_contexts.size() != n) data.scan_contexts.assign(n, {0u});
  // The fixed sets run as one batch per scan; grouping sets run per context with its model.
  std::vector<ParameterSet> fixed_sets;
  std::vector<std::size_t> fixed_index(data.pool.size(), SIZE_MAX);
  for (std::size_t s = 0; s < data.pool.size(); ++s)
    if (data.pool[s].algorithm() != "grouping") {
      fixed_index[s] = fixed_sets.size();
      fixed_sets.push_back(data.pool[s]);
    }
  if (jobs <= 0) jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex mutex;
  std::exception_ptr failure;
  auto worker = [&] {
    // Scans in parallel, each scan's sets one after the other: no nested parallelism.
    omp_set_num_threads(1);
    while (true) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (failure) return;
      }
      const std::size_t i = next.fetch_add(1);
      if (i >= n) return;
      try {
        checkCancel(progress);
        const Scan scan = loadProtocolScan(data.scans[i]);
        if (!scan.hasGroundTruth()) throw FormatError(data.scans[i].path, "label", "the protocol needs ground truth");
        const std::vector<std::uint32_t> gt = scan.groundTruthObjects();
        std::vector<std::uint8_t> valid(scan.size());
        for (std::size_t p = 0; p < scan.size(); ++p) valid[p] = isFinite(scan.cloud->points[p]) ? 1 : 0;
        auto evaluate = [&](const Segmentation& seg) {
          const SegmentationMetrics m = evaluateSegmentation(gt, seg.labels, scan.cloud->width, scan.cloud->height, valid);
          return ScanScore{m.overlap_f, m.percent75};
        };
        const CandidateRun run = runCandidates(scan, fixed_sets, progress, false);
        std::vector<ScanScore> scores;
        for (const auto& seg : run.segmentations) scores.push_back(evaluate(seg));
        std::map<unsigned, std::vector<std::vector<double>>> features;
        std::map<unsigned, ScanScore> grouping_scores;
        for (unsigned ctx : data.scan_contexts[i]) {
          std::vector<const std::vector<std::uint32_t>*> labels;
          std::vector<double> agreement;
          Segmentation grouped;
#if RASOR_HAVE_GROUPING
          if (data.contextual()) {
            const grouping::Model& model = *data.models.at(ctx);
            const ParameterSet gp("grouping", grouping::groupingSchema());
            grouping::Evidence ev;  // with the schema defaults, as auto's agreement feature
            grouped = grouping::segment(scan, gp, model, nullptr, &ev);
            grouping_scores[ctx] = evaluate(grouped);
            for (std::size_t c : data.auto_candidates)
              agreement.push_back(grouping::agreement(ev, fixed_index[c] == SIZE_MAX ? grouped : run.segmentations[fixed_index[c]]));
          }
#endif
          for (std::size_t c : data.auto_candidates)
            labels.push_back(fixed_index[c] == SIZE_MAX ? &grouped.labels : &run.segmentations[fixed_index[c]].labels);
          if (!labels.empty()) features[ctx] = candidateFeatures(labels, agreement);
        }
        auto scene = describeScene(scan).values;
        std::lock_guard<std::mutex> lock(mutex);
        for (std::size_t s = 0; s < data.pool.size(); ++s)
          if (fixed_index[s] != SIZE_MAX) data.scores[s][i] = scores[fixed_index[s]];
        data.features[i] = std::move(features);
        data.grouping_scores[i] = std::move(grouping_scores);
        data.scene[i] = std::move(scene);
        const std::size_t d = ++done;
        if (progress) progress->report(double(d) / n, data.scans[i].name);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!failure) failure = std::current_exception();
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < std::min<int>(jobs, static_cast<int>(std::max<std::size_t>(n, 1))); ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
  data.seconds = clock.ms() / 1000.0;
}

FoldTraining::FoldTraining(const ProtocolData& data, std::vector<std::size_t> training)
    : data_(data), training_(std::move(training)), allowed_(data.scans.size(), 0) {
  for (std::size_t i : training_) {
    if (i >= data.scans.size()) throw Error("", "training", "training scan index out of range");
    allowed_[i] = 1;
    mask_ |= categoryBit(data.scans[i].category);
  }
}

void FoldTraining::check(std::size_t i) const {
  if (i >= allowed_.size() || !allowed_[i])
    throw Error("", "training", "a method asked for scan " + std::to_string(i) + ", which is not a training scan");
}
const ProtocolScan& FoldTraining::scan(std::size_t i) const {
  check(i);
  return data_.scans[i];
}
const ScanScore& FoldTraining::score(std::size_t set, std::size_t i) const {
  check(i);
  return data_.score(set, i, data_.contextFor(mask_, i));
}
const std::vector<std::vector<double>>& FoldTraining::features(std::size_t i) const {
  check(i);
  const auto& m = data_.features[i];
  const auto it = m.find(data_.contextFor(mask_, i));
  if (it == m.end()) throw Error(data_.scans[i].name, "context", "no candidate features for this context");
  return it->second;
}
const std::vector<double>& FoldTraining::scene(std::size_t i) const {
  check(i);
  return data_.scene[i];
}

namespace {

class FittedSet : public FittedMethod {
 public:
  FittedSet(std::size_t index, std::string label, ParameterSet set)
      : index_(index), label_(std::move(label)), set_(std::move(set)) {}
  std::string choice() const override { return label_; }
  ScanScore score(const ProtocolData& data, std::size_t i) const override { return data.scores.at(index_).at(i); }
  Segmentation predict(const Scan& scan) const override {
    return SegmenterRegistry::instance().get(set_.algorithm()).segment(scan, set_);
  }

 private:
  std::size_t index_;
  std::string label_;
  ParameterSet set_;
};

/// A fixed algorithm: inside the fold, the pool set of that algorithm with the best mean overlap
/// F on the training scans (what a sweep over the defaults and shipped sets would pick).
class FixedMethod : public ProtocolMethod {
 public:
  explicit FixedMethod(std::string algorithm) : algorithm_(std::move(algorithm)) {}
  std::string name() const override { return algorithm_; }
  std::unique_ptr<FittedMethod> fit(const FoldTraining& t) const override {
    const auto& pool = t.pool();
    int best = -1;
    double best_f = -1;
    for (std::size_t s = 0; s < pool.size(); ++s) {
      if (pool[s].algorithm() != algorithm_) continue;
      double sum = 0;
      for (std::size_t i : t.scans()) sum += t.score(s, i).f;
      const double mean = t.scans().empty() ? 0 : sum / t.scans().size();
      if (mean > best_f + 1e-12) {
        best_f = mean;
        best = static_cast<int>(s);
      }
    }
    if (best < 0) throw ParameterError("", "methods", "no parameter set of '" + algorithm_ + "' in the protocol's pool");
    return std::make_unique<FittedSet>(best, t.poolOnly().pool_labels[best], pool[best]);
  }

 private:
  std::string algorithm_;
};

class FittedAuto : public FittedMethod {
 public:
  FittedAuto(std::shared_ptr<const AutoChooser> chooser, std::string kind, unsigned categories,
             std::shared_ptr<const grouping::Model> model)
      : chooser_(std::move(chooser)), kind_(std::move(kind)), categories_(categories), model_(std::move(model)) {}
  std::string choice() const override {
    if (kind_ != "consensus") return kind_ + " chooser";
    const double m = chooser_->margin();
    return "consensus (default " + chooser_->labels().at(chooser_->defaultCandidate()) + ", margin " +
           (chooser_->neverSwitches() ? std::string("never") : fixed(m, 3)) + ", ridge " + fixed(chooser_->ridge(), 1) + ")";
  }
  ScanScore score(const ProtocolData& data, std::size_t i) const override {
    const unsigned ctx = data.contextFor(categories_, i);
    const auto it = data.features.at(i).find(ctx);
    if (it == data.features[i].end()) throw Error(data.scans[i].name, "context", "no candidate features for this context");
    const int c = chooser_->choose(kind_, it->second, data.scene.at(i));
    return data.score(data.auto_candidates.at(c), i, ctx);
  }
  Segmentation predict(const Scan& scan) const override {
    AutoSegmenter seg(chooser_, model_);
    ParameterSet p = seg.defaults();
    p.set(seg.schema(), "chooser", kind_);
    return seg.segment(scan, p);
  }
  const AutoChooser& chooser() const { return *chooser_; }

 private:
  std::shared_ptr<const AutoChooser> chooser_;
  std::string kind_;
  unsigned categories_;
  std::shared_ptr<const grouping::Model> model_;
};

/// The grouping model trained on exactly the categories `mask` (null without grouping).
std::shared_ptr<const grouping::Model> modelFor(const ProtocolData& d, unsigned mask) {
  const auto it = d.models.find(mask);
  return it == d.models.end() ? nullptr : it->second;
}

/// Auto's chooser fitted on the training scans; the scene chooser with the scene classifier
/// `scene_kind` (seed 1, as the protocol's grouping models).
std::shared_ptr<const AutoChooser> fitChooser(const FoldTraining& t, const std::string& scene_kind = "knn") {
  const ProtocolData& d = t.poolOnly();
  std::vector<ParameterSet> sets;
  std::vector<std::string> labels;
  for (std::size_t c : d.auto_candidates) {
    sets.push_back(d.pool[c]);
    labels.push_back(d.pool_labels[c]);
  }
  std::vector<ChooserSample> samples;
  for (std::size_t i : t.scans()) {
    ChooserSample s;
    s.features = t.features(i);
    s.scene = t.scene(i);
    s.group = t.scan(i).category;
    for (std::size_t c : d.auto_candidates) s.truth_f.push_back(t.score(c, i).f);
    samples.push_back(std::move(s));
  }
  auto chooser = std::make_shared<AutoChooser>(AutoChooser::fit(sets, labels, samples, 5, scene_kind, 1));
  chooser->trained_on = std::to_string(samples.size()) + " labelled scans";
  return chooser;
}

class AutoMethod : public ProtocolMethod {
 public:
  AutoMethod(std::string name, std::string kind, std::string scene_kind = "knn")
      : name_(std::move(name)), kind_(std::move(kind)), scene_kind_(std::move(scene_kind)) {}
  std::string name() const override { return name_; }
  std::unique_ptr<FittedMethod> fit(const FoldTraining& t) const override {
    return std::make_unique<FittedAuto>(fitChooser(t, scene_kind_), kind_, t.categories(), modelFor(t.poolOnly(), t.categories()));
  }

 private:
  std::string name_, kind_, scene_kind_;
};

#if RASOR_HAVE_GROUPING
class FittedGrouping : public FittedMethod {
 public:
  FittedGrouping(unsigned categories, std::shared_ptr<const grouping::Model> model)
      : categories_(categories), model_(std::move(model)) {}
  std::string choice() const override { return model_ ? model_->backend() + " model" : "no model"; }
  ScanScore score(const ProtocolData& data, std::size_t i) const override {
    const unsigned ctx = data.contextFor(categories_, i);
    const auto it = data.grouping_scores.at(i).find(ctx);
    if (it == data.grouping_scores[i].end()) throw Error(data.scans[i].name, "context", "no grouping result for this context");
    return it->second;
  }
  Segmentation predict(const Scan& scan) const override {
    return grouping::segment(scan, ParameterSet("grouping", grouping::groupingSchema()), *model_);
  }

 private:
  unsigned categories_;
  std::shared_ptr<const grouping::Model> model_;
};

/// The learned grouping with a model trained on the training categories only (the protocol
/// trains one model per fold before anything is scored; see runCrossval).
class GroupingMethod : public ProtocolMethod {
 public:
  std::string name() const override { return "grouping"; }
  std::unique_ptr<FittedMethod> fit(const FoldTraining& t) const override {
    auto model = modelFor(t.poolOnly(), t.categories());
    if (!model) throw Error("", "grouping", "no grouping model for these training categories");
    return std::make_unique<FittedGrouping>(t.categories(), model);
  }
};
#endif

}  // namespace

std::vector<std::string> protocolMethodNames() {
  std::vector<std::string> out;
  for (const auto& n : SegmenterRegistry::instance().names())
    if (fixedAlgorithm(n)) out.push_back(n);
#if RASOR_HAVE_GROUPING
  out.push_back("grouping");
#endif
  for (const char* n : {"auto", "auto-scene", "auto-single"}) out.push_back(n);
  return out;
}

std::unique_ptr<ProtocolMethod> makeProtocolMethod(const std::string& name) {
  if (name == "auto") return std::make_unique<AutoMethod>(name, "consensus");
  if (name == "auto-scene") return std::make_unique<AutoMethod>(name, "scene");
  if (name == "auto-single") return std::make_unique<AutoMethod>(name, "single");
  // auto-scene:KIND: the scene chooser with another scene classifier (classifierKinds()).
  if (name.rfind("auto-scene:", 0) == 0) {
    const std::string kind = name.substr(11);
    const auto kinds = classifierKinds();
    if (std::find(kinds.begin(), kinds.end(), kind) != kinds.end()) return std::make_unique<AutoMethod>(name, "scene", kind);
    std::string known;
    for (const auto& k : kinds) known += (known.empty() ? "" : ", ") + k;
    throw ParameterError("--methods", name, "unknown scene classifier; known: " + known);
  }
#if RASOR_HAVE_GROUPING
  if (name == "grouping") return std::make_unique<GroupingMethod>();
#endif
  if (fixedAlgorithm(name) && SegmenterRegistry::instance().find(name)) return std::make_unique<FixedMethod>(name);
  std::string known;
  for (const auto& n : protocolMethodNames()) known += (known.empty() ? "" : ", ") + n;
  throw ParameterError("--methods", name, "unknown protocol method; known: " + known + ", auto-scene:CLASSIFIER");
}

std::vector<std::vector<std::size_t>> foldsByCategory(const std::vector<ProtocolScan>& scans,
                                                      const std::vector<std::string>& categories) {
  std::vector<std::vector<std::size_t>> folds(categories.size());
  for (std::size_t i = 0; i < scans.size(); ++i)
    for (std::size_t k = 0; k < categories.size(); ++k)
      if (scans[i].category == categories[k]) folds[k].push_back(i);
  return folds;
}

CrossvalReport runCrossval(const CrossvalOptions& options, ProgressSink* progress, std::string chooser_out) {
  Stopwatch clock;
  if (options.learn_dir.empty()) throw IoError("", "--input", "no folder of mOSD learn scans given");
  if (!fs::is_directory(options.learn_dir))
    throw IoError(options.learn_dir, "--input", fs::exists(options.learn_dir) ? "not a folder" : "folder does not exist");
  if (options.scene_scans < 1) throw ParameterError("--scene-scans", std::to_string(options.scene_scans), "must be >= 1");
  if (options.per_category < 0) throw ParameterError("--per-category", std::to_string(options.per_category), "must be >= 0");

  std::vector<std::string> method_names = options.methods.empty() ? protocolMethodNames() : options.methods;
  std::vector<std::unique_ptr<ProtocolMethod>> methods;
  bool any_auto = false, any_grouping = false;
  std::vector<std::string> algorithms;
  for (const auto& m : method_names) {
    methods.push_back(makeProtocolMethod(m));
    if (m.rfind("auto", 0) == 0)
      any_auto = true;
    else if (m == "grouping")
      any_grouping = true;
    else if (std::find(algorithms.begin(), algorithms.end(), m) == algorithms.end())
      algorithms.push_back(m);
  }

  // The learn scans, by category, in natural order.
  ProtocolData learn;
  std::vector<std::pair<int, fs::path>> files;
  for (const auto& e : fs::directory_iterator(options.learn_dir)) {
    const int k = learnNumber(e.path().stem().string());
    if (k >= 0 && e.path().extension() == ".pcd" && !mosdCategory(e.path().stem().string()).empty())
      files.emplace_back(k, e.path());
  }
  std::sort(files.begin(), files.end());
  std::map<std::string, int> taken;
  for (const auto& [k, path] : files) {
    const std::string cat = mosdCategory(path.stem().string());
    if (options.per_category > 0 && taken[cat] >= options.per_category) continue;
    ++taken[cat];
    learn.scans.push_back({path.stem().string(), cat, path.string(), 0});
  }
  for (const auto& cat : mosdCategories())
    if (!taken.count(cat))
      throw IoError(options.learn_dir, "--input", "no mOSD learn scan of category '" + cat + "' (learn0.pcd ... learn44.pcd)");

  const std::vector<std::string> candidates =
      options.candidates.empty() ? defaultAutoCandidateLabels(options.grouping && RASOR_HAVE_GROUPING) : options.candidates;
  buildPool(learn, algorithms, any_auto || !chooser_out.empty() ? candidates : std::vector<std::string>{});
  if (progress) progress->report(0, "segmenting " + std::to_string(learn.scans.size()) + " learn scans with " +
                                        std::to_string(learn.pool.size()) + " parameter sets");
  const unsigned all_categories = (1u << mosdCategories().size()) - 1;
  const bool want_auto = any_auto || !chooser_out.empty();
#if RASOR_HAVE_GROUPING
  // Grouping models, one per set of training categories the protocol needs (see ProtocolData):
  // for every fold its three categories; for auto also every two (the chooser's training scans);
  // for the scenes and the shipped chooser all four.
  if (options.grouping && (any_grouping || want_auto)) {
    std::set<unsigned> masks;
    learn.scan_contexts.assign(learn.scans.size(), {});
    for (std::size_t i = 0; i < learn.scans.size(); ++i) {
      const unsigned bit = categoryBit(learn.scans[i].category);
      auto& ctx = learn.scan_contexts[i];
      ctx.push_back(all_categories & ~bit);
      if (want_auto)
        for (unsigned k = 0; k < mosdCategories().size(); ++k)
          if ((1u << k) != bit) ctx.push_back(all_categories & ~bit & ~(1u << k));
      masks.insert(ctx.begin(), ctx.end());
    }
    if (options.scenes) masks.insert(all_categories);
    std::vector<unsigned> todo(masks.begin(), masks.end());
    std::vector<std::shared_ptr<const grouping::Model>> trained(todo.size());
    std::atomic<std::size_t> next{0};
    std::mutex mutex;
    std::exception_ptr failure;
    std::size_t done = 0;
    auto worker = [&] {
      omp_set_num_threads(1);
      for (std::size_t t; (t = next.fetch_add(1)) < todo.size();) {
        try {
          std::vector<Scan> scans;
          for (const auto& s : learn.scans)
            if (categoryBit(s.category) & todo[t]) scans.push_back(loadScan(s.path));
          grouping::TrainOptions to;
          if (!options.grouping_backend.empty()) to.backend = options.grouping_backend;
          to.seed = 1;
          trained[t] = std::make_shared<const grouping::Model>(grouping::train(scans, to));
          std::lock_guard<std::mutex> lock(mutex);
          ++done;
          if (progress) progress->report(double(done) / todo.size(), "grouping model " + std::to_string(done) + "/" +
                                         std::to_string(todo.size()) + " (" + std::to_string(scans.size()) + " scans)");
        } catch (...) {
          std::lock_guard<std::mutex> lock(mutex);
          if (!failure) failure = std::current_exception();
        }
      }
    };
    if (progress) progress->report(0, "training " + std::to_string(todo.size()) + " grouping models");
    std::vector<std::thread> threads;
    const int jobs = options.jobs > 0 ? options.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    for (int t = 0; t < std::min<int>(jobs, static_cast<int>(todo.size())); ++t) threads.emplace_back(worker);
    for (auto& t : threads) t.join();
    if (failure) std::rethrow_exception(failure);
    for (std::size_t t = 0; t < todo.size(); ++t) learn.models[todo[t]] = trained[t];
  }
#else
  if (any_grouping) throw ParameterError("--methods", "grouping", "this build has no learned grouping");
#endif
  (void)all_categories;
  (void)want_auto;
  computeProtocolData(learn, options.jobs, progress);

  CrossvalReport report;
  report.learn_scans = learn.scans.size();
  const auto folds = foldsByCategory(learn.scans, mosdCategories());
  std::vector<std::vector<ScanScore>> per_scan(methods.size(), std::vector<ScanScore>(learn.scans.size()));
  for (std::size_t m = 0; m < methods.size(); ++m) {
    MethodResult r;
    r.method = methods[m]->name();
    report.methods.push_back(r);
  }
  for (std::size_t k = 0; k < folds.size(); ++k) {
    std::vector<std::size_t> training;
    for (std::size_t j = 0; j < folds.size(); ++j)
      if (j != k) training.insert(training.end(), folds[j].begin(), folds[j].end());
    std::sort(training.begin(), training.end());
    const FoldTraining view(learn, training);
    for (std::size_t m = 0; m < methods.size(); ++m) {
      const auto fitted = methods[m]->fit(view);
      FoldResult fr;
      fr.category = mosdCategories()[k];
      fr.scans = folds[k].size();
      fr.choice = fitted->choice();
      for (std::size_t i : folds[k]) {
        const ScanScore s = fitted->score(learn, i);
        per_scan[m][i] = s;
        fr.mean.f += s.f / fr.scans;
        fr.mean.p75 += s.p75 / fr.scans;
      }
      report.methods[m].folds.push_back(fr);
    }
  }
  for (std::size_t m = 0; m < methods.size(); ++m) {
    for (const auto& s : per_scan[m]) {
      report.methods[m].mean.f += s.f / learn.scans.size();
      report.methods[m].mean.p75 += s.p75 / learn.scans.size();
    }
  }
  if (!learn.auto_candidates.empty()) {
    for (std::size_t i = 0; i < learn.scans.size(); ++i) {
      // The held-out fold's context: the grouping candidate scores with the model of its fold
      // (learn.scores holds nothing for grouping sets).
      const unsigned ctx = learn.contextFor(all_categories & ~categoryBit(learn.scans[i].category), i);
      double best = 0;
      for (std::size_t c : learn.auto_candidates) best = std::max(best, learn.score(c, i, ctx).f);
      report.oracle_f += best / learn.scans.size();
    }
  }

  for (std::size_t i = 0; i < learn.scans.size(); ++i) {
    const unsigned ctx = learn.contextFor(all_categories & ~categoryBit(learn.scans[i].category), i);
    nlohmann::json f = nlohmann::json::array(), rows = nlohmann::json::array();
    for (std::size_t c : learn.auto_candidates) f.push_back(learn.score(c, i, ctx).f);
    const auto it = learn.features[i].find(ctx);
    if (it != learn.features[i].end()) rows = it->second;
    // Every context the scan was computed in (the held-out one above, and the training contexts
    // of the other folds), so that choosers can be prototyped outside RASOR under the protocol.
    nlohmann::json contexts = nlohmann::json::array();
    for (const auto& [c, frows] : learn.features[i]) {
      nlohmann::json cf = nlohmann::json::array();
      for (std::size_t k : learn.auto_candidates) cf.push_back(learn.score(k, i, c).f);
      contexts.push_back({{"context", c}, {"candidate_f", cf}, {"features", frows}});
    }
    report.scans.push_back({{"name", learn.scans[i].name}, {"category", learn.scans[i].category}, {"candidate_f", f},
                            {"features", rows}, {"scene", learn.scene[i]}, {"contexts", contexts}});
  }
  std::vector<std::size_t> all(learn.scans.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  const FoldTraining all_learn(learn, all);
  if (!chooser_out.empty()) {
    auto chooser = fitChooser(all_learn);
    AutoChooser copy = *chooser;
    copy.trained_on = "all " + std::to_string(learn.scans.size()) + " mOSD learn scans (rasor-cli crossval --write-chooser)";
    copy.save(chooser_out);
  }

  if (options.scenes) {
    const std::string dir = options.scenes_dir.empty() ? resourceRoot() + "/scenes" : options.scenes_dir;
    if (!fs::is_directory(dir)) throw IoError(dir, "--scenes-dir", "folder does not exist");
    std::vector<fs::path> scene_files;
    for (const auto& e : fs::recursive_directory_iterator(dir))
      if (e.path().extension() == ".json") scene_files.push_back(e.path());
    std::sort(scene_files.begin(), scene_files.end());
    if (scene_files.empty()) throw IoError(dir, "--scenes-dir", "no scene description (*.json) found");
    ProtocolData scenes;
    scenes.pool = learn.pool;
    scenes.pool_labels = learn.pool_labels;
    scenes.auto_candidates = learn.auto_candidates;
    scenes.models = learn.models;
    for (const auto& f : scene_files) {
      const std::string name = f.parent_path().filename().string() + "/" + f.stem().string();
      for (int k = 0; k < options.scene_scans; ++k)
        scenes.scans.push_back({name + "#" + std::to_string(k), name, f.string(), static_cast<std::size_t>(k)});
    }
    if (scenes.contextual()) scenes.scan_contexts.assign(scenes.scans.size(), {all_categories});
    if (progress) progress->report(0, "rendering and segmenting " + std::to_string(scenes.scans.size()) + " generated scans");
    computeProtocolData(scenes, options.jobs, progress);
    report.scene_count = scene_files.size();
    report.scene_scans = scenes.scans.size();
    for (std::size_t i = 0; i < scenes.scans.size(); ++i) {
      const unsigned ctx = scenes.contextFor(all_categories, i);
      nlohmann::json f = nlohmann::json::array(), rows = nlohmann::json::array();
      for (std::size_t c : scenes.auto_candidates) f.push_back(scenes.score(c, i, ctx).f);
      const auto it = scenes.features[i].find(ctx);
      if (it != scenes.features[i].end()) rows = it->second;
      report.generated.push_back({{"name", scenes.scans[i].name}, {"scene", scenes.scans[i].category}, {"candidate_f", f},
                                  {"features", rows}, {"context", ctx}});
    }
    for (std::size_t m = 0; m < methods.size(); ++m) {
      const auto fitted = methods[m]->fit(all_learn);
      std::map<std::string, std::pair<double, int>> per_scene;
      for (std::size_t i = 0; i < scenes.scans.size(); ++i) {
        auto& acc = per_scene[scenes.scans[i].category];
        const double f = fitted->score(scenes, i).f;
        report.methods[m].scenes_scan_f.push_back(f);
        acc.first += f;
        ++acc.second;
      }
      double sum = 0;
      for (const auto& [name, acc] : per_scene) sum += acc.first / acc.second;
      report.methods[m].has_scenes = true;
      report.methods[m].scenes_f = sum / per_scene.size();
      report.methods[m].scenes_choice = fitted->choice();
    }
  }
  report.seconds = clock.ms() / 1000.0;
  return report;
}

nlohmann::json CrossvalReport::toJson() const {
  nlohmann::json ms = nlohmann::json::array();
  for (const auto& m : methods) {
    nlohmann::json folds = nlohmann::json::array();
    for (const auto& f : m.folds)
      folds.push_back({{"category", f.category}, {"scans", f.scans}, {"overlap_f", f.mean.f}, {"percent75", f.mean.p75},
                       {"choice", f.choice}});
    nlohmann::json j = {{"method", m.method}, {"overlap_f", m.mean.f}, {"percent75", m.mean.p75}, {"folds", folds}};
    if (m.has_scenes) j["scenes"] = {{"overlap_f", m.scenes_f}, {"choice", m.scenes_choice}, {"per_scan", m.scenes_scan_f}};
    ms.push_back(j);
  }
  return {{"protocol", "leave-one-category-out on mOSD learn"},
          {"learn_scans", learn_scans},
          {"scenes", scene_count},
          {"scene_scans", scene_scans},
          {"oracle_auto_candidates_f", oracle_f},
          {"seconds", seconds},
          {"methods", ms},
          {"scans", scans},
          {"generated_scans", generated}};
}

std::string CrossvalReport::table() const {
  std::ostringstream o;
  std::size_t mw = 13;  // method names such as auto-scene:opencv-knn are longer
  for (const auto& m : methods) mw = std::max(mw, m.method.size() + 1);
  o << pad("method", mw);
  if (!methods.empty())
    for (const auto& f : methods[0].folds) o << pad(f.category + " (" + std::to_string(f.scans) + ")", 15);
  o << pad("mean (" + std::to_string(learn_scans) + ")", 15);
  if (scene_count) o << "scenes (" << scene_count << ")";
  o << "\n" << pad("", mw);
  if (!methods.empty())
    for (std::size_t k = 0; k <= methods[0].folds.size(); ++k) o << pad("F     %75", 15);
  if (scene_count) o << "F";
  o << "\n";
  for (const auto& m : methods) {
    o << pad(m.method, mw);
    for (const auto& f : m.folds) o << pad(fixed(f.mean.f, 3) + " " + fixed(f.mean.p75, 3), 15);
    o << pad(fixed(m.mean.f, 3) + " " + fixed(m.mean.p75, 3), 15);
    if (m.has_scenes) o << fixed(m.scenes_f, 3);
    o << "\n";
  }
  if (oracle_f > 0) o << "oracle of auto's candidates (per scan best, not a method): F " << fixed(oracle_f, 3) << "\n";
  o << "\nchosen inside each fold:\n";
  for (const auto& m : methods) {
    o << "  " << pad(m.method, mw);
    for (std::size_t k = 0; k < m.folds.size(); ++k) o << (k ? ", " : "") << m.folds[k].choice;
    if (m.has_scenes) o << "; all learn (scenes): " << m.scenes_choice;
    o << "\n";
  }
  o << "(" << fixed(seconds, 1) << " s)\n";
  return o.str();
}

}  // namespace rasor
