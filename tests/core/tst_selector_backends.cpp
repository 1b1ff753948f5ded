// The selector's library classifiers (OpenCV ml k-NN, SVM, RTrees, Boost one-vs-rest, XGBoost):
// known answers on three seeded Gaussian blobs, the JSON round trip, determinism of the model
// bytes, and the errors for unknown names and corrupt embedded models (in a classifier and in a
// selector file).
#include <QtTest>

#include <fstream>
#include <random>

#include "common/selector_data.h"
#include "common/testdata.h"
#include "core/common/base64.h"
#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/common/json.h"
#include "core/segmentation/segmenter.h"
#include "core/selection/selector.h"

using namespace rasor;

namespace {

const std::vector<std::string> kLibrary = {"opencv-knn", "svm", "rtrees", "boost", "xgboost"};

/// Three blobs in 4-D with features on very different scales (standardisation must cope). Blob b
/// is won by candidate kWinner[b] of four (candidate 1 never wins, so classes are not candidates).
/// Scores: the winner 0.9, the others between 0.3 and 0.6.
constexpr int kWinner[3] = {0, 2, 3};
struct Blobs {
  std::vector<std::vector<double>> x, scores;
  std::vector<int> truth;  ///< winning candidate per row
};
Blobs blobs(int per_blob, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 0.6);
  std::uniform_real_distribution<double> u(0.3, 0.6);
  const double centre[3][4] = {{0, 0, 0, 0}, {4, 0, 4, 0}, {0, 4, 4, 4}};
  const double scale[4] = {1.0, 1000.0, 0.001, 5.0};
  Blobs b;
  for (int i = 0; i < 3 * per_blob; ++i) {
    const int c = i % 3;
    std::vector<double> r(4);
    for (int j = 0; j < 4; ++j) r[j] = scale[j] * (centre[c][j] + n(rng));
    std::vector<double> s(4);
    for (auto& v : s) v = u(rng);
    s[kWinner[c]] = 0.9;
    b.x.push_back(r);
    b.scores.push_back(s);
    b.truth.push_back(kWinner[c]);
  }
  return b;
}

using test::namedDefaults;

std::string checksum(const std::string& bytes) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a(bytes.data(), bytes.size())));
  return buf;
}

/// The FormatError of fromJson, or an empty string when it does not throw one.
QString formatError(const std::string& kind, const nlohmann::json& j) {
  try {
    makeClassifier(kind)->fromJson(j, "sel.json");
  } catch (const FormatError& e) {
    return QString::fromStdString(e.what());
  }
  return {};
}

}  // namespace

class TestSelectorBackends : public QObject {
  Q_OBJECT
 private slots:
  void everyBackendSeparatesHeldOutBlobs() {
    const Blobs train = blobs(20, 11), test = blobs(30, 12);
    for (const auto& kind : kLibrary) {
      auto c = makeClassifier(kind, 3, 7);
      QCOMPARE(c->kind(), kind);
      c->train(train.x, train.scores);
      QCOMPARE(c->candidates(), 4);
      int right = 0;
      for (std::size_t i = 0; i < test.x.size(); ++i) right += c->predict(test.x[i]) == test.truth[i];
      const double acc = double(right) / double(test.x.size());
      qInfo("%-10s held-out accuracy %.3f", kind.c_str(), acc);
      QVERIFY2(acc >= 0.95, kind.c_str());
      QVERIFY_THROWS_EXCEPTION(ParameterError, c->predict({1.0, 2.0}));
    }
  }

  void roundTripAndSameSeedSameBytes() {
    const Blobs train = blobs(20, 21), test = blobs(10, 22);
    for (const auto& kind : kLibrary) {
      auto a = makeClassifier(kind, 3, 5), b = makeClassifier(kind, 3, 5);
      a->train(train.x, train.scores);
      b->train(train.x, train.scores);
      const nlohmann::json ja = a->toJson();
      QCOMPARE(ja.dump(), b->toJson().dump());  // same data and seed: same model bytes
      QVERIFY(!ja["models"].empty());
      // Through text, as in a file.
      auto back = makeClassifier(kind);
      back->fromJson(parseJson(ja.dump(), "sel.json"), "sel.json");
      QCOMPARE(back->toJson().dump(), ja.dump());
      for (const auto& r : test.x) QCOMPARE(back->predict(r), a->predict(r));
    }
    // Boost keeps one model per class (OpenCV's Boost is binary only).
    auto boost = makeClassifier("boost", 3, 5);
    boost->train(train.x, train.scores);
    QCOMPARE(boost->toJson()["models"].size(), std::size_t(3));
    QCOMPARE(boost->toJson()["classes"], nlohmann::json({0, 2, 3}));
  }

  void oneClassOnlyAnswersIt() {
    Blobs train = blobs(5, 31);
    for (auto& s : train.scores) s = {0.1, 0.2, 0.8, 0.3};
    for (const auto& kind : kLibrary) {
      auto c = makeClassifier(kind, 3, 1);
      c->train(train.x, train.scores);
      QCOMPARE(c->predict(train.x[0]), 2);
      auto back = makeClassifier(kind);
      back->fromJson(c->toJson(), "sel.json");
      QCOMPARE(back->predict(train.x[4]), 2);
    }
  }

