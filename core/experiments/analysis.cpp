#include "core/experiments/analysis.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>

#include "core/common/atomic_file.h"
#include "core/common/error.h"

namespace rasor {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::vector<std::size_t> boundaries(const std::vector<std::string>& groups) {
  std::vector<std::size_t> out;
  for (std::size_t r = 1; r < groups.size(); ++r)
    if (groups[r] != groups[r - 1]) out.push_back(r);
  return out;
}

double rowMax(const std::vector<double>& row) {
  double m = NAN;
  for (double v : row)
    if (std::isfinite(v) && !(v <= m)) m = v;
  return m;
}

double meanFinite(const std::vector<double>& v) {
  double s = 0;
  std::size_t n = 0;
  for (double x : v)
    if (std::isfinite(x)) s += x, ++n;
  return n ? s / n : 0;
}

json numberOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

}  // namespace

std::vector<double> ScoreMatrix::column(std::size_t c) const {
  std::vector<double> out;
  out.reserve(rows());
  for (const auto& row : values) out.push_back(row[c]);
  return out;
}

std::vector<std::size_t> ScoreMatrix::groupBoundaries() const { return boundaries(groups); }
std::vector<std::size_t> CombinedProfile::groupBoundaries() const { return boundaries(groups); }

ScoreMatrix buildScoreMatrix(const StoredSweep& sweep, const std::string& score) {
  const auto it = std::find(sweep.score_names.begin(), sweep.score_names.end(), score);
  if (it == sweep.score_names.end()) {
    std::string known;
    for (const auto& s : sweep.score_names) known += (known.empty() ? "" : ", ") + s;
    throw Error(sweep.folder, "score", "the sweep did not record '" + score + "'; it has: " + known);
  }
  const std::size_t k = static_cast<std::size_t>(it - sweep.score_names.begin());
  ScoreMatrix m;
  m.score = score;
  for (const auto& s : sweep.scenes) {
    m.scenes.push_back(s.name);
    m.groups.push_back(s.group);
  }
  for (const auto& s : sweep.sets) m.sets.push_back(s.name());
  std::vector<std::vector<double>> sum(m.rows(), std::vector<double>(m.cols(), 0.0));
  std::vector<std::vector<int>> n(m.rows(), std::vector<int>(m.cols(), 0));
  for (const auto& r : sweep.results) {
    const std::size_t row = sweep.scans[r.scan].scene;
    const double v = r.error.empty() && std::isfinite(r.scores[k]) ? r.scores[k] : 0.0;
    sum[row][r.set] += v;
    ++n[row][r.set];
  }
  m.values.assign(m.rows(), std::vector<double>(m.cols(), NAN));
  for (std::size_t r = 0; r < m.rows(); ++r)
    for (std::size_t c = 0; c < m.cols(); ++c)
      if (n[r][c] > 0) m.values[r][c] = sum[r][c] / n[r][c];
  return m;
}

ScoreMatrix normalizeRows(const ScoreMatrix& m) {
  ScoreMatrix out = m;
  out.unit = "%";
  for (auto& row : out.values) {
    const double mx = rowMax(row);
    for (double& v : row) {
      if (!std::isfinite(v)) continue;
      v = mx > 0 ? 100.0 * v / mx : 0.0;
    }
  }
  return out;
}

