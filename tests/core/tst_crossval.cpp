// The leave-one-category-out protocol (core/selection/crossval.h) and auto's chooser
// (core/selection/auto_chooser.h) on hand-made data: folds split by category, fitting never sees
// the held-out fold, the per-fold set is the best on the training folds, the ground-truth-free
// overlap F gives known answers, and chooser files round-trip or fail naming the file.
#include <QtTest>

#include <cmath>
#include <fstream>
#include <set>

#include "common/synthetic_tabletop.h"
#include "common/testdata.h"
#include "core/common/error.h"
#include "core/selection/crossval.h"
#include "core/scoring/evaluate.h"
#include "core/scoring/metrics.h"
#include "core/segmentation/segmenter.h"
#include "core/selection/auto_chooser.h"
#include "core/selection/auto_segmenter.h"

using namespace rasor;

namespace {

/// Four categories of two scans each; pool: cbs defaults and one other cbs set, euclidean.
ProtocolData handMadeData() {
  ProtocolData d;
  const char* cats[] = {"boxes", "stacked", "occluded", "cylindric"};
  for (int c = 0; c < 4; ++c)
    for (int k = 0; k < 2; ++k) d.scans.push_back({std::string(cats[c]) + std::to_string(k), cats[c], "", 0});
  const Segmenter& cbs = SegmenterRegistry::instance().get("cbs");
  ParameterSet a = cbs.defaults(), b = cbs.defaults();
  b.set(cbs.schema(), "leaf_size", 0.012);
  d.pool = {a, b, SegmenterRegistry::instance().get("euclidean").defaults()};
  d.pool_labels = {"cbs", "cbs-b", "euclidean"};
  // Set b is better everywhere except on "occluded", where a is far better: a wins the mean
  // over all scans, but b wins whenever occluded is held out.
  d.scores.assign(3, std::vector<ScanScore>(d.scans.size()));
  for (std::size_t i = 0; i < d.scans.size(); ++i) {
    const bool occ = d.scans[i].category == "occluded";
    d.scores[0][i] = {occ ? 0.95 : 0.80, 0.5};
    d.scores[1][i] = {occ ? 0.20 : 0.85, 0.6};
    d.scores[2][i] = {0.99, 1.0};  // euclidean: a different algorithm, never picked for cbs
  }
  d.auto_candidates = {0, 1};
  for (std::size_t i = 0; i < d.scans.size(); ++i) {
    const std::vector<double> row(candidateFeatureNames().size(), 0.5);
    d.features.push_back({{0u, {row, row}}});
    d.scene.push_back(std::vector<double>(3, double(i)));
  }
  return d;
}

/// Records which scans a fit looked at.
class RecordingMethod : public ProtocolMethod {
 public:
  mutable std::set<std::size_t> seen;
  std::string name() const override { return "recording"; }
  std::unique_ptr<FittedMethod> fit(const FoldTraining& t) const override {
    for (std::size_t i : t.scans()) {
      t.score(0, i);
      seen.insert(i);
    }
    return makeProtocolMethod("cbs")->fit(t);
  }
};

std::vector<std::uint32_t> image(std::initializer_list<std::uint32_t> v) { return std::vector<std::uint32_t>(v); }

}  // namespace

class TestCrossval : public QObject {
  Q_OBJECT
  /// The chooser fitted on `samples` (candidates cbs and sci) keeps candidate 0 on every scan.
  static void expectNeverLeavesCandidate0(const std::vector<ChooserSample>& samples) {
    const Segmenter& cbs = SegmenterRegistry::instance().get("cbs");
    const Segmenter& sci = SegmenterRegistry::instance().get("sci");
    const AutoChooser ch = AutoChooser::fit({cbs.defaults(), sci.defaults()}, {"cbs", "sci"}, samples);
    QCOMPARE(ch.defaultCandidate(), 0);
    QCOMPARE(ch.margin(), AutoChooser::kNeverSwitch);
    for (const auto& s : samples) QCOMPARE(ch.choose("consensus", s.features, s.scene), 0);
  }

