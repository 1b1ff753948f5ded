#include "core/selection/auto_chooser.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <unordered_map>

#include "core/common/atomic_file.h"
#include "core/common/build_info.h"
#include "core/common/error.h"
#include "core/common/json.h"
#include "core/scoring/hungarian.h"
#include "core/segmentation/segmenter.h"

namespace rasor {

namespace {

/// Objects smaller than this (input points) count as fragments.
constexpr std::size_t kFragmentPoints = 400;

}  // namespace

const std::vector<std::string>& defaultAutoCandidateLabels(bool grouping) {
  static const std::vector<std::string> with_grouping = {"lccp", "grouping", "cbs", "sci-generic-1"};
  static const std::vector<std::string> without = {"lccp", "cbs", "sci", "cbs-generic-1", "sci-generic-1"};
  return grouping ? with_grouping : without;
}

ParameterSet candidateSet(const std::string& label) {
  if (const Segmenter* s = SegmenterRegistry::instance().find(label)) {
    ParameterSet d = s->defaults();
    d.setName(label);
    return d;
  }
  ParameterSet set = loadParameterSetFile(resourceRoot() + "/resources/parameter-sets/" + label + ".json");
  set.setName(label);
  return set;
}

namespace {

/// One label image with its object ids renumbered 0, 1, ... in order of first appearance (-1 =
/// no object) and the points per object. The consensus features compare every pair of
/// candidates, so each image is renumbered once instead of once per pair.
struct DenseLabels {
  std::vector<int> id;
  std::vector<std::size_t> count;
  std::size_t total = 0;
};

DenseLabels denseLabels(const std::vector<std::uint32_t>& labels) {
  DenseLabels d;
  d.id.resize(labels.size());
  // Segmentations number their objects 1..K: a table indexed by label is far cheaper than a hash
  // map per point. Arbitrary ids (other label sources) fall back to the map.
  std::uint32_t max_label = 0;
  for (auto l : labels) max_label = std::max(max_label, l);
  // `slot(l)` is the dense id of label l, -1 until it is first seen.
  auto renumber = [&](auto&& slot) {
    for (std::size_t i = 0; i < labels.size(); ++i) {
      const std::uint32_t l = labels[i];
      if (!l) {
        d.id[i] = -1;
        continue;
      }
      int& t = slot(l);
      if (t < 0) {
        t = static_cast<int>(d.count.size());
        d.count.push_back(0);
      }
      d.id[i] = t;
      ++d.count[t];
    }
  };
  if (max_label < (1u << 20)) {
    std::vector<int> table(std::size_t(max_label) + 1, -1);
    renumber([&](std::uint32_t l) -> int& { return table[l]; });
  } else {
    std::unordered_map<std::uint32_t, int> table;
    renumber([&](std::uint32_t l) -> int& { return table.try_emplace(l, -1).first->second; });
  }
  for (auto k : d.count) d.total += k;
  return d;
}

double overlapF(const DenseLabels& a, const DenseLabels& b) {
  if (a.total == 0 && b.total == 0) return 1.0;
  if (a.total == 0 || b.total == 0) return 0.0;
  const std::size_t rows = a.count.size(), cols = b.count.size();
  std::vector<std::size_t> tp(rows * cols, 0);
  const std::size_t n = std::min(a.id.size(), b.id.size());
  for (std::size_t i = 0; i < n; ++i) {
    const int x = a.id[i], y = b.id[i];
    if (x >= 0 && y >= 0) ++tp[std::size_t(x) * cols + std::size_t(y)];
  }
  std::vector<double> w(rows * cols, 0.0);
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < cols; ++c)
      if (const std::size_t k = tp[r * cols + c]) w[r * cols + c] = 2.0 * k / double(a.count[r] + b.count[c]);
  const std::vector<int> match = maxWeightAssignment(w, rows, cols);
  std::size_t matched = 0;
  for (std::size_t r = 0; r < rows; ++r)
    if (match[r] >= 0) matched += tp[r * cols + match[r]];
  const double p = double(matched) / b.total, rc = double(matched) / a.total;
  return p + rc > 0 ? 2 * p * rc / (p + rc) : 0.0;
}

}  // namespace

double overlapF(const std::vector<std::uint32_t>& a, const std::vector<std::uint32_t>& b) {
  if (a.size() != b.size()) throw Error("", "labels", "overlapF: label images differ in size");
  return overlapF(denseLabels(a), denseLabels(b));
}