VoteResult vote(const ScoreMatrix& m, const VoteOptions& o) {
  VoteResult r;
  r.votes.assign(m.cols(), 0);
  r.gets.assign(m.rows(), std::vector<char>(m.cols(), 0));
  for (std::size_t row = 0; row < m.rows(); ++row) {
    const double mx = rowMax(m.values[row]);
    if (!(mx > 0)) continue;
    for (std::size_t c = 0; c < m.cols(); ++c)
      if (std::isfinite(m.values[row][c]) && m.values[row][c] >= o.vote_fraction * mx) {
        r.gets[row][c] = 1;
        ++r.votes[c];
      }
  }
  r.max_votes = r.votes.empty() ? 0 : *std::max_element(r.votes.begin(), r.votes.end());
  for (std::size_t c = 0; c < m.cols(); ++c) {
    if (r.votes[c] >= o.vote_threshold) r.candidates.push_back(c);
    if (r.votes[c] == r.max_votes && r.max_votes > 0) r.leaders.push_back(c);
  }
  std::stable_sort(r.candidates.begin(), r.candidates.end(),
                   [&](std::size_t a, std::size_t b) { return r.votes[a] > r.votes[b]; });

  // Run-off among the tied leaders: each scene votes again, now comparing the leaders only, so
  // scenes that no leader won in the first round decide between them.
  r.runoff_votes.assign(r.leaders.size(), 0);
  for (std::size_t row = 0; row < m.rows(); ++row) {
    double mx = NAN;
    for (std::size_t c : r.leaders)
      if (std::isfinite(m.values[row][c]) && !(m.values[row][c] <= mx)) mx = m.values[row][c];
    if (!(mx > 0)) continue;
    for (std::size_t i = 0; i < r.leaders.size(); ++i) {
      const double v = m.values[row][r.leaders[i]];
      if (std::isfinite(v) && v >= o.runoff_fraction * mx) ++r.runoff_votes[i];
    }
  }
  std::vector<std::size_t> order(r.leaders.size());
  std::iota(order.begin(), order.end(), 0);
  std::vector<double> mean(m.cols());
  for (std::size_t c = 0; c < m.cols(); ++c) mean[c] = meanFinite(m.column(c));
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (r.runoff_votes[a] != r.runoff_votes[b]) return r.runoff_votes[a] > r.runoff_votes[b];
    const double ma = mean[r.leaders[a]], mb = mean[r.leaders[b]];
    if (ma != mb) return ma > mb;
    return r.leaders[a] < r.leaders[b];
  });
  if (!order.empty()) {
    const int top = r.runoff_votes[order.front()];
    for (std::size_t i : order)
      if (r.runoff_votes[i] == top) r.runoff_winners.push_back(r.leaders[i]);
  }
  return r;
}

GenericSelection chooseGenericSets(const ScoreMatrix& normalized, const VoteResult& votes, const GenericOptions& o) {
  GenericSelection g;
  const std::size_t rows = normalized.rows();
  g.covered_by.assign(rows, -1);
  g.best_chosen.assign(rows, -1);
  g.profile.assign(rows, 0.0);
  std::vector<double> mean(normalized.cols());
  for (std::size_t c = 0; c < normalized.cols(); ++c) mean[c] = meanFinite(normalized.column(c));
  auto covers = [&](std::size_t row, std::size_t c) {
    const double v = normalized.values[row][c];
    return std::isfinite(v) && v >= o.cover_percent && v > 0;
  };
  std::vector<char> covered(rows, 0), used(normalized.cols(), 0);
  while (g.chosen.size() < o.max_sets) {
    long best = -1;
    std::size_t best_gain = 0;
    for (std::size_t c : votes.candidates) {
      if (used[c]) continue;
      std::size_t gain = 0;
      for (std::size_t row = 0; row < rows; ++row)
        if (!covered[row] && covers(row, c)) ++gain;
      if (gain == 0) continue;
      const bool better = best < 0 || gain > best_gain ||
                          (gain == best_gain && (votes.votes[c] > votes.votes[best] ||
                                                 (votes.votes[c] == votes.votes[best] && mean[c] > mean[best])));
      if (better) {
        best = static_cast<long>(c);
        best_gain = gain;
      }
    }
    if (best < 0) break;
    used[best] = 1;
    g.chosen.push_back(static_cast<std::size_t>(best));
    for (std::size_t row = 0; row < rows; ++row)
      if (covers(row, best)) covered[row] = 1;
  }
  for (std::size_t row = 0; row < rows; ++row) {
    for (std::size_t k = 0; k < g.chosen.size(); ++k) {
      const double v = normalized.values[row][g.chosen[k]];
      if (std::isfinite(v) && (g.best_chosen[row] < 0 || v > g.profile[row])) {
        g.profile[row] = v;
        g.best_chosen[row] = static_cast<int>(k);
      }
    }
    if (g.best_chosen[row] >= 0 && covers(row, g.chosen[g.best_chosen[row]])) {
      g.covered_by[row] = g.best_chosen[row];
      ++g.covered;
    }
  }
  return g;
}