 private slots:
  void foldsAreTheCategories() {
    const ProtocolData d = handMadeData();
    const auto folds = foldsByCategory(d.scans, {"boxes", "stacked", "occluded", "cylindric"});
    QCOMPARE(folds.size(), std::size_t(4));
    for (std::size_t k = 0; k < 4; ++k) {
      QCOMPARE(folds[k].size(), std::size_t(2));
      for (std::size_t i : folds[k]) QCOMPARE(QString::fromStdString(d.scans[i].category),
                                              QString::fromStdString(std::vector<std::string>{"boxes", "stacked", "occluded", "cylindric"}[k]));
    }
    // The mOSD split itself: learn0-16, 17-24, 25-32, 33-44.
    std::vector<ProtocolScan> learn;
    for (int i = 0; i < 45; ++i) learn.push_back({"learn" + std::to_string(i), mosdCategory("learn" + std::to_string(i)), "", 0});
    const auto f = foldsByCategory(learn, mosdCategories());
    QCOMPARE(f[0].size(), std::size_t(17));
    QCOMPARE(f[1].front(), std::size_t(17));
    QCOMPARE(f[2].front(), std::size_t(25));
    QCOMPARE(f[3].front(), std::size_t(33));
    QCOMPARE(f[3].back(), std::size_t(44));
  }

  void fittingNeverSeesTheHeldOutFold() {
    const ProtocolData d = handMadeData();
    const auto folds = foldsByCategory(d.scans, {"boxes", "stacked", "occluded", "cylindric"});
    for (std::size_t k = 0; k < folds.size(); ++k) {
      std::vector<std::size_t> training;
      for (std::size_t j = 0; j < folds.size(); ++j)
        if (j != k) training.insert(training.end(), folds[j].begin(), folds[j].end());
      const FoldTraining view(d, training);
      RecordingMethod m;
      m.fit(view);
      for (std::size_t i : folds[k]) QVERIFY(!m.seen.count(i));
      QCOMPARE(m.seen.size(), std::size_t(6));
      // Any access to a held-out scan throws.
      for (std::size_t i : folds[k]) {
        QVERIFY_THROWS_EXCEPTION(Error, view.score(0, i));
        QVERIFY_THROWS_EXCEPTION(Error, view.features(i));
        QVERIFY_THROWS_EXCEPTION(Error, view.scene(i));
        QVERIFY_THROWS_EXCEPTION(Error, view.scan(i));
      }
    }
  }

  void theFoldsSetIsTheBestOnTheTrainingFolds() {
    const ProtocolData d = handMadeData();
    const auto folds = foldsByCategory(d.scans, {"boxes", "stacked", "occluded", "cylindric"});
    const auto method = makeProtocolMethod("cbs");
    for (std::size_t k = 0; k < folds.size(); ++k) {
      std::vector<std::size_t> training;
      for (std::size_t j = 0; j < folds.size(); ++j)
        if (j != k) training.insert(training.end(), folds[j].begin(), folds[j].end());
      const auto fitted = method->fit(FoldTraining(d, training));
      // With occluded in training, a's lead there outweighs b's 0.05 lead elsewhere
      // (mean a = (4*0.80 + 2*0.95)/6 = 0.85 against b's (4*0.85 + 2*0.20)/6 = 0.633);
      // with occluded held out, b wins 0.85 to 0.80.
      const std::string expected = k == 2 ? "cbs-b" : "cbs";
      QCOMPARE(QString::fromStdString(fitted->choice()), QString::fromStdString(expected));
      for (std::size_t i : folds[k]) QCOMPARE(fitted->score(d, i).f, d.scores[k == 2 ? 1 : 0][i].f);
    }
    QVERIFY_THROWS_EXCEPTION(ParameterError, makeProtocolMethod("no-such-method"));
    QVERIFY_THROWS_EXCEPTION(Error, FoldTraining(d, {99}));
  }

  void overlapFKnownAnswers() {
    QCOMPARE(overlapF(image({0, 1, 1, 2, 2}), image({0, 7, 7, 3, 3})), 1.0);  // ids need not agree
    QCOMPARE(overlapF(image({0, 0}), image({0, 0})), 1.0);
    QCOMPARE(overlapF(image({1, 1}), image({0, 0})), 0.0);
    // One object of 4 split into 2 + 2: the best match covers 2 of 4 pixels on both sides:
    // precision 2/4, recall 2/4 -> F 0.5. Symmetric.
    QCOMPARE(overlapF(image({1, 1, 1, 1}), image({1, 1, 2, 2})), 0.5);
    QCOMPARE(overlapF(image({1, 1, 2, 2}), image({1, 1, 1, 1})), 0.5);
    // It agrees with the full UOIS metric.
    const auto a = image({0, 1, 1, 1, 2, 2, 3, 0, 3, 3, 3, 1});
    const auto b = image({0, 1, 1, 2, 2, 2, 2, 0, 3, 3, 0, 1});
    const SegmentationMetrics m = evaluateSegmentation(a, b, 12, 1);
    QVERIFY(std::abs(overlapF(a, b) - m.overlap_f) < 1e-12);
    QVERIFY_THROWS_EXCEPTION(Error, overlapF(image({1}), image({1, 1})));
  }

