#include "core/selection/selector.h"

#include <cmath>
#include <fstream>
#include <map>

#include "core/common/atomic_file.h"
#include "core/common/json.h"
#include "core/common/error.h"
#include "core/common/input_file.h"
#include "core/io/scene.h"
#include "core/segmentation/segmenter.h"

namespace rasor {

namespace {
constexpr int kSelectorVersion = 1;
}

int SelectorScene::best() const {
  int b = -1;
  for (std::size_t c = 0; c < scores.size(); ++c)
    if (std::isfinite(scores[c]) && scores[c] > 0 && (b < 0 || scores[c] > scores[b])) b = static_cast<int>(c);
  return b;
}

SelectorData selectorData(const std::vector<StoredSweep>& sweeps, const std::vector<AlgorithmAnalysis>& analyses,
                          ProgressSink* progress) {
  if (analyses.empty() || sweeps.size() != analyses.size())
    throw ParameterError("selector", "results", "needs one analysed results folder per algorithm");
  SelectorData d;
  d.score = analyses.front().matrix.score;
  // Column of every candidate in its analysis' matrix.
  std::vector<std::pair<std::size_t, std::size_t>> columns;  // (analysis, column)
  for (std::size_t a = 0; a < analyses.size(); ++a) {
    const auto& an = analyses[a];
    if (an.matrix.score != d.score)
      throw ParameterError(an.folder, "score", "is " + an.matrix.score + ", but " + analyses.front().folder + " has " + d.score);
    if (an.generic_sets.empty()) throw ParameterError(an.folder, "generic sets", "the analysis chose no generic set");
    for (std::size_t k = 0; k < an.generic_sets.size(); ++k) {
      d.candidates.push_back(an.generic_sets[k]);
      columns.emplace_back(a, an.generic.chosen[k]);
    }
  }
  std::vector<std::map<std::string, std::size_t>> row_of(analyses.size());
  for (std::size_t a = 0; a < analyses.size(); ++a)
    for (std::size_t r = 0; r < analyses[a].matrix.rows(); ++r) row_of[a][analyses[a].matrix.scenes[r]] = r;
  std::map<std::string, std::string> path_of;
  for (const auto& s : sweeps.front().scenes) path_of[s.name] = s.path;

  const ScoreMatrix& first = analyses.front().matrix;
  for (std::size_t r = 0; r < first.rows(); ++r) {
    checkCancel(progress);
    const std::string& name = first.scenes[r];
    bool everywhere = true;
    for (const auto& rows : row_of) everywhere = everywhere && rows.count(name);
    if (!everywhere || !path_of.count(name)) continue;
    SelectorScene s;
    s.name = name;
    s.group = first.groups[r];
    for (const auto& [a, col] : columns) s.scores.push_back(analyses[a].matrix.values[row_of[a].at(name)][col]);
    s.features = describeScene(openScene(path_of.at(name)).scan(0));
    d.scenes.push_back(std::move(s));
    if (progress) progress->report(double(r + 1) / double(first.rows()), "scene descriptions");
  }
  if (d.scenes.empty()) throw ParameterError("selector", "scenes", "the results folders share no scene");
  return d;
}

nlohmann::json SelectorEvaluation::toJson(const SelectorData& data) const {
  nlohmann::json scenes = nlohmann::json::array();
  for (std::size_t i = 0; i < data.scenes.size(); ++i) {
    const auto& s = data.scenes[i];
    const int b = s.best();
    scenes.push_back({{"scene", s.name},
                      {"group", s.group},
                      {"chosen", data.candidates[chosen[i]].name()},
                      {"chosen_score", s.scores[chosen[i]]},
                      {"best", b >= 0 ? nlohmann::json(data.candidates[b].name()) : nlohmann::json(nullptr)},
                      {"best_score", b >= 0 ? s.scores[b] : 0.0}});
  }
  return {{"classifier", classifier},       {"mean_chosen", mean_chosen},   {"mean_oracle", mean_oracle},
          {"mean_best_single", mean_best_single}, {"best_single", best_single}, {"hit_rate", hit_rate},
          {"scenes", scenes}};
}

namespace {

double finiteOr0(double v) { return std::isfinite(v) ? v : 0.0; }

}  // namespace

SelectorEvaluation leaveOneOut(const SelectorData& data, const std::string& classifier, int k, std::uint64_t seed) {
  SelectorEvaluation e;
  e.classifier = classifier;
  const std::size_t n = data.scenes.size(), c = data.candidates.size();
  std::vector<double> mean(c, 0.0);
  for (const auto& s : data.scenes)
    for (std::size_t j = 0; j < c; ++j) mean[j] += finiteOr0(s.scores[j]);
  std::size_t single = 0;
  for (std::size_t j = 1; j < c; ++j)
    if (mean[j] > mean[single]) single = j;
  e.best_single = data.candidates[single].name() + " (" + data.candidates[single].algorithm() + ")";
  e.mean_best_single = n ? mean[single] / double(n) : 0.0;
  int hits = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<std::vector<double>> x, y;
    for (std::size_t t = 0; t < n; ++t)
      if (t != i) {
        x.push_back(data.scenes[t].features.values);
        y.push_back(data.scenes[t].scores);
      }
    int pick = static_cast<int>(single);  // a single scene: nothing to learn from
    if (!x.empty()) {
      auto cl = makeClassifier(classifier, k, seed);
      cl->train(x, y);
      pick = cl->predict(data.scenes[i].features.values);
    }
    e.chosen.push_back(pick);
    const auto& s = data.scenes[i];
    const int b = s.best();
    const double got = finiteOr0(s.scores[pick]), best = b >= 0 ? s.scores[b] : 0.0;
    e.mean_chosen += got;
    e.mean_oracle += best;
    hits += got >= 0.99 * best;
  }
  if (n) {
    e.mean_chosen /= double(n);
    e.mean_oracle /= double(n);
    e.hit_rate = double(hits) / double(n);
  }
  return e;
}

