// Parameter sweeps: grid expansion and schema validation of experiment definitions, the runner
// and its store on a synthetic tabletop (shared preprocessing, resume, definition mismatch), and
// the analysis (voting, run-off, generic-set choice, combined profile) on hand-made matrices.
#include <QtTest>

#include <cmath>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>

#include "common/synthetic_tabletop.h"
#include "common/testdata.h"
#include "core/common/error.h"
#include "core/experiments/analysis.h"
#include "core/experiments/definition.h"
#include "core/experiments/store.h"
#include "core/experiments/sweep.h"
#include "core/segmentation/segmenter.h"

using namespace rasor;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

/// Message of the rasor::Error `f` throws ("" when none; "wrong type" for other exceptions).
QString errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    return QString("wrong type: ") + e.what();
  }
  return "";
}

ExperimentDefinition parse(const json& j) { return parseExperimentDefinition(j, "def.json", "/tmp"); }

json baseDef() {
  return {{"algorithm", "euclidean"}, {"scenes", json::array({"/tmp"})}, {"grid", json::object()}};
}

/// The 5 x 5 matrix of the voting tests (rows scenes, columns sets); row 3 scores 0 everywhere.
ScoreMatrix votingMatrix() {
  ScoreMatrix m;
  m.scenes = {"a", "b", "c", "d", "e"};
  m.groups = {"g1", "g1", "g2", "g2", "g3"};
  m.sets = {"s0", "s1", "s2", "s3", "s4"};
  m.values = {{0.50, 1.00, 0.50, 0.90, 0.20},
              {0.40, 0.80, 0.80, 0.795, 0.10},
              {0.30, 0.30, 0.90, 0.10, 0.899},
              {0.00, 0.00, 0.00, 0.00, 0.00},
              {0.90, 0.60, 0.50, 0.10, 0.10}};
  m.score = "overlap_f";
  return m;
}

}  // namespace

class TestSweep : public QObject {
  Q_OBJECT
  std::string data_;

 private slots:
  void initTestCase() {
    data_ = test::outputPath("sweep_scenes");
    fs::remove_all(data_);
    fs::create_directories(data_);
    const Scan s = test::syntheticTabletop(0.005f);
    saveLabelledPcd(data_ + "/tabletop1.pcd", *s.cloud, {{"label", &s.gt_labels}});
    saveLabelledPcd(data_ + "/tabletop2.pcd", *s.cloud, {{"label", &s.gt_labels}});
  }

  void gridExpansion() {
    json j = baseDef();
    j["grid"] = {{"cluster_tolerance", {{"min", 0.01}, {"max", 0.03}, {"step", 0.01}}}, {"remove_plane", {true, false}}};
    j["base"] = {{"min_cluster_size", 20}};
    const auto def = parse(j);
    QCOMPARE(def.gridSize(), std::size_t(6));
    const auto sets = expandGrid(def);
    QCOMPARE(sets.size(), std::size_t(6));
    // JSON objects are key-ordered: cluster_tolerance is the first axis, remove_plane varies fastest.
    const double tol[] = {0.01, 0.01, 0.02, 0.02, 0.03, 0.03};
    for (int i = 0; i < 6; ++i) {
      QCOMPARE(sets[i].number("cluster_tolerance"), tol[i]);
      QCOMPARE(sets[i].flag("remove_plane"), i % 2 == 0);
      QCOMPARE(sets[i].integer("min_cluster_size"), 20);  // base applies to every set
      QCOMPARE(QString::fromStdString(sets[i].name()), QString("euclidean-%1").arg(i));
    }
    // Ranges reach their end despite floating-point steps, and no further.
    QCOMPARE(expandRange(0.1, 0.3, 0.1, "", "k").size(), std::size_t(3));
    QCOMPARE(expandRange(0.01, 0.05, 0.01, "", "k").back(), 0.05);
    QCOMPARE(expandRange(1, 2.5, 1, "", "k").size(), std::size_t(2));
    // No grid: one set, the base.
    QCOMPARE(expandGrid(parse(baseDef())).size(), std::size_t(1));
    // Canonical form changes with the grid (resume detection relies on it).
    QVERIFY(def.canonical() != parse(baseDef()).canonical());
  }