AlgorithmAnalysis analyzeSweep(const StoredSweep& sweep, const AnalysisOptions& o) {
  if (sweep.score_names.empty()) throw Error(sweep.folder, "scores", "the store records no score");
  AlgorithmAnalysis a;
  a.folder = sweep.folder;
  a.algorithm = sweep.algorithm;
  a.name = sweep.name;
  a.version = sweep.version;
  a.experiments = sweep.results.size();
  a.expected = sweep.sets.size() * sweep.scans.size();
  a.sets = sweep.sets;
  a.matrix = buildScoreMatrix(sweep, o.score.empty() ? sweep.score_names.front() : o.score);
  a.normalized = normalizeRows(a.matrix);
  a.votes = vote(a.normalized, o.vote);
  a.generic = chooseGenericSets(a.normalized, a.votes, o.generic);
  for (std::size_t k = 0; k < a.generic.chosen.size(); ++k) {
    ParameterSet s = sweep.sets[a.generic.chosen[k]];
    s.setName(a.algorithm + "-generic-" + std::to_string(k + 1));
    a.generic_sets.push_back(std::move(s));
  }
  double ms = 0;
  for (const auto& r : sweep.results) ms += r.total_ms;
  a.mean_ms = sweep.results.empty() ? 0 : ms / sweep.results.size();
  return a;
}

CombinedProfile combineProfiles(const std::vector<AlgorithmAnalysis>& analyses) {
  if (analyses.empty()) throw Error("", "analyze", "no results to combine");
  CombinedProfile c;
  c.score = analyses.front().matrix.score;
  for (const auto& a : analyses) {
    if (a.matrix.score != c.score)
      throw Error(a.folder, "score", "cannot combine '" + a.matrix.score + "' with '" + c.score + "' of another folder");
    c.algorithms.push_back(a.algorithm);
  }
  // Rows: scenes of the first analysis present in all.
  std::vector<std::vector<long>> row_of(analyses.size());
  const auto& first = analyses.front().matrix;
  for (std::size_t r = 0; r < first.rows(); ++r) {
    std::vector<long> idx;
    for (const auto& a : analyses) {
      const auto it = std::find(a.matrix.scenes.begin(), a.matrix.scenes.end(), first.scenes[r]);
      idx.push_back(it == a.matrix.scenes.end() ? -1 : static_cast<long>(it - a.matrix.scenes.begin()));
    }
    if (std::find(idx.begin(), idx.end(), -1L) != idx.end()) continue;
    c.scenes.push_back(first.scenes[r]);
    c.groups.push_back(first.groups[r]);
    for (std::size_t a = 0; a < analyses.size(); ++a) row_of[a].push_back(idx[a]);
  }
  if (c.scenes.empty()) throw Error(analyses.back().folder, "scenes", "the results folders share no scene");
  const std::size_t rows = c.scenes.size();
  c.best.assign(analyses.size(), std::vector<double>(rows, 0.0));
  c.best_set.assign(analyses.size(), std::vector<std::string>(rows));
  c.relative.assign(analyses.size(), std::vector<double>(rows, 0.0));
  c.winner.assign(rows, -1);
  c.wins.assign(analyses.size(), 0);
  for (std::size_t a = 0; a < analyses.size(); ++a) {
    const auto& an = analyses[a];
    for (std::size_t r = 0; r < rows; ++r) {
      double best = NAN;
      for (std::size_t k = 0; k < an.generic.chosen.size(); ++k) {
        const double v = an.matrix.values[row_of[a][r]][an.generic.chosen[k]];
        if (std::isfinite(v) && !(v <= best)) {
          best = v;
          c.best_set[a][r] = an.generic_sets[k].name();
        }
      }
      c.best[a][r] = std::isfinite(best) ? best : 0.0;
    }
  }
  for (std::size_t r = 0; r < rows; ++r) {
    double mx = 0;
    for (std::size_t a = 0; a < analyses.size(); ++a)
      if (c.best[a][r] > mx) {
        mx = c.best[a][r];
        c.winner[r] = static_cast<int>(a);
      }
    for (std::size_t a = 0; a < analyses.size(); ++a) c.relative[a][r] = mx > 0 ? 100.0 * c.best[a][r] / mx : 0.0;
    if (c.winner[r] >= 0) ++c.wins[c.winner[r]];
  }
  return c;
}

std::string matrixCsv(const ScoreMatrix& m) {
  auto quote = [](const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
    return q + "\"";
  };
  std::ostringstream os;
  os.precision(6);
  os << "scene,group";
  for (const auto& s : m.sets) os << "," << quote(s);
  os << "\n";
  for (std::size_t r = 0; r < m.rows(); ++r) {
    os << quote(m.scenes[r]) << "," << quote(m.groups[r]);
    for (double v : m.values[r]) {
      os << ",";
      if (std::isfinite(v)) os << v;
    }
    os << "\n";
  }
  return os.str();
}