const std::vector<std::string>& candidateFeatureNames() {
  static const std::vector<std::string> names = {
      "consensus_mean_f",    // mean overlap F with the other candidates
      "consensus_max_f",     // best overlap F with another candidate
      "consensus_min_f",     // worst overlap F with another candidate
      "objects_vs_median",   // log((1 + objects) / (1 + median objects of the candidates))
      "log_objects",         // log(1 + objects)
      "fragment_share",      // objects below kFragmentPoints / objects
      "largest_share",       // largest object's points / object points
      "grouping_agreement",  // grouping::agreement with the learned pair model (0.5 = none)
  };
  return names;
}

std::vector<std::vector<double>> candidateFeatures(const std::vector<const std::vector<std::uint32_t>*>& labels,
                                                   const std::vector<double>& agreement) {
  const std::size_t n = labels.size();
  if (!agreement.empty() && agreement.size() != n)
    throw Error("", "agreement", "candidateFeatures: one agreement per candidate needed");
  for (std::size_t c = 1; c < n; ++c)
    if (labels[c]->size() != labels[0]->size())
      throw Error("", "labels", "candidateFeatures: label images differ in size");
  std::vector<DenseLabels> dense(n);
#pragma omp parallel for schedule(dynamic, 1)
  for (int c = 0; c < static_cast<int>(n); ++c) dense[c] = denseLabels(*labels[c]);
  std::vector<std::vector<double>> pair(n, std::vector<double>(n, 1.0));
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) pairs.emplace_back(i, j);
#pragma omp parallel for schedule(dynamic, 1)
  for (int k = 0; k < static_cast<int>(pairs.size()); ++k) {
    const auto [i, j] = pairs[k];
    pair[i][j] = pair[j][i] = overlapF(dense[i], dense[j]);
  }
  std::vector<double> objects(n, 0);
  std::vector<std::vector<double>> out(n);
  std::vector<std::vector<std::size_t>> sizes(n);
  for (std::size_t c = 0; c < n; ++c) {
    sizes[c] = dense[c].count;
    objects[c] = double(sizes[c].size());
  }
  std::vector<double> sorted = objects;
  std::sort(sorted.begin(), sorted.end());
  const double median = n ? (n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2])) : 0;
  for (std::size_t c = 0; c < n; ++c) {
    double sum = 0, mx = 0, mn = 1;
    for (std::size_t d = 0; d < n; ++d) {
      if (d == c) continue;
      sum += pair[c][d];
      mx = std::max(mx, pair[c][d]);
      mn = std::min(mn, pair[c][d]);
    }
    const double mean = n > 1 ? sum / double(n - 1) : 1.0;
    if (n <= 1) mx = mn = 1.0;
    std::size_t covered = 0, largest = 0, fragments = 0;
    for (auto k : sizes[c]) {
      covered += k;
      largest = std::max(largest, k);
      if (k < kFragmentPoints) ++fragments;
    }
    out[c] = {mean,
              mx,
              mn,
              std::log((1 + objects[c]) / (1 + median)),
              std::log1p(objects[c]),
              sizes[c].empty() ? 0.0 : double(fragments) / double(sizes[c].size()),
              covered ? double(largest) / double(covered) : 0.0,
              agreement.empty() ? 0.5 : agreement[c]};
  }
  return out;
}

const std::vector<std::string>& AutoChooser::kinds() {
  static const std::vector<std::string> k = {"consensus", "scene", "single"};
  return k;
}