  void validationErrors() {
    auto withGrid = [](const json& g) {
      json j = baseDef();
      j["grid"] = g;
      return j;
    };
    QString e = errorOf([&] { parse(withGrid({{"cluster_tol", {0.01}}})); });
    QVERIFY2(e.contains("cluster_tol") && e.contains("known keys") && e.contains("cluster_tolerance"), qPrintable(e));
    e = errorOf([&] { parse(withGrid({{"cluster_tolerance", {0.01, 0.5}}})); });
    QVERIFY2(e.contains("cluster_tolerance") && e.contains("0.5") && e.contains("[0.005, 0.2]"), qPrintable(e));
    e = errorOf([&] { parse(withGrid({{"cluster_tolerance", {{"min", 0.01}, {"max", 0.3}, {"step", 0.1}}}})); });
    QVERIFY2(e.contains("cluster_tolerance") && e.contains("out of range"), qPrintable(e));
    e = errorOf([&] { parse(withGrid({{"min_cluster_size", {10.5}}})); });
    QVERIFY2(e.contains("min_cluster_size") && e.contains("integer"), qPrintable(e));
    e = errorOf([&] { parse(withGrid({{"cluster_tolerance", json::array()}})); });
    QVERIFY2(e.contains("no values"), qPrintable(e));
    e = errorOf([&] { parse(withGrid({{"cluster_tolerance", {0.01, 0.01}}})); });
    QVERIFY2(e.contains("twice"), qPrintable(e));
    e = errorOf([&] { parse(withGrid({{"cluster_tolerance", {{"min", 0.01}, {"max", 0.03}, {"step", 0}}}})); });
    QVERIFY2(e.contains("step"), qPrintable(e));
    json j = baseDef();
    j["base"] = {{"plane_distance", 5}};
    e = errorOf([&] { parse(j); });
    QVERIFY2(e.contains("plane_distance") && e.contains("out of range"), qPrintable(e));
    j = baseDef();
    j["algorithm"] = "nope";
    e = errorOf([&] { parse(j); });
    QVERIFY2(e.contains("nope") && e.contains("cbs"), qPrintable(e));
    j = baseDef();
    j["scores"] = {"recall_at_5"};
    e = errorOf([&] { parse(j); });
    QVERIFY2(e.contains("recall_at_5") && e.contains("overlap_f"), qPrintable(e));
    j = baseDef();
    j["grdi"] = json::object();
    e = errorOf([&] { parse(j); });
    QVERIFY2(e.contains("grdi"), qPrintable(e));
    j = baseDef();
    j.erase("scenes");
    QVERIFY(errorOf([&] { parse(j); }).contains("scenes"));
    j = baseDef();
    j["scans_per_scene"] = -1;
    QVERIFY(errorOf([&] { parse(j); }).contains("scans_per_scene"));
    // Errors name the definition file.
    QVERIFY(errorOf([&] { parse(withGrid({{"bogus", {1}}})); }).contains("def.json"));
  }

  void resolveScenesOfFolderAndGlob() {
    json j = baseDef();
    j["scenes"] = {data_, data_ + "/tabletop2.pcd", data_ + "/table*1.pcd"};
    const auto scenes = resolveScenes(parse(j));
    QCOMPARE(scenes.size(), std::size_t(4));
    QCOMPARE(QString::fromStdString(scenes[0].name), QString("tabletop1"));
    QCOMPARE(QString::fromStdString(scenes[1].name), QString("tabletop2"));
    QCOMPARE(QString::fromStdString(scenes[2].name), QString("tabletop2#2"));  // names stay unique
    QCOMPARE(scenes[0].scans, std::size_t(1));
    j["scenes"] = {data_ + "/nothing*.pcd"};
    QVERIFY(errorOf([&] { resolveScenes(parse(j)); }).contains("matches no scene"));
    j["scenes"] = {data_ + "/missing.pcd"};
    QVERIFY(errorOf([&] { resolveScenes(parse(j)); }).contains("does not exist"));
  }