json toJson(const ScoreMatrix& m) {
  json rows = json::array();
  for (const auto& row : m.values) {
    json r = json::array();
    for (double v : row) r.push_back(numberOrNull(v));
    rows.push_back(r);
  }
  return {{"score", m.score}, {"unit", m.unit}, {"scenes", m.scenes}, {"groups", m.groups}, {"sets", m.sets}, {"values", rows}};
}

json toJson(const AlgorithmAnalysis& a) {
  json sets = json::array();
  for (const auto& s : a.sets) sets.push_back(s.toJson());
  json generic = json::array();
  for (std::size_t k = 0; k < a.generic_sets.size(); ++k) {
    std::size_t covered = 0;
    for (int c : a.generic.covered_by) covered += c == static_cast<int>(k);
    generic.push_back({{"name", a.generic_sets[k].name()}, {"set", a.sets[a.generic.chosen[k]].name()},
                       {"votes", a.votes.votes[a.generic.chosen[k]]}, {"scenes_covered", covered},
                       {"params", a.generic_sets[k].toJson()["params"]}});
  }
  json leaders = json::array(), winners = json::array(), candidates = json::array();
  for (auto c : a.votes.leaders) leaders.push_back(a.sets[c].name());
  for (auto c : a.votes.runoff_winners) winners.push_back(a.sets[c].name());
  for (auto c : a.votes.candidates) candidates.push_back(a.sets[c].name());
  json profile = json::array();
  for (double v : a.generic.profile) profile.push_back(v);
  return {{"folder", a.folder},
          {"algorithm", a.algorithm},
          {"name", a.name},
          {"version", a.version},
          {"experiments", a.experiments},
          {"expected_experiments", a.expected},
          {"mean_segmentation_ms", a.mean_ms},
          {"sets", sets},
          {"matrix", toJson(a.matrix)},
          {"normalized", toJson(a.normalized)},
          {"votes", {{"per_set", a.votes.votes},
                     {"max", a.votes.max_votes},
                     {"candidates", candidates},
                     {"leaders", leaders},
                     {"runoff_votes", a.votes.runoff_votes},
                     {"runoff_winners", winners}}},
          {"generic", {{"sets", generic},
                       {"covered_scenes", a.generic.covered},
                       {"scenes", a.matrix.rows()},
                       {"covered_by", a.generic.covered_by},
                       {"combined_profile_percent", profile}}}};
}

json toJson(const CombinedProfile& c) {
  json per_alg = json::array();
  for (std::size_t a = 0; a < c.algorithms.size(); ++a)
    per_alg.push_back({{"algorithm", c.algorithms[a]}, {"best", c.best[a]}, {"best_set", c.best_set[a]},
                       {"relative_percent", c.relative[a]}, {"wins", c.wins[a]}});
  json winners = json::array();
  for (int w : c.winner) winners.push_back(w >= 0 ? json(c.algorithms[w]) : json(nullptr));
  return {{"score", c.score}, {"scenes", c.scenes}, {"groups", c.groups}, {"algorithms", per_alg}, {"winner", winners}};
}

std::vector<std::string> writeGenericSets(const AlgorithmAnalysis& a, const std::string& folder) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw IoError(folder, "", "cannot create folder: " + ec.message());
  std::vector<std::string> paths;
  for (std::size_t k = 0; k < a.generic_sets.size(); ++k) {
    std::size_t covered = 0;
    for (int c : a.generic.covered_by) covered += c == static_cast<int>(k);
    json j = a.generic_sets[k].toJson();
    std::ostringstream d;
    d << "Generic set " << k + 1 << " of " << a.generic_sets.size() << " chosen by rasor-cli analyze from sweep '" << a.name
      << "' (" << a.sets[a.generic.chosen[k]].name() << ", " << a.votes.votes[a.generic.chosen[k]] << " of "
      << a.matrix.rows() << " scene votes, best chosen set on " << covered << " scenes; score " << a.matrix.score << ").";
    j["description"] = d.str();
    const fs::path path = fs::path(folder) / (a.generic_sets[k].name() + ".json");
    writeFileAtomic(path.string(), j.dump(2) + "\n");
    paths.push_back(path.string());
  }
  return paths;
}

}  // namespace rasor