  void chooserLearnsWhichCandidateToTrust() {
    // Two candidates; the first feature (consensus) tells which one is right on each scan.
    const std::size_t nf = candidateFeatureNames().size();
    std::vector<ChooserSample> samples;
    for (int i = 0; i < 20; ++i) {
      ChooserSample s;
      const bool first_good = i % 3 != 0;
      std::vector<double> good(nf, 0.2), bad(nf, 0.2);
      good[0] = 0.9 + 0.001 * i;
      bad[0] = 0.5;
      s.features = first_good ? std::vector<std::vector<double>>{good, bad} : std::vector<std::vector<double>>{bad, good};
      s.truth_f = first_good ? std::vector<double>{0.95, 0.6} : std::vector<double>{0.6, 0.95};
      s.scene = {double(i % 3), 1.0};
      samples.push_back(s);
    }
    const Segmenter& cbs = SegmenterRegistry::instance().get("cbs");
    const Segmenter& sci = SegmenterRegistry::instance().get("sci");
    const AutoChooser ch = AutoChooser::fit({cbs.defaults(), sci.defaults()}, {"cbs", "sci"}, samples);
    int right = 0;
    for (const auto& s : samples) right += ch.choose("consensus", s.features, s.scene) == (s.truth_f[0] > s.truth_f[1] ? 0 : 1);
    QCOMPARE(right, 20);
    QCOMPARE(ch.choose("single", samples[0].features, samples[0].scene), 0);  // first wins 14 of 20
    QVERIFY_THROWS_EXCEPTION(ParameterError, ch.choose("nope", samples[0].features, samples[0].scene));

    // Round trip, then broken files name the file.
    const std::string path = test::outputPath("chooser-roundtrip.json");
    ch.save(path);
    const AutoChooser back = AutoChooser::load(path);
    for (const auto& s : samples) {
      QCOMPARE(back.choose("consensus", s.features, s.scene), ch.choose("consensus", s.features, s.scene));
      QCOMPARE(back.choose("scene", s.features, s.scene), ch.choose("scene", s.features, s.scene));
    }
    QVERIFY_THROWS_EXCEPTION(IoError, AutoChooser::load(test::outputPath("no-such-chooser.json")));
    const std::string broken = test::outputPath("chooser-broken.json");
    {
      std::ifstream in(path);
      std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      std::ofstream(broken) << text.substr(0, text.size() / 2);
    }
    try {
      AutoChooser::load(broken);
      QFAIL("truncated chooser accepted");
    } catch (const FormatError& e) {
      QVERIFY2(std::string(e.what()).find(broken) != std::string::npos, e.what());
    }
    // Wrong versions (1: the per-candidate-bias format before the default + margin rule) and
    // impossible consensus fields are FormatErrors naming the field.
    auto refused = [&](nlohmann::json j, const char* field) {
      std::ofstream(broken) << j.dump();
      try {
        AutoChooser::load(broken);
        QFAIL(qPrintable(QString("accepted a chooser with a bad ") + field));
      } catch (const FormatError& e) {
        QVERIFY2(std::string(e.what()).find(broken) != std::string::npos, e.what());
        QVERIFY2(QString::fromStdString(e.field()).startsWith(field), e.what());
      }
    };
    for (int v : {1, 2, 99}) {  // 2: no feature ranges
      nlohmann::json j = ch.toJson();
      j["version"] = v;
      refused(j, "version");
    }
    nlohmann::json j = ch.toJson();
    j["consensus"]["default"] = 7;
    refused(j, "consensus.default");
    j = ch.toJson();
    j["consensus"]["margin"] = -0.1;
    refused(j, "consensus.margin");
    j = ch.toJson();
    j["consensus"]["scale"][0] = 0.0;
    refused(j, "consensus.scale");
    j = ch.toJson();
    j["consensus"]["delta_lo"][0] = 5.0;  // above delta_hi
    refused(j, "consensus.delta_lo");
    j = ch.toJson();
    j["consensus"].erase("delta_hi");
    refused(j, "consensus");
    j = ch.toJson();
    j["consensus"].erase("default");
    refused(j, "consensus");
  }