  void runnerSharesPreprocessingAndResumes() {
    json j = baseDef();
    j["scenes"] = {data_};
    j["grid"] = {{"cluster_tolerance", {0.02, 0.1}}, {"leaf_size", {0.01, 0.02}}};
    j["scores"] = {"overlap_f", "percent75"};
    const auto def = parse(j);
    const std::string out = test::outputPath("sweep_runner");
    fs::remove_all(out);
    SweepOptions o;
    o.out_dir = out;
    o.jobs = 2;
    o.limit = 3;
    std::size_t calls = 0;
    SweepSummary s = runSweep(def, o, [&](const SweepProgress& p) {
      ++calls;
      QVERIFY(p.done <= p.total);
    });
    QCOMPARE(s.progress.total, std::size_t(8));
    QCOMPARE(s.progress.done, std::size_t(3));
    QCOMPARE(calls, std::size_t(3));
    o.limit = 0;
    s = runSweep(def, o);
    QCOMPARE(s.progress.skipped, std::size_t(3));
    QCOMPARE(s.progress.done, std::size_t(5));
    s = runSweep(def, o);
    QCOMPARE(s.progress.done, std::size_t(0));

    // One preprocessing per scan and leaf size in a fresh, uninterrupted run.
    const std::string out2 = test::outputPath("sweep_runner_full");
    fs::remove_all(out2);
    o.out_dir = out2;
    s = runSweep(def, o);
    QCOMPARE(s.preprocess_computed, std::size_t(4));
    QCOMPARE(s.preprocess_shared, std::size_t(4));

    const StoredSweep a = ResultStore::load(out), b = ResultStore::load(out2);
    QCOMPARE(a.results.size(), std::size_t(8));
    QCOMPARE(a.runs, std::size_t(3));
    QCOMPARE(a.score_names, (std::vector<std::string>{"overlap_f", "percent75"}));
    for (std::size_t i = 0; i < 8; ++i) {
      QCOMPARE(a.results[i].set, b.results[i].set);
      QCOMPARE(a.results[i].scan, b.results[i].scan);
      QCOMPARE(a.results[i].scores, b.results[i].scores);
      QCOMPARE(a.results[i].segments, b.results[i].segments);
      QVERIFY(a.results[i].error.empty());
    }
    // Known answer: 2 cm separates the three boxes, 10 cm joins them.
    const ScoreMatrix m = buildScoreMatrix(a, "percent75");
    QCOMPARE(m.rows(), std::size_t(2));
    QCOMPARE(m.values[0][0], 1.0);  // tolerance 0.02, leaf 0.01
    QVERIFY(m.values[0][2] < 0.5);  // tolerance 0.1
    QVERIFY(fs::exists(out + "/definition.json"));
    QVERIFY(fs::exists(out + "/version.txt"));

    // Another definition in the same folder is refused before anything runs.
    j["grid"]["cluster_tolerance"] = {0.03};
    const QString e = errorOf([&] { runSweep(parse(j), o); });
    QVERIFY2(e.contains("different experiment") && e.contains(QString::fromStdString(out2)), qPrintable(e));
    QCOMPARE(ResultStore::load(out2).results.size(), std::size_t(8));
  }

  void votingAndRunoff() {
    const ScoreMatrix m = votingMatrix();
    VoteOptions o;
    o.vote_threshold = 2;
    const VoteResult v = vote(m, o);
    QCOMPARE(v.votes, (std::vector<int>{1, 2, 2, 1, 1}));
    QCOMPARE(v.max_votes, 2);
    QCOMPARE(v.leaders, (std::vector<std::size_t>{1, 2}));
    QCOMPARE(v.candidates, (std::vector<std::size_t>{1, 2}));
    // Run-off between s1 and s2: scenes a, b and e go to s1, b and c to s2.
    QCOMPARE(v.runoff_votes, (std::vector<int>{3, 2}));
    QCOMPARE(v.runoff_winners, (std::vector<std::size_t>{1}));
    // Normalising rows does not change who is within 99 % of a row's best.
    QCOMPARE(vote(normalizeRows(m), o).votes, v.votes);
    // A looser vote fraction adds s3 on scene a (0.9 of 1.0).
    o.vote_fraction = 0.9;
    QCOMPARE(vote(m, o).votes[3], 2);
    // A tied run-off falls back to the mean profile: with scene e removed s1 and s2 tie 2:2 and
    // s2 has the higher mean.
    ScoreMatrix t = m;
    t.values.pop_back(), t.scenes.pop_back(), t.groups.pop_back();
    const VoteResult tv = vote(t, VoteOptions{});
    QCOMPARE(tv.runoff_votes, (std::vector<int>{2, 2}));
    QCOMPARE(tv.runoff_winners, (std::vector<std::size_t>{2, 1}));
  }

