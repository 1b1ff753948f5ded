// The recognition score S as a sweep score: a small model of the default scene's objects, a
// grid whose large cluster tolerance merges the objects; S must rank the sets the way the
// segmentations deserve and stay within the number of annotated objects.
#include <QtTest>

#include <QTemporaryDir>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/common/build_info.h"
#include "common/default_scene_model.h"
#include "core/common/error.h"
#include "core/experiments/analysis.h"
#include "core/experiments/definition.h"
#include "core/experiments/store.h"
#include "core/experiments/sweep.h"
#include "core/recognition/model.h"
#include "core/synth/turntable.h"

using namespace rasor;

class TestSweepRecognition : public QObject {
  Q_OBJECT
  QTemporaryDir dir_;
  std::string model_;

 private slots:
  void initTestCase() {
    model_ = dir_.filePath("objects.vfh").toStdString();
    test::defaultSceneModel().save(model_);
  }

  void scoreRanksTheSets() {
    const std::string scene = rasor::sourceDir() + "/scenes/tabletop/default.json";
    const nlohmann::json j = {{"algorithm", "euclidean"},
                              {"grid", {{"cluster_tolerance", {0.02, 0.2}}}},
                              {"scenes", {scene}},
                              {"scans_per_scene", 2},
                              {"scores", {nlohmann::json{{"name", "recognition"}, {"model", model_}}, "overlap_f"}}};
    const std::string out = dir_.filePath("sweep").toStdString();
    SweepOptions so;
    so.out_dir = out;
    runSweep(parseExperimentDefinition(j, "def.json", dir_.path().toStdString()), so);
    const StoredSweep stored = ResultStore::load(out);
    const ScoreMatrix m = buildScoreMatrix(stored, "recognition");
    QCOMPARE(int(m.rows()), 1);
    QCOMPARE(int(m.cols()), 2);
    const double fine = m.values[0][0], merged = m.values[0][1];
    qInfo("recognition score S: 2 cm tolerance %.2f, 20 cm tolerance %.2f (of 3)", fine, merged);
    QVERIFY(std::isfinite(fine) && std::isfinite(merged));
    QVERIFY2(fine > merged, "merging the objects must lower the score");
    QVERIFY(fine > 1.0 && fine <= 3.0);
  }

  void missingModelIsAClearError() {
    const nlohmann::json j = {{"algorithm", "euclidean"},
                              {"scenes", {rasor::sourceDir() + "/scenes/tabletop/default.json"}},
                              {"scores", {nlohmann::json{{"name", "recognition"}}}}};
    QVERIFY_THROWS_EXCEPTION(ParameterError, parseExperimentDefinition(j, "def.json", dir_.path().toStdString()));
    const nlohmann::json k = {{"algorithm", "euclidean"},
                              {"scenes", {rasor::sourceDir() + "/scenes/tabletop/default.json"}},
                              {"scores", {nlohmann::json{{"name", "recognition"}, {"model", "/no/such/model.vfh"}}}}};
    try {
      parseExperimentDefinition(k, "def.json", dir_.path().toStdString());
      QFAIL("a missing model was accepted");
    } catch (const Error& e) {
      QVERIFY2(std::string(e.what()).find("/no/such/model.vfh") != std::string::npos, e.what());
    }
  }

  void recognitionOptionsAreValidated() {
    auto def = [&](const nlohmann::json& score) {
      return nlohmann::json{{"algorithm", "euclidean"},
                            {"scenes", {rasor::sourceDir() + "/scenes/tabletop/default.json"}},
                            {"scores", {score}}};
    };
    // Valid options parse.
    parseExperimentDefinition(def({{"name", "recognition"}, {"model", model_}, {"k", 10}, {"size_tolerance", 0.3}}), "def.json",
                              dir_.path().toStdString());
    for (const auto& [bad, field] : std::vector<std::pair<nlohmann::json, std::string>>{
             {{{"name", "recognition"}, {"model", model_}, {"k", 0}}, "scores.recognition.k"},
             {{{"name", "recognition"}, {"model", model_}, {"size_tolerance", -1}}, "scores.recognition.size_tolerance"},
             {{{"name", "recognition"}, {"model", model_}, {"size_tolerence", 0.2}}, "scores.recognition.size_tolerence"}}) {
      try {
        parseExperimentDefinition(def(bad), "def.json", dir_.path().toStdString());
        QFAIL(qPrintable(QString::fromStdString("accepted " + bad.dump())));
      } catch (const ParameterError& e) {
        QCOMPARE(QString::fromStdString(e.field()), QString::fromStdString(field));
      }
    }
  }
};

QTEST_APPLESS_MAIN(TestSweepRecognition)
#include "tst_sweep_recognition.moc"