  /// The consensus chooser keeps the candidate that is most often (near) best and leaves it only
  /// where another candidate's predicted gain is clear; ridge and margin come from the inner
  /// leave-one-group-out.
  void consensusKeepsTheDefaultUnlessTheGainIsClear() {
    const std::size_t nf = candidateFeatureNames().size();
    std::vector<ChooserSample> samples;
    for (int i = 0; i < 30; ++i) {
      ChooserSample s;
      const bool rescue = i % 5 == 0;  // candidate 0 fails, and the consensus feature shows it
      std::vector<double> a(nf, 0.5), b(nf, 0.5);
      a[0] = rescue ? 0.40 : 0.90 + 0.001 * (i % 7);
      b[0] = rescue ? 0.95 : 0.85 + 0.001 * (i % 3);
      s.features = {a, b};
      s.truth_f = rescue ? std::vector<double>{0.30, 0.95} : std::vector<double>{0.95, 0.90};
      s.scene = {double(i % 4), 1.0};
      s.group = std::string(1, char('a' + i % 3));
      samples.push_back(s);
    }
    const Segmenter& cbs = SegmenterRegistry::instance().get("cbs");
    const Segmenter& sci = SegmenterRegistry::instance().get("sci");
    const AutoChooser ch = AutoChooser::fit({cbs.defaults(), sci.defaults()}, {"cbs", "sci"}, samples);
    QCOMPARE(ch.defaultCandidate(), 0);  // 24 of 30 votes, although candidate 1 has the better mean
    QCOMPARE(ch.choose("single", samples[0].features, samples[0].scene), 1);
    const auto& rg = AutoChooser::ridgeGrid();
    const auto& mg = AutoChooser::marginGrid();
    QVERIFY(std::find(rg.begin(), rg.end(), ch.ridge()) != rg.end());
    QVERIFY(std::find(mg.begin(), mg.end(), ch.margin()) != mg.end());
    QVERIFY(ch.margin() < AutoChooser::kNeverSwitch);
    for (const auto& s : samples) QCOMPARE(ch.choose("consensus", s.features, s.scene), s.truth_f[0] > s.truth_f[1] ? 0 : 1);
    const std::vector<double> g = ch.predictedGain(samples[0].features);
    QCOMPARE(g[0], 0.0);  // the default's own gain
    QVERIFY(g[1] > ch.predictedGain(samples[1].features)[1]);  // scan 0 is a rescue, scan 1 is not
    // Beyond the feature differences seen in training the prediction stays where the training
    // range ends: a consensus gap ten times any training scan's predicts what the widest did.
    std::vector<std::vector<double>> far = samples[0].features;
    far[0][0] = 0.40;
    far[1][0] = 0.40 + 10 * (0.95 - 0.40);
    QCOMPARE(ch.predictedGain(far)[1], g[1]);

    // Features that tell nothing: every margin ties, and the most conservative (never switch) wins.
    for (auto& s : samples) s.features = {std::vector<double>(nf, 0.5), std::vector<double>(nf, 0.5)};
    const AutoChooser flat = AutoChooser::fit({cbs.defaults(), sci.defaults()}, {"cbs", "sci"}, samples);
    QCOMPARE(flat.margin(), AutoChooser::kNeverSwitch);
    QCOMPARE(flat.ridge(), rg.back());
    for (const auto& s : samples) QCOMPARE(flat.choose("consensus", s.features, s.scene), 0);
    // Deterministic: the same data give the same file.
    QCOMPARE(AutoChooser::fit({cbs.defaults(), sci.defaults()}, {"cbs", "sci"}, samples).toJson().dump(), flat.toJson().dump());
  }

