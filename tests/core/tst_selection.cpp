// Automatic algorithm selection: known answers for both classifier kinds, leave-one-out on a
// hand-made training set, the scene description on generated scenes and bad input, and the
// selector file's round trip and its errors.
#include <QtTest>

#include <cmath>
#include <fstream>
#include <random>

#include "core/common/build_info.h"
#include "common/selector_data.h"
#include "common/testdata.h"
#include "core/common/error.h"
#include "core/common/json.h"
#include "core/io/scene.h"
#include "core/segmentation/segmenter.h"
#include "core/selection/selector.h"

using namespace rasor;

namespace {

/// Two well separated blobs in 3-D: class 0 around (0, 0, 0), class 1 around (5, 5, 5), with
/// features on very different scales (standardisation must cope).
/// Scores: the blob's own candidate 0.9, the other 0.6.
void blobs(std::vector<std::vector<double>>& x, std::vector<std::vector<double>>& y) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 0.5);
  for (int i = 0; i < 20; ++i) {
    const int c = i % 2;
    x.push_back({5.0 * c + n(rng), 1000.0 * (5.0 * c + n(rng)), 0.001 * (5.0 * c + n(rng))});
    y.push_back(c ? std::vector<double>{0.6, 0.9} : std::vector<double>{0.9, 0.6});
  }
}

using test::namedDefaults;

/// Six scenes, one feature: negative ones are won by candidate 0, positive ones by candidate 1;
/// candidate 0 has the better mean, so it is the best single candidate.
SelectorData handMade() {
  return test::selectorData({namedDefaults("cbs", "cbs-generic-1"), namedDefaults("sci", "sci-generic-1")},
                            {{"a", {-3.0}, {0.9, 0.5}},
                             {"a", {-2.0}, {0.95, 0.4}},
                             {"a", {-1.0}, {0.9, 0.6}},
                             {"b", {1.0}, {0.6, 0.8}},
                             {"b", {2.0}, {0.7, 0.75}},
                             {"b", {3.0}, {0.8, 0.85}}});
}

}  // namespace

class TestSelection : public QObject {
  Q_OBJECT
 private slots:
  void classifiersSeparateBlobs() {
    std::vector<std::vector<double>> x, y;
    blobs(x, y);
    for (const auto& kind : {"knn", "centroid"}) {
      auto c = makeClassifier(kind, 3);
      c->train(x, y);
      QCOMPARE(c->predict({0.2, -100.0, 0.0}), 0);
      QCOMPARE(c->predict({4.8, 5100.0, 0.005}), 1);
      // Round trip through JSON predicts the same.
      auto d = makeClassifier(kind, 1);
      d->fromJson(c->toJson(), "test");
      QCOMPARE(d->kind(), c->kind());
      for (const auto& r : x) QCOMPARE(d->predict(r), c->predict(r));
      QVERIFY_THROWS_EXCEPTION(ParameterError, c->predict({1.0, 2.0}));
    }
    // The baseline ignores the scene: candidate 0 and 1 tie on the mean, the lower index wins;
    // tilt the scores and it follows the better mean.
    auto single = makeClassifier("single");
    single->train(x, y);
    QCOMPARE(single->predict({4.8, 5100.0, 0.005}), 0);
    y[1] = {0.0, 0.9};
    single->train(x, y);
    QCOMPARE(single->predict({0.0, 0.0, 0.0}), 1);
    QCOMPARE(single->candidates(), 2);
    QVERIFY_THROWS_EXCEPTION(ParameterError, makeClassifier("perceptron"));
    auto c = makeClassifier("knn");
    QVERIFY_THROWS_EXCEPTION(ParameterError, c->train({}, {}));
    QVERIFY_THROWS_EXCEPTION(ParameterError, c->train({{1.0, 2.0}, {1.0}}, {{0.5}, {0.5}}));
    QVERIFY_THROWS_EXCEPTION(ParameterError, c->train({{1.0}, {2.0}}, {{0.5, 0.2}, {0.5}}));
    QVERIFY_THROWS_EXCEPTION(FormatError, c->fromJson(nlohmann::json{{"kind", "knn"}}, "file.json"));
  }

  void leaveOneOutBeatsTheBestSingleSet() {
    const SelectorData d = handMade();
    QCOMPARE(d.scenes[0].best(), 0);
    QCOMPARE(d.scenes[5].best(), 1);
    const SelectorEvaluation e = leaveOneOut(d, "knn", 1);
    QCOMPARE(e.chosen, (std::vector<int>{0, 0, 0, 1, 1, 1}));
    QVERIFY(std::fabs(e.mean_oracle - (0.9 + 0.95 + 0.9 + 0.8 + 0.75 + 0.85) / 6) < 1e-12);
    QVERIFY(std::fabs(e.mean_chosen - e.mean_oracle) < 1e-12);
    QVERIFY(std::fabs(e.mean_best_single - (0.9 + 0.95 + 0.9 + 0.6 + 0.7 + 0.8) / 6) < 1e-12);
    QVERIFY(e.best_single.find("cbs-generic-1") != std::string::npos);
    QCOMPARE(e.hit_rate, 1.0);
    const auto j = e.toJson(d);
    QCOMPARE(j["scenes"].size(), std::size_t(6));
    QCOMPARE(j["scenes"][4]["chosen"].get<std::string>(), std::string("sci-generic-1"));
  }