namespace {

double finiteOr0(double v) { return std::isfinite(v) ? v : 0.0; }

/// The candidate that is most often within kVoteShare of the scan's best F (the votes of
/// `analyze`); lowest index among ties. Robust where the mean is not: a candidate that fails
/// badly on a few training scans (a grouping model trained on two categories on a third) keeps
/// the votes of the scans it gets right.
constexpr double kVoteShare = 0.99;
int voteWinner(const std::vector<const ChooserSample*>& samples, std::size_t nc) {
  std::vector<int> votes(nc, 0);
  for (const ChooserSample* s : samples) {
    double best = 0;
    for (std::size_t c = 0; c < nc; ++c) best = std::max(best, finiteOr0(s->truth_f[c]));
    for (std::size_t c = 0; c < nc; ++c) votes[c] += finiteOr0(s->truth_f[c]) >= kVoteShare * best ? 1 : 0;
  }
  return static_cast<int>(std::max_element(votes.begin(), votes.end()) - votes.begin());
}

/// Per-feature mean and standard deviation over every (scan, candidate) row.
void standardisation(const std::vector<const ChooserSample*>& samples, std::size_t nf, std::vector<double>& mean,
                     std::vector<double>& scale) {
  std::size_t rows = 0;
  for (const ChooserSample* s : samples) rows += s->features.size();
  mean.assign(nf, 0.0);
  scale.assign(nf, 1.0);
  if (rows == 0) return;
  for (const ChooserSample* s : samples)
    for (const auto& f : s->features)
      for (std::size_t j = 0; j < nf; ++j) mean[j] += f[j] / double(rows);
  for (std::size_t j = 0; j < nf; ++j) {
    double var = 0;
    for (const ChooserSample* s : samples)
      for (const auto& f : s->features) var += (f[j] - mean[j]) * (f[j] - mean[j]) / double(rows);
    scale[j] = var > 1e-12 ? std::sqrt(var) : 1.0;
  }
}

/// Ridge regression without intercept of each candidate's gain over the default (true F
/// difference, clipped to +-kGainClip so that the few catastrophic failures do not dominate) on
/// the difference of their standardised features.
constexpr double kGainClip = 0.1;
std::vector<double> fitGain(const std::vector<const ChooserSample*>& samples, int d, double ridge,
                            const std::vector<double>& scale) {
  const std::size_t nf = scale.size();
  Eigen::MatrixXd ata = Eigen::MatrixXd::Zero(nf, nf);
  Eigen::VectorXd atb = Eigen::VectorXd::Zero(nf);
  for (const ChooserSample* s : samples)
    for (std::size_t c = 0; c < s->features.size(); ++c) {
      if (static_cast<int>(c) == d) continue;
      Eigen::VectorXd x(nf);
      for (std::size_t j = 0; j < nf; ++j) x(j) = (s->features[c][j] - s->features[d][j]) / scale[j];
      const double y = std::clamp(finiteOr0(s->truth_f[c]) - finiteOr0(s->truth_f[d]), -kGainClip, kGainClip);
      ata += x * x.transpose();
      atb += y * x;
    }
  for (std::size_t j = 0; j < nf; ++j) ata(j, j) += ridge;
  const Eigen::VectorXd w = ata.ldlt().solve(atb);
  return std::vector<double>(w.data(), w.data() + nf);
}

/// Range of each standardised feature difference (candidate minus default) over the training
/// rows: a linear fit says nothing about differences it never saw, so prediction clamps to it.
struct DeltaRange {
  std::vector<double> lo, hi;
};
DeltaRange deltaRange(const std::vector<const ChooserSample*>& samples, int d, const std::vector<double>& scale) {
  const std::size_t nf = scale.size();
  DeltaRange r{std::vector<double>(nf, 0.0), std::vector<double>(nf, 0.0)};
  for (const ChooserSample* s : samples)
    for (std::size_t c = 0; c < s->features.size(); ++c) {
      if (static_cast<int>(c) == d) continue;
      for (std::size_t j = 0; j < nf; ++j) {
        const double x = (s->features[c][j] - s->features[d][j]) / scale[j];
        r.lo[j] = std::min(r.lo[j], x);
        r.hi[j] = std::max(r.hi[j], x);
      }
    }
  return r;
}

/// Predicted gain of every candidate over the default `d` (0 for d), each standardised feature
/// difference clamped to its training range [lo, hi].
std::vector<double> gains(const std::vector<std::vector<double>>& features, int d, const std::vector<double>& weights,
                          const std::vector<double>& scale, const std::vector<double>& lo, const std::vector<double>& hi) {
  std::vector<double> g(features.size(), 0.0);
  for (std::size_t c = 0; c < features.size(); ++c) {
    if (static_cast<int>(c) == d) continue;
    for (std::size_t j = 0; j < weights.size(); ++j)
      g[c] += weights[j] * std::clamp((features[c][j] - features[d][j]) / scale[j], lo[j], hi[j]);
  }
  return g;
}

/// The default unless some candidate's predicted gain exceeds the margin; then the best one.
int switchChoice(const std::vector<double>& g, int d, double margin) {
  const int best = static_cast<int>(std::max_element(g.begin(), g.end()) - g.begin());
  return g[best] > margin ? best : d;
}

}  // namespace