  void unknownNameListsTheBackends() {
    try {
      makeClassifier("perceptron");
      QFAIL("no error");
    } catch (const ParameterError& e) {
      const QString msg = e.what();
      for (const auto& k : classifierKinds()) QVERIFY2(msg.contains(QString::fromStdString(k)), qPrintable(msg));
    }
    QCOMPARE(classifierKinds().size(), std::size_t(8));
  }

  void corruptEmbeddedModelIsRejected() {
    const Blobs train = blobs(10, 41);
    for (const auto& kind : kLibrary) {
      auto c = makeClassifier(kind, 3, 3);
      c->train(train.x, train.scores);
      const nlohmann::json good = c->toJson();
      const std::string bytes = *base64Decode(good["models"][0].get<std::string>());
      auto expect = [&](nlohmann::json j, const char* key, const char* what) {
        const QString msg = formatError(kind, j);
        qInfo("%-10s %-12s -> %s", kind.c_str(), what, qPrintable(msg));
        QVERIFY2(!msg.isEmpty(), (kind + " accepted " + what).c_str());
        QVERIFY2(msg.contains("sel.json") && msg.contains(key), qPrintable(msg));
      };
      nlohmann::json j = good;
      j["models"][0] = "not base64!";
      expect(j, "classifier.models[0]", "not base64");
      j = good;
      j["models"][0] = base64Encode(bytes.substr(0, bytes.size() / 2));
      expect(j, "classifier.models[0]", "truncated");
      j = good;
      j["models"][0] = base64Encode("");
      expect(j, "classifier.models[0]", "empty");
      j = good;
      std::string garbage = bytes;
      std::mt19937 rng(9);
      for (std::size_t i = 0; i < garbage.size(); i += 7) garbage[i] = static_cast<char>(rng());
      j["models"][0] = base64Encode(garbage);
      expect(j, "classifier.models[0]", "scrambled");
      j = good;
      j.erase("checksums");
      expect(j, "classifier", "no checksums");
      // Past the checksum, OpenCV's own reader must reject a truncated model. (XGBoost 1.7's
      // reader reads past the end of truncated bytes, which is why the checksum exists.)
      if (kind != "xgboost") {
        j = good;
        const std::string half = bytes.substr(0, bytes.size() / 2);
        j["models"][0] = base64Encode(half);
        j["checksums"][0] = checksum(half);
        expect(j, "classifier.models[0]", "truncated+sum");
      }
      j = good;
      j["models"] = nlohmann::json::array();
      expect(j, "classifier.models", "no model");
      j = good;
      j["classes"] = {0, 0, 3};
      expect(j, "classifier.classes", "classes");
      j = good;
      j["standardize"]["mean"] = {0.0, 0.0};
      j["standardize"]["sigma"] = {1.0, 1.0};
      expect(j, "classifier.models[0]", "2 features");
      j = good;
      j.erase("seed");
      expect(j, "classifier.seed", "no seed");
    }
  }

  void selectorFileWithALibraryClassifier() {
    // Six scenes, one informative feature: negative ones are won by candidate 0, positive ones
    // by candidate 1.
    std::vector<test::SelectorRow> rows;
    for (int i = 0; i < 12; ++i)
      rows.push_back({i < 6 ? "a" : "b", {i < 6 ? -1.0 - 0.3 * i : 1.0 + 0.3 * i, 0.1 * (i % 3)},
                      i < 6 ? std::vector<double>{0.9, 0.5} : std::vector<double>{0.6, 0.85}});
    const SelectorData d =
        test::selectorData({namedDefaults("cbs", "cbs-generic-1"), namedDefaults("sci", "sci-generic-1")}, rows);
    for (const std::string kind : {"svm", "xgboost"}) {
      const SelectorEvaluation e = leaveOneOut(d, kind, 3, 1);
      QVERIFY2(e.hit_rate >= 0.99, kind.c_str());
      AlgorithmSelector sel = AlgorithmSelector::train(d, kind, 3, 1);
      const std::string path = test::outputPath(QString::fromStdString("selector-" + kind + ".json"));
      sel.save(path);
      const AlgorithmSelector back = AlgorithmSelector::load(path);
      for (const auto& s : d.scenes) QCOMPARE(back.choose(s.features).name(), sel.choose(s.features).name());
      QCOMPARE(back.choose(d.scenes[11].features).algorithm(), std::string("sci"));

      nlohmann::json j = readJsonFile(path);
      const std::string bytes = *base64Decode(j["classifier"]["models"][0].get<std::string>());
      j["classifier"]["models"][0] = base64Encode(bytes.substr(0, bytes.size() / 3));
      const std::string bad = test::outputPath(QString::fromStdString("selector-" + kind + "-bad.json"));
      std::ofstream(bad) << j.dump();
      try {
        AlgorithmSelector::load(bad);
        QFAIL("a corrupt model loaded");
      } catch (const FormatError& e) {
        const QString msg = e.what();
        qInfo("%s", qPrintable(msg));
        QVERIFY2(msg.contains(QString::fromStdString(bad)) && msg.contains("classifier.models"), qPrintable(msg));
      }
    }
  }
};

QTEST_APPLESS_MAIN(TestSelectorBackends)
#include "tst_selector_backends.moc"