  void normalisationAndGenericChoice() {
    const ScoreMatrix n = normalizeRows(votingMatrix());
    QCOMPARE(n.unit, std::string("%"));
    QCOMPARE(n.values[0][0], 50.0);
    QCOMPARE(n.values[3][2], 0.0);  // nothing achieved: no advantage for anyone
    QVERIFY(std::abs(n.values[4][1] - 200.0 / 3) < 1e-9);
    const VoteResult v = vote(n, VoteOptions{});
    GenericOptions g;
    g.max_sets = 2;
    g.cover_percent = 95;
    const GenericSelection sel = chooseGenericSets(n, v, g);
    // s1 and s2 both cover two scenes; s2 has the higher mean profile. Then s1 (scene a) beats s0
    // (scene e) on votes.
    QCOMPARE(sel.chosen, (std::vector<std::size_t>{2, 1}));
    QCOMPARE(sel.covered, std::size_t(3));
    QCOMPARE(sel.covered_by, (std::vector<int>{1, 0, 0, -1, -1}));
    QVERIFY(std::abs(sel.profile[4] - 200.0 / 3) < 1e-9);
    g.max_sets = 5;
    QCOMPARE(chooseGenericSets(n, v, g).chosen, (std::vector<std::size_t>{2, 1, 0}));  // nobody adds scene d
    // Candidates are limited by the vote threshold.
    VoteOptions vo;
    vo.vote_threshold = 2;
    QCOMPARE(chooseGenericSets(n, vote(n, vo), g).chosen, (std::vector<std::size_t>{2, 1}));
    QCOMPARE(n.groupBoundaries(), (std::vector<std::size_t>{2, 4}));
  }

  void scoreMatrixAndCombinedProfile() {
    // Two "algorithms" on the same two scenes of two scans each, built directly as stores.
    const Segmenter& e = SegmenterRegistry::instance().get("euclidean");
    auto sweep = [&](const std::vector<std::vector<double>>& per_set_scan) {
      StoredSweep s;
      s.folder = "mem";
      s.algorithm = "euclidean";
      s.scenes = {{"x", "g", ""}, {"y", "g", ""}};
      s.scans = {{0, 0, "x0"}, {0, 1, "x1"}, {1, 0, "y0"}, {1, 1, "y1"}};
      s.score_names = {"overlap_f"};
      for (std::size_t k = 0; k < per_set_scan.size(); ++k) {
        ParameterSet p = e.defaults();
        p.setName("e-" + std::to_string(k));
        s.sets.push_back(p);
        for (std::size_t c = 0; c < 4; ++c) {
          ExperimentResult r;
          r.set = k, r.scan = c, r.scores = {per_set_scan[k][c]};
          if (std::isnan(r.scores[0])) r.error = "failed";
          s.results.push_back(r);
        }
      }
      return s;
    };
    const StoredSweep a = sweep({{0.8, 0.6, 0.2, 0.2}, {0.1, 0.1, NAN, 0.6}});
    const ScoreMatrix m = buildScoreMatrix(a, "overlap_f");
    QCOMPARE(m.values[0][0], 0.7);
    QCOMPARE(m.values[1][1], 0.3);  // a failed experiment counts as 0
    QVERIFY(errorOf([&] { buildScoreMatrix(a, "percent75"); }).contains("overlap_f"));
    AnalysisOptions o;
    o.generic.max_sets = 1;
    const AlgorithmAnalysis x = analyzeSweep(a, o);
    QCOMPARE(x.generic.chosen, (std::vector<std::size_t>{0}));  // e-0 is best on x, e-1 on y; tie -> mean
    QCOMPARE(QString::fromStdString(x.generic_sets[0].name()), QString("euclidean-generic-1"));
    AlgorithmAnalysis y = analyzeSweep(sweep({{0.5, 0.5, 0.9, 0.9}}), o);
    y.algorithm = "other";
    const CombinedProfile c = combineProfiles({x, y});
    QCOMPARE(c.winner, (std::vector<int>{0, 1}));
    QCOMPARE(c.wins, (std::vector<std::size_t>{1, 1}));
    QVERIFY(std::abs(c.relative[1][0] - 100.0 * 0.5 / 0.7) < 1e-9);
    QCOMPARE(c.relative[1][1], 100.0);
    QCOMPARE(c.best[0][1], 0.2);
    const std::string csv = matrixCsv(m);
    QVERIFY2(csv.rfind("scene,group,e-0,e-1\nx,g,0.7,0.1\n", 0) == 0, csv.c_str());
  }
};

QTEST_APPLESS_MAIN(TestSweep)
#include "tst_sweep.moc"