const std::vector<double>& AutoChooser::ridgeGrid() {
  static const std::vector<double> g = {0.3, 1, 3, 10, 30, 100};
  return g;
}

const std::vector<double>& AutoChooser::marginGrid() {
  static const std::vector<double> g = {0, 0.005, 0.01, 0.02, 0.03, 0.05, 0.1, kNeverSwitch};
  return g;
}

AutoChooser AutoChooser::fit(const std::vector<ParameterSet>& candidates, const std::vector<std::string>& labels,
                             const std::vector<ChooserSample>& samples, int k, const std::string& scene_kind,
                             std::uint64_t seed) {
  const std::size_t nc = candidates.size(), nf = candidateFeatureNames().size();
  if (nc == 0) throw ParameterError("", "candidates", "auto chooser: no candidate");
  if (labels.size() != nc) throw ParameterError("", "labels", "auto chooser: one label per candidate needed");
  if (samples.empty()) throw ParameterError("", "samples", "auto chooser: no training scan");
  for (const auto& s : samples) {
    if (s.features.size() != nc || s.truth_f.size() != nc)
      throw ParameterError("", "samples", "auto chooser: a training scan has the wrong number of candidates");
    for (const auto& f : s.features)
      if (f.size() != nf) throw ParameterError("", "features", "auto chooser: wrong number of features");
  }
  AutoChooser out;
  out.candidates_ = candidates;
  out.labels_ = labels;
  std::vector<const ChooserSample*> all;
  for (const auto& s : samples) all.push_back(&s);

  // Consensus: the default candidate, and when to leave it. Ridge and margin by an inner
  // leave-one-group-out over the training scans' groups (categories): every (ridge, margin) of
  // the grids is scored by the true F its choices reach on each group, fitted on the others
  // (scaling and weights; the default is the chooser's own), among the settings that reach at
  // least the default's F on every group; of those within one standard error of the best, the most
  // conservative (largest margin, then strongest ridge). One group only: ridge 1, margin 0.
  out.default_ = voteWinner(all, nc);
  std::vector<double> mean;
  standardisation(all, nf, mean, out.scale_);
  std::vector<std::string> groups;
  for (const auto& s : samples)
    if (std::find(groups.begin(), groups.end(), s.group) == groups.end()) groups.push_back(s.group);
  out.ridge_ = 1.0;
  out.margin_ = 0.0;
  if (groups.size() >= 2) {
    // Every (ridge, margin) that never loses against the default on a held-out group,
    // with its per-scan F.
    struct Setting {
      double ridge, margin;
      std::vector<double> f;
      double total = 0;
    };
    std::vector<Setting> admitted;
    for (double ridge : ridgeGrid()) {
      // Per held-out group: the gains of its scans over the chooser's own default, fitted on the
      // other groups. The default is the one the chooser will leave, so the inner folds judge
      // leaving that one (an inner vote could pick another default, and a margin found for
      // leaving, say, lccp for grouping was then applied to leaving grouping).
      std::vector<std::pair<int, std::vector<double>>> pred(samples.size());
      for (const std::string& g : groups) {
        std::vector<const ChooserSample*> train;
        for (const auto& s : samples)
          if (s.group != g) train.push_back(&s);
        const int d = out.default_;
        std::vector<double> m, sc;
        standardisation(train, nf, m, sc);
        const std::vector<double> w = fitGain(train, d, ridge, sc);
        const DeltaRange range = deltaRange(train, d, sc);
        for (std::size_t i = 0; i < samples.size(); ++i)
          if (samples[i].group == g) pred[i] = {d, gains(samples[i].features, d, w, sc, range.lo, range.hi)};
      }
      for (double margin : marginGrid()) {
        // A setting that loses against the default on any held-out group is out: the
        // protocol's target is never to fall below the best single candidate in a fold, and a
        // group of the training scans is the nearest stand-in for an unseen one. Never switching
        // always qualifies.
        Setting st{ridge, margin, std::vector<double>(samples.size(), 0.0)};
        bool loses = false;
        for (const std::string& g : groups) {
          double chosen = 0, kept = 0;
          for (std::size_t i = 0; i < samples.size(); ++i) {
            if (samples[i].group != g) continue;
            st.f[i] = finiteOr0(samples[i].truth_f[switchChoice(pred[i].second, pred[i].first, margin)]);
            chosen += st.f[i];
            kept += finiteOr0(samples[i].truth_f[pred[i].first]);
          }
          st.total += chosen;
          loses = loses || chosen < kept - 1e-9;
        }
        if (!loses) admitted.push_back(std::move(st));
      }
    }
    // The one-standard-error rule: of the settings whose mean F is within one standard error
    // (of the per-scan differences) of the best one's, the most conservative: the largest
    // margin, then the strongest ridge. A gain the inner folds cannot tell from noise is not
    // worth leaving the default for on scans unlike them.
    const Setting* top = &admitted.front();
    for (const auto& st : admitted)
      if (st.total > top->total + 1e-12) top = &st;
    const double n = double(samples.size());
    const Setting* pick = top;
    for (const auto& st : admitted) {
      double sum = 0, sum2 = 0;
      for (std::size_t i = 0; i < samples.size(); ++i) {
        const double d = top->f[i] - st.f[i];
        sum += d;
        sum2 += d * d;
      }
      const double loss = sum / n, var = n > 1 ? std::max(0.0, (sum2 - n * loss * loss) / (n - 1)) : 0.0;
      if (loss > std::sqrt(var / n) + 1e-12) continue;
      if (st.margin > pick->margin || (st.margin == pick->margin && st.ridge >= pick->ridge)) pick = &st;
    }
    out.ridge_ = pick->ridge;
    out.margin_ = pick->margin;
  }
  out.weights_ = fitGain(all, out.default_, out.ridge_, out.scale_);
  DeltaRange range = deltaRange(all, out.default_, out.scale_);
  out.delta_lo_ = std::move(range.lo);
  out.delta_hi_ = std::move(range.hi);

  // Single: best mean F (lowest index among ties).
  std::vector<double> mean_f(nc, 0.0);
  for (const auto& s : samples)
    for (std::size_t c = 0; c < nc; ++c) mean_f[c] += finiteOr0(s.truth_f[c]);
  out.single_ = static_cast<int>(std::max_element(mean_f.begin(), mean_f.end()) - mean_f.begin());

  // Scene description classifier.
  std::vector<std::vector<double>> x, y;
  for (const auto& s : samples) {
    x.push_back(s.scene);
    y.push_back(s.truth_f);
  }
  out.scene_ = makeClassifier(scene_kind, k, seed);
  out.scene_->train(x, y);
  return out;
}