  /// A switching rule that gains on most training groups but loses on one is not taken: the
  /// inner leave-one-group-out keeps only settings that reach the default's F on every group.
  /// Here the rescue pattern of the features is right in groups a and b and wrong in c; the mean
  /// over all groups would favour switching (+2.6 F against -0.7).
  void consensusNeverLosesAnInnerGroup() {
    const std::size_t nf = candidateFeatureNames().size();
    std::vector<ChooserSample> samples;
    for (int i = 0; i < 30; ++i) {
      ChooserSample s;
      const bool pattern = i % 5 == 0;
      s.group = std::string(1, char('a' + i % 3));
      std::vector<double> a(nf, 0.5), b(nf, 0.5);
      a[0] = pattern ? 0.40 : 0.90 + 0.001 * (i % 7);
      b[0] = pattern ? 0.95 : 0.85 + 0.001 * (i % 3);
      s.features = {a, b};
      const bool misleading = pattern && s.group == "c";
      s.truth_f = misleading ? std::vector<double>{0.95, 0.60}
                             : pattern ? std::vector<double>{0.30, 0.95} : std::vector<double>{0.95, 0.90};
      s.scene = {double(i % 4), 1.0};
      samples.push_back(s);
    }
    expectNeverLeavesCandidate0(samples);
  }

  /// The inner folds judge leaving the chooser's own default. Candidate 0 wins groups b and c and
  /// is the default; candidate 1 wins group a (12 scans), so a vote on a and one other group
  /// makes candidate 1 the inner default, and leaving it for candidate 0 pays there. But leaving
  /// candidate 0 on the features' word, learnt from a, loses on a quarter of b's and c's scans,
  /// where the features promise candidate 1 and it is far worse: fitted without b, the rule
  /// switches on b's and loses. So the chooser never switches (an inner vote's default gave
  /// margin 0.005 and switched on those scans).
  void consensusJudgesLeavingItsOwnDefault() {
    const std::size_t nf = candidateFeatureNames().size();
    std::vector<ChooserSample> samples;
    for (int i = 0; i < 28; ++i) {
      ChooserSample s;
      s.group = i < 12 ? "a" : i < 20 ? "b" : "c";
      std::vector<double> a(nf, 0.5), b(nf, 0.5);
      const bool misleading = s.group != "a" && i % 4 == 0;
      if (s.group == "a") {
        s.truth_f = {0.70 + 0.002 * (i % 5), 0.95};
      } else {
        s.truth_f = misleading ? std::vector<double>{0.95, 0.60} : std::vector<double>{0.95, 0.93 - 0.002 * (i % 3)};
      }
      a[0] = s.truth_f[0];
      b[0] = misleading ? 0.95 + 0.25 : s.truth_f[1];
      s.features = {a, b};
      s.scene = {double(i % 4), 1.0};
      samples.push_back(s);
    }
    expectNeverLeavesCandidate0(samples);
  }

  /// auto with a given chooser returns exactly one of its candidates' segmentations, and the
  /// candidates share one preprocessing.
  void autoReturnsTheChosenCandidate() {
    const Scan scan = test::syntheticTabletop();
    const Segmenter& cbs = SegmenterRegistry::instance().get("cbs");
    const Segmenter& eu = SegmenterRegistry::instance().get("euclidean");
    const std::vector<ParameterSet> sets = {cbs.defaults(), eu.defaults()};
    const CandidateRun run = runCandidates(scan, sets);
    QCOMPARE(run.segmentations.size(), std::size_t(2));
    QCOMPARE(run.features.size(), std::size_t(2));
    for (int c = 0; c < 2; ++c) {
      QVERIFY(run.segmentations[c].labels == SegmenterRegistry::instance().get(sets[c].algorithm()).segment(scan, sets[c]).labels);
    }
    std::vector<ChooserSample> samples(4);
    for (int i = 0; i < 4; ++i) {
      samples[i].features = run.features;
      samples[i].scene = {double(i)};
      samples[i].truth_f = {0.2, 0.9};  // euclidean always right
    }
    auto ch = std::make_shared<AutoChooser>(AutoChooser::fit(sets, {"cbs", "euclidean"}, samples));
    const AutoSegmenter a(ch);
    const Segmentation s = a.segment(scan, a.defaults());
    QVERIFY(s.labels == run.segmentations[1].labels);
    QVERIFY(!s.diagnostics.notes.empty());
    QVERIFY(QString::fromStdString(s.diagnostics.notes.back()).contains("euclidean"));
  }
};

QTEST_APPLESS_MAIN(TestCrossval)
#include "tst_crossval.moc"