  void sceneDescriptionOfGeneratedScenes() {
    const std::string root = rasor::sourceDir();
    const SceneFeatures shelf = describeScene(openScene(root + "/scenes/shelf/shelf-1.json").scan(0));
    const SceneFeatures table = describeScene(openScene(root + "/scenes/tabletop/tabletop-1.json").scan(0));
    QCOMPARE(shelf.values.size(), SceneFeatures::names().size());
    for (const auto* f : {&shelf, &table})
      for (double v : f->values) QVERIFY(std::isfinite(v));
    const auto idx = [](const char* name) {
      const auto& n = SceneFeatures::names();
      return static_cast<std::size_t>(std::find_if(n.begin(), n.end(), [&](const std::string& s) { return s.rfind(name, 0) == 0; }) - n.begin());
    };
    qInfo("support levels: shelf %.0f, tabletop %.0f; dominant plane %.2f / %.2f; object clusters %.2f / %.2f",
          shelf.values[idx("support levels")], table.values[idx("support levels")], shelf.values[idx("dominant")],
          table.values[idx("dominant")], shelf.values[idx("object clusters")], table.values[idx("object clusters")]);
    for (std::size_t i = 0; i < table.values.size(); ++i)
      qInfo("  %-55s shelf %8.3f  tabletop %8.3f", SceneFeatures::names()[i].c_str(), shelf.values[i], table.values[i]);
    QVERIFY(table.values[idx("support levels")] >= 1);
    QVERIFY(shelf.values[idx("support levels")] >= 2);  // two boards (and the floor below)
    QVERIFY(table.values[idx("dominant")] > 0.1);  // the table top; floor and wall are in view too
    QVERIFY(table.values[idx("object clusters")] >= 1.5);  // log2(1 + 3 objects) = 2
    QVERIFY(table.values[idx("median depth")] > 0.5 && table.values[idx("median depth")] < 5.0);  // the room behind counts
    // Deterministic.
    QCOMPARE(describeScene(openScene(root + "/scenes/shelf/shelf-1.json").scan(0)).values, shelf.values);
  }

  void sceneDescriptionOfBadInput() {
    Scan empty;
    QCOMPARE(describeScene(empty).values, std::vector<double>(SceneFeatures::names().size(), 0.0));
    Scan nan;
    nan.cloud->resize(640 * 480);
    nan.cloud->width = 640;
    nan.cloud->height = 480;
    for (auto& p : nan.cloud->points) p.x = p.y = p.z = NAN;
    QCOMPARE(describeScene(nan).values, std::vector<double>(SceneFeatures::names().size(), 0.0));
  }

  void selectorFileRoundTripAndErrors() {
    const SelectorData d = handMade();
    AlgorithmSelector sel = AlgorithmSelector::train(d, "knn", 1);
    const std::string path = test::outputPath("selector.json");
    sel.save(path);
    const AlgorithmSelector back = AlgorithmSelector::load(path);
    QCOMPARE(back.candidates().size(), std::size_t(2));
    QCOMPARE(back.score(), std::string("overlap_f"));
    for (const auto& s : d.scenes) QCOMPARE(back.choose(s.features).name(), sel.choose(s.features).name());
    QCOMPARE(back.choose(d.scenes[5].features).algorithm(), std::string("sci"));

    const nlohmann::json good = readJsonFile(path);
    auto expect = [&](const nlohmann::json& j, const char* field, bool text = false) {
      const std::string p = test::outputPath("selector_bad.json");
      {
        std::ofstream out(p);
        out << (text ? std::string("{ not json") : j.dump());
      }
      try {
        AlgorithmSelector::load(p);
        QFAIL(qPrintable(QString("accepted a selector with a bad ") + field));
      } catch (const Error& e) {
        QCOMPARE(QString::fromStdString(e.source()).left(int(p.size())), QString::fromStdString(p));
        QVERIFY2(QString::fromStdString(e.field()).startsWith(field), e.what());
      }
    };
    expect(good, "", true);
    nlohmann::json j = good;
    j["format"] = "something";
    expect(j, "format");
    j = good;
    j["version"] = 99;
    expect(j, "version");
    j = good;
    j["features"][0] = "another feature";
    expect(j, "features");
    j = good;
    j["candidates"][0]["algorithm"] = "nosuch";
    expect(j, "candidates[0]");
    j = good;
    j["candidates"][0]["params"]["distance"] = -5;
    expect(j, "distance");
    j = good;
    j["classifier"]["profiles"][0] = {100.0};  // one candidate where the file lists two
    expect(j, "classifier");
    j = good;
    j["candidates"].erase(1);
    expect(j, "classifier");
    j = good;
    j["classifier"]["kind"] = "perceptron";
    expect(j, "classifier");
    QVERIFY_THROWS_EXCEPTION(IoError, AlgorithmSelector::load(test::outputPath("no_such_selector.json")));
  }
};

QTEST_APPLESS_MAIN(TestSelection)
#include "tst_selection.moc"
