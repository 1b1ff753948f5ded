#pragma once
/// Analysis of sweep results (thesis 4.2.3 and 4.3.1): the score matrix (rows scenes, columns
/// parameter sets, mean over the scans of a scene), row normalisation into performance profiles,
/// voting for generic parameter sets with a run-off among tied leaders, a greedy choice of a few
/// generic sets that cover most scenes, and the combined profile of several algorithms.
#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
#include <vector>

#include "core/experiments/store.h"
#include "core/params/schema.h"

namespace rasor {

/// Rows = scenes, columns = parameter sets.
struct ScoreMatrix {
  std::vector<std::string> scenes;  ///< row names
  std::vector<std::string> groups;  ///< scene group per row (profile boundaries)
  std::vector<std::string> sets;    ///< column names
  /// values[row][col]; NaN where no scan of the scene has a result for the set yet.
  std::vector<std::vector<double>> values;
  std::string score;  ///< score name
  std::string unit;   ///< "" for absolute scores, "%" for normalised matrices

  std::size_t rows() const { return scenes.size(); }
  std::size_t cols() const { return sets.size(); }
  /// Column `c`: the performance profile of set c over the scenes.
  std::vector<double> column(std::size_t c) const;
  /// Row indices where the group changes (first row of each group after the first).
  std::vector<std::size_t> groupBoundaries() const;
};

/// Mean of `score` over the scans of each scene. Failed experiments (segmenter or score threw)
/// count as 0, because a set that crashes is not generic. Throws Error naming the folder when the
/// store does not record `score`.
ScoreMatrix buildScoreMatrix(const StoredSweep& sweep, const std::string& score);

/// Each row in percent of its maximum (0..100). A row whose maximum is <= 0 (no set achieves
/// anything on the scene) becomes all 0, so it gives no set an advantage; NaN stays NaN.
ScoreMatrix normalizeRows(const ScoreMatrix& m);

struct VoteOptions {
  /// A set gets a scene's vote when its score is at least this fraction of the row maximum.
  double vote_fraction = 0.99;
  /// Sets with fewer votes are not candidates for the generic choice (0 = every set).
  int vote_threshold = 0;
  /// Run-off: among the tied leaders, a leader gets a scene's vote when it scores at least this
  /// fraction of the best leader on that scene.
  double runoff_fraction = 0.99;
};

struct VoteResult {
  std::vector<int> votes;              ///< per set
  std::vector<std::vector<char>> gets; ///< gets[row][col]: set col got scene row's vote
  int max_votes = 0;
  std::vector<std::size_t> candidates; ///< sets with votes >= vote_threshold, most votes first
  std::vector<std::size_t> leaders;    ///< sets tied at max_votes (by index)
  std::vector<int> runoff_votes;       ///< per leader (same order as `leaders`)
  /// Leaders with the most run-off votes; a further tie is broken by the higher mean profile,
  /// then the lower index, so `runoff_winners.front()` is the single overall winner.
  std::vector<std::size_t> runoff_winners;
};

/// Votes on a (raw or normalised) matrix; rows whose maximum is <= 0 or NaN vote for nobody.
VoteResult vote(const ScoreMatrix& m, const VoteOptions& options);

struct GenericOptions {
  std::size_t max_sets = 3;     ///< at most this many generic sets
  double cover_percent = 95;    ///< a scene is covered when a chosen set reaches this % of its best
};

struct GenericSelection {
  std::vector<std::size_t> chosen;   ///< set indices in the order picked
  std::vector<int> covered_by;       ///< per row: position in `chosen` of the best chosen set covering it, -1 = not covered
  std::vector<int> best_chosen;      ///< per row: position in `chosen` of the best chosen set (-1 when none chosen)
  std::size_t covered = 0;           ///< rows covered
  std::vector<double> profile;       ///< per row: best normalised score among the chosen sets (%)
};

/// Greedy set cover on a normalised matrix: repeatedly picks the candidate covering the most
/// scenes not yet covered (ties: more votes, then higher mean profile, then lower index) until
/// `max_sets` are chosen or no candidate adds a scene.
GenericSelection chooseGenericSets(const ScoreMatrix& normalized, const VoteResult& votes, const GenericOptions& options);

struct AnalysisOptions {
  std::string score;  ///< "" = the first score of the store
  VoteOptions vote;
  GenericOptions generic;
};

/// Everything the analysis derives from one results store.
struct AlgorithmAnalysis {
  std::string folder, algorithm, name, version;
  std::size_t experiments = 0, expected = 0;  ///< results present / (sets x scans)
  ScoreMatrix matrix, normalized;
  VoteResult votes;
  GenericSelection generic;
  std::vector<ParameterSet> sets;          ///< all sets of the sweep (column order)
  std::vector<ParameterSet> generic_sets;  ///< chosen, named "<algorithm>-generic-<k>"
  double mean_ms = 0;  ///< mean segmentation time per experiment
};

AlgorithmAnalysis analyzeSweep(const StoredSweep& sweep, const AnalysisOptions& options);

/// Per scene: the best generic set of each algorithm and the winner (thesis Figure 4.10). Scenes
/// are those of the first analysis that every other analysis has too (matched by name).
struct CombinedProfile {
  std::vector<std::string> scenes, groups, algorithms;
  std::vector<std::vector<double>> best;      ///< best[a][row]: best absolute score of a's generic sets
  std::vector<std::vector<std::string>> best_set;  ///< name of that set
  std::vector<std::vector<double>> relative;  ///< best[a][row] in % of the row's best over algorithms
  std::vector<int> winner;                    ///< per row: algorithm index, -1 when all score 0
  std::vector<std::size_t> wins;              ///< per algorithm: rows won
  std::string score;
  std::vector<std::size_t> groupBoundaries() const;
};

/// Throws Error when the analyses use different scores or share no scene.
CombinedProfile combineProfiles(const std::vector<AlgorithmAnalysis>& analyses);

/// CSV: header "scene,group,<set names...>", one row per scene; NaN written as empty.
std::string matrixCsv(const ScoreMatrix& m);
nlohmann::json toJson(const ScoreMatrix& m);
nlohmann::json toJson(const AlgorithmAnalysis& a);
nlohmann::json toJson(const CombinedProfile& c);

/// Writes the generic sets as parameter-set files "<name>.json" (loadable by
/// loadParameterSetFile) with a description of what they cover; returns the paths.
std::vector<std::string> writeGenericSets(const AlgorithmAnalysis& a, const std::string& folder);

}  // namespace rasor