std::vector<double> AutoChooser::predictedGain(const std::vector<std::vector<double>>& features) const {
  const std::size_t nc = candidates_.size(), nf = weights_.size();
  if (features.size() != nc) throw ParameterError("", "features", "auto chooser: wrong number of candidates");
  for (const auto& f : features)
    if (f.size() != nf) throw ParameterError("", "features", "auto chooser: wrong number of features");
  return gains(features, default_, weights_, scale_, delta_lo_, delta_hi_);
}

int AutoChooser::choose(const std::string& kind, const std::vector<std::vector<double>>& features,
                        const std::vector<double>& scene) const {
  if (kind == "single") return single_;
  if (kind == "scene") return scene_->predict(scene);
  if (kind != "consensus") throw ParameterError("", "chooser", "unknown chooser '" + kind + "'; known: consensus, scene, single");
  return choiceFromGain(predictedGain(features));
}

int AutoChooser::choiceFromGain(const std::vector<double>& gain) const {
  if (gain.size() != candidates_.size()) throw ParameterError("", "gain", "auto chooser: one gain per candidate needed");
  return switchChoice(gain, default_, margin_);
}

nlohmann::json AutoChooser::toJson() const {
  nlohmann::json cands = nlohmann::json::array();
  for (std::size_t c = 0; c < candidates_.size(); ++c) cands.push_back({{"label", labels_[c]}, {"set", candidates_[c].toJson()}});
  return {{"format", "rasor-auto-chooser"},
          {"version", kVersion},
          {"trained_on", trained_on},
          {"candidates", cands},
          {"features", candidateFeatureNames()},
          {"consensus",
           {{"default", default_},
            {"scale", scale_},
            {"weights", weights_},
            {"delta_lo", delta_lo_},
            {"delta_hi", delta_hi_},
            {"margin", margin_},
            {"ridge", ridge_}}},
          {"scene", scene_ ? scene_->toJson() : nlohmann::json()},
          {"single", single_}};
}

void AutoChooser::save(const std::string& path) const { writeFileAtomic(path, toJson().dump(1) + "\n"); }