AlgorithmSelector AlgorithmSelector::train(const SelectorData& data, const std::string& classifier, int k, std::uint64_t seed) {
  std::vector<std::vector<double>> x, y;
  bool any = false;
  for (const auto& s : data.scenes) {
    x.push_back(s.features.values);
    y.push_back(s.scores);
    any = any || s.best() >= 0;
  }
  if (!any) throw ParameterError("selector", "scenes", "no scene has a candidate scoring above 0");
  AlgorithmSelector sel;
  sel.score_ = data.score;
  sel.candidates_ = data.candidates;
  sel.classifier_ = makeClassifier(classifier, k, seed);
  sel.classifier_->train(x, y);
  return sel;
}

const ParameterSet& AlgorithmSelector::choose(const SceneFeatures& features) const {
  if (!classifier_) throw ParameterError("selector", "classifier", "the selector is not trained");
  const int c = classifier_->predict(features.values);
  if (c < 0 || static_cast<std::size_t>(c) >= candidates_.size())
    throw FormatError("selector", "classifier", "predicted candidate " + std::to_string(c) + " does not exist");
  return candidates_[c];
}

const ParameterSet& AlgorithmSelector::choose(const Scan& scan) const { return choose(describeScene(scan)); }

void AlgorithmSelector::save(const std::string& path) const {
  nlohmann::json cand = nlohmann::json::array();
  for (const auto& c : candidates_) cand.push_back(c.toJson());
  const nlohmann::json j = {{"format", "rasor-selector"},
                            {"version", kSelectorVersion},
                            {"score", score_},
                            {"features", SceneFeatures::names()},
                            {"candidates", cand},
                            {"classifier", classifier_ ? classifier_->toJson() : nlohmann::json(nullptr)},
                            {"evaluation", evaluation}};
  writeFileAtomic(path, j.dump(1) + "\n");
}

AlgorithmSelector AlgorithmSelector::load(const std::string& path) {
  nlohmann::json j = readJsonFile(path);
  if (!j.is_object() || !j.contains("format") || !j["format"].is_string() || j["format"].get<std::string>() != "rasor-selector") throw FormatError(path, "format", "is not a RASOR selector file");
  if (!j.contains("version") || !j["version"].is_number_integer() || j["version"].get<int>() != kSelectorVersion)
    throw FormatError(path, "version", "selector version must be " + std::to_string(kSelectorVersion));
  if (!j.contains("features") || j["features"] != nlohmann::json(SceneFeatures::names()))
    throw FormatError(path, "features", "were computed by another build (the scene description differs)");
  AlgorithmSelector sel;
  if (j.contains("score") && !j["score"].is_string()) throw FormatError(path, "score", "must be a string");
  sel.score_ = j.value("score", "");
  if (!j.contains("candidates") || !j["candidates"].is_array() || j["candidates"].empty())
    throw FormatError(path, "candidates", "must be a non-empty array of parameter sets");
  for (std::size_t i = 0; i < j["candidates"].size(); ++i) {
    const auto& c = j["candidates"][i];
    if (!c.is_object() || !c.contains("algorithm") || !c["algorithm"].is_string())
      throw FormatError(path, "candidates[" + std::to_string(i) + "]", "needs an algorithm");
    const std::string alg = c["algorithm"].get<std::string>();
    const std::string where = "candidates[" + std::to_string(i) + "]";
    if (!SegmenterRegistry::instance().find(alg)) throw FormatError(path, where, "unknown algorithm '" + alg + "'");
    sel.candidates_.push_back(ParameterSet::fromJson(c, alg, SegmenterRegistry::instance().get(alg).schema(), path + " " + where));
  }
  if (!j.contains("classifier") || !j["classifier"].is_object() || !j["classifier"].contains("kind") || !j["classifier"]["kind"].is_string())
    throw FormatError(path, "classifier", "needs a kind");
  try {
    sel.classifier_ = makeClassifier(j["classifier"]["kind"].get<std::string>());
  } catch (const ParameterError& e) {
    throw FormatError(path, "classifier", e.problem());
  }
  sel.classifier_->fromJson(j["classifier"], path);
  if (sel.classifier_->candidates() != static_cast<int>(sel.candidates_.size()))
    throw FormatError(path, "classifier", "was trained for " + std::to_string(sel.classifier_->candidates()) + " candidates, the file lists " +
                                              std::to_string(sel.candidates_.size()));
  // The classifier must fit this build's scene description: a trial prediction checks its
  // feature count (predict reads every row at that length) and that it names a candidate.
  try {
    const int c = sel.classifier_->predict(std::vector<double>(SceneFeatures::names().size(), 0.0));
    if (c < 0 || static_cast<std::size_t>(c) >= sel.candidates_.size())
      throw FormatError(path, "classifier", "chooses candidate " + std::to_string(c) + ", the file lists " + std::to_string(sel.candidates_.size()));
  } catch (const ParameterError& e) {
    throw FormatError(path, "classifier", "does not fit this build's " + std::to_string(SceneFeatures::names().size()) +
                                              " scene features: " + e.problem());
  }
  sel.evaluation = j.contains("evaluation") && j["evaluation"].is_object() ? j["evaluation"] : nlohmann::json::object();
  return sel;
}

}  // namespace rasor