AutoChooser AutoChooser::load(const std::string& path) {
  const nlohmann::json j = readJsonFile(path);
  auto need = [&](const char* field) -> const nlohmann::json& {
    if (!j.is_object() || !j.contains(field)) throw FormatError(path, field, "missing in an auto chooser file");
    return j[field];
  };
  if (need("format") != "rasor-auto-chooser") throw FormatError(path, "format", "not an auto chooser file");
  if (need("version") != kVersion)
    throw FormatError(path, "version",
                      "unsupported auto chooser version (this build reads " + std::to_string(kVersion) + "; rebuild it with make auto-chooser)");
  if (need("features") != nlohmann::json(candidateFeatureNames()))
    throw FormatError(path, "features", "the file's features differ from this build's; rebuild it (make auto-chooser)");
  AutoChooser out;
  try {
    out.trained_on = j.value("trained_on", "");
    for (const auto& c : need("candidates")) {
      const auto& set = c.at("set");
      const Segmenter& s = SegmenterRegistry::instance().get(set.at("algorithm").get<std::string>());
      out.candidates_.push_back(ParameterSet::fromJson(set, s.name(), s.schema(), path));
      out.labels_.push_back(c.at("label").get<std::string>());
    }
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(path, "candidates", std::string("malformed auto chooser: ") + e.what());
  }
  try {
    const auto& cons = need("consensus");
    out.default_ = cons.at("default").get<int>();
    out.scale_ = cons.at("scale").get<std::vector<double>>();
    out.weights_ = cons.at("weights").get<std::vector<double>>();
    out.delta_lo_ = cons.at("delta_lo").get<std::vector<double>>();
    out.delta_hi_ = cons.at("delta_hi").get<std::vector<double>>();
    out.margin_ = cons.at("margin").get<double>();
    out.ridge_ = cons.at("ridge").get<double>();
    out.single_ = need("single").get<int>();
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(path, "consensus", std::string("malformed auto chooser: ") + e.what());
  }
  const std::size_t nc = out.candidates_.size(), nf = candidateFeatureNames().size();
  if (nc == 0) throw FormatError(path, "candidates", "no candidate");
  if (out.scale_.size() != nf || out.weights_.size() != nf || out.delta_lo_.size() != nf || out.delta_hi_.size() != nf)
    throw FormatError(path, "consensus", "weights do not match the features");
  for (std::size_t j = 0; j < nf; ++j)
    if (!std::isfinite(out.delta_lo_[j]) || !std::isfinite(out.delta_hi_[j]) || out.delta_lo_[j] > out.delta_hi_[j])
      throw FormatError(path, "consensus.delta_lo", "feature ranges must be finite with delta_lo <= delta_hi");
  for (double v : out.scale_)
    if (!std::isfinite(v) || v <= 0) throw FormatError(path, "consensus.scale", "scales must be finite and positive");
  for (double v : out.weights_)
    if (!std::isfinite(v)) throw FormatError(path, "consensus.weights", "weights must be finite");
  if (!std::isfinite(out.margin_) || out.margin_ < 0) throw FormatError(path, "consensus.margin", "margin must be finite and >= 0");
  if (out.default_ < 0 || out.default_ >= static_cast<int>(nc)) throw FormatError(path, "consensus.default", "no such candidate");
  if (out.single_ < 0 || out.single_ >= static_cast<int>(nc)) throw FormatError(path, "single", "no such candidate");
  const auto& scene = need("scene");
  if (!scene.is_object() || !scene.contains("kind")) throw FormatError(path, "scene", "missing classifier");
  out.scene_ = makeClassifier(scene["kind"].get<std::string>());
  out.scene_->fromJson(scene, path);
  if (out.scene_->candidates() != static_cast<int>(nc)) throw FormatError(path, "scene", "classifier candidates differ");
  return out;
}

std::string AutoChooser::shippedPath() { return resourceRoot() + "/resources/auto/chooser.json"; }

const AutoChooser& AutoChooser::shipped() {
  static std::once_flag once;
  static std::unique_ptr<AutoChooser> chooser;
  static std::string error;
  std::call_once(once, [] {
    try {
      chooser = std::make_unique<AutoChooser>(load(shippedPath()));
    } catch (const Error& e) {
      error = e.what();
    }
  });
  if (!chooser) throw AlgorithmError(shippedPath(), "auto", error + " (rebuild it with `make auto-chooser`)");
  return *chooser;
}

}  // namespace rasor
