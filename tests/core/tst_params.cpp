// The parameter schema is the single source of truth: JSON sets, --set k=v and ranges.
#include <QtTest>

#include <fstream>
#include <functional>
#include <set>
#include <nlohmann/json.hpp>

#include "common/testdata.h"
#include "core/common/error.h"
#include "core/experiments/definition.h"
#include "core/params/binding.h"
#include "core/preprocess/preprocess.h"
#include "core/recognition/recognizer.h"
#include "core/segmentation/sci.h"
#include "core/segmentation/segmenter.h"
#include "core/segmentation/spc.h"

using namespace rasor;

namespace {
enum class Mode { Fast, Exact };
struct Demo {
  float tol;
  int size;
  bool flag;
  Mode mode;
  double twice;  ///< derived
};

ParameterBinding<Demo> demoBinding() {
  ParameterBinding<Demo> b;
  b.number(&Demo::tol, "tol", "Tolerance", "m", 0.01, 0.1, 0.01, 0.02, "help")
      .number(&Demo::size, "size", "Size", "", 1, 100, 1, 10, "help")
      .group("extra")
      .flag(&Demo::flag, "flag", "Flag", true, "help")
      .choice(&Demo::mode, "mode", "Mode", {{"fast", Mode::Fast}, {"exact", Mode::Exact}}, "exact", "help")
      .derive([](Demo& d) { d.twice = 2.0 * d.size; })
      .rule("size", [](const Demo& d) { return d.size * d.tol > 1.0f ? std::string("size x tol must not exceed 1 m") : std::string(); });
  return b;
}

ParameterSchema demoSchema() {
  ParameterSpec a;
  a.key = "tol"; a.label = "Tolerance"; a.unit = "m"; a.type = ParamType::Double;
  a.min = 0.01; a.max = 0.1; a.step = 0.01; a.default_number = 0.02;
  ParameterSpec b;
  b.key = "size"; b.type = ParamType::Int; b.min = 1; b.max = 100; b.step = 1; b.default_number = 10;
  ParameterSpec c;
  c.key = "flag"; c.type = ParamType::Bool; c.default_number = 1;
  ParameterSpec d;
  d.key = "mode"; d.type = ParamType::Choice; d.choices = {"auto", "fixed"};
  return ParameterSchema({a, b, c, d});
}

QString errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ParameterError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return QString("wrong type: ") + e.what();
  }
  return "";
}
}  // namespace

class TestParams : public QObject {
  Q_OBJECT
 private slots:
  void defaults() {
    const auto s = demoSchema();
    ParameterSet set("demo", s);
    QCOMPARE(set.number("tol"), 0.02);
    QCOMPARE(set.integer("size"), 10);
    QVERIFY(set.flag("flag"));
    QCOMPARE(set.choice("mode"), std::string("auto"));
  }

  void assignValidates() {
    const auto s = demoSchema();
    ParameterSet set("demo", s);
    set.assign(s, "tol=0.05");
    QCOMPARE(set.number("tol"), 0.05);
    set.assign(s, "flag=false");
    QVERIFY(!set.flag("flag"));
    set.assign(s, "mode=fixed");
    QCOMPARE(set.choice("mode"), std::string("fixed"));
    QVERIFY(errorOf([&] { set.assign(s, "tol=0.5"); }).contains("out of range [0.01, 0.1]"));
    QVERIFY(errorOf([&] { set.assign(s, "size=2.5"); }).contains("integer"));
    QVERIFY(errorOf([&] { set.assign(s, "size=abc"); }).contains("size"));
    const QString unknown = errorOf([&] { set.assign(s, "bogus=1"); });
    QVERIFY2(unknown.contains("bogus") && unknown.contains("tol, size, flag, mode"), qPrintable(unknown));
    QVERIFY(errorOf([&] { set.assign(s, "mode=other"); }).contains("not one of"));
    QVERIFY(errorOf([&] { set.assign(s, "novalue"); }).contains("key=value"));
    QCOMPARE(set.number("tol"), 0.05);  // failed assignments leave the set unchanged
  }

  void jsonRoundTripAndErrors() {
    const auto s = demoSchema();
    ParameterSet set("demo", s);
    set.setName("mine");
    set.assign(s, "size=42");
    const auto j = set.toJson();
    const auto back = ParameterSet::fromJson(j, "demo", s, "mem");
    QVERIFY(back == set);
    QCOMPARE(back.name(), std::string("mine"));

    nlohmann::json bad = {{"algorithm", "demo"}, {"params", {{"tol", 0.02}, {"typo", 1}}}};
    QString e = errorOf([&] { ParameterSet::fromJson(bad, "demo", s, "file.json"); });
    QVERIFY2(e.contains("file.json") && e.contains("typo"), qPrintable(e));
    bad = {{"algorithm", "demo"}, {"params", {{"tol", "wide"}}}};
    e = errorOf([&] { ParameterSet::fromJson(bad, "demo", s, "file.json"); });
    QVERIFY2(e.contains("tol"), qPrintable(e));
    bad = {{"algorithm", "other"}, {"params", nlohmann::json::object()}};
    QVERIFY(errorOf([&] { ParameterSet::fromJson(bad, "demo", s, "f"); }).contains("other"));
  }

  void fileErrorsNameTheFile() {
    const std::string path = test::outputPath("params_bad.json");
    { std::ofstream(path) << "{\"algorithm\": \"euclidean\", \"params\": {\"cluster_tolerance\": }"; }
    try {
      loadParameterSetFile(path);
      QFAIL("no exception");
    } catch (const FormatError& e) {
      QVERIFY(QString(e.what()).contains(QString::fromStdString(path)));
    }
    { std::ofstream(path) << "{\"algorithm\": \"euclidean\", \"params\": {\"cluster_tolerancee\": 0.02}}"; }
    const QString e = errorOf([&] { loadParameterSetFile(path); });
    QVERIFY2(e.contains(QString::fromStdString(path)) && e.contains("cluster_tolerancee"), qPrintable(e));
  }

  /// One table gives the schema and the typed reader; the reader needs no key in the code.
  void bindingGivesSchemaAndTypedValues() {
    const auto b = demoBinding();
    const ParameterSchema schema = b.schema();
    QCOMPARE(schema.specs().size(), std::size_t(4));
    QCOMPARE(schema.at("size").type, ParamType::Int);
    QCOMPARE(schema.at("tol").type, ParamType::Double);
    QCOMPARE(schema.at("flag").type, ParamType::Bool);
    QCOMPARE(schema.at("mode").default_choice, std::string("exact"));
    QCOMPARE(schema.at("tol").group, std::string("algorithm"));
    QCOMPARE(schema.at("flag").group, std::string("extra"));
    ParameterSet set("demo", schema);
    Demo d = b.read(set);
    QCOMPARE(d.tol, 0.02f);
    QCOMPARE(d.size, 10);
    QVERIFY(d.flag);
    QVERIFY(d.mode == Mode::Exact);
    QCOMPARE(d.twice, 20.0);
    set.assign(schema, "mode=fast");
    set.assign(schema, "flag=false");
    d = b.read(set);
    QVERIFY(d.mode == Mode::Fast);
    QVERIFY(!d.flag);
    // A key declared twice is a programming error caught when the table is built.
    QVERIFY(errorOf([&] { demoBinding().number(&Demo::size, "size", "Again", "", 1, 2, 1, 1, "help"); }).contains("twice"));
  }

  /// Cross-field rules live in the schema: a file, a --set sequence and a sweep grid breaking
  /// one fail with the key named, before anything runs; one --set may repair another.
  void crossFieldRulesAreChecked() {
    const ParameterSchema schema = demoBinding().schema();
    QCOMPARE(schema.rules().size(), std::size_t(1));
    const nlohmann::json bad = {{"params", {{"tol", 0.1}, {"size", 20}}}};
    const QString e = errorOf([&] { ParameterSet::fromJson(bad, "demo", schema, "rule.json"); });
    QVERIFY2(e.contains("rule.json") && e.contains("size") && e.contains("must not exceed"), qPrintable(e));

    // sci: h_min must be below h_max, object_min_size must not exceed object_max_size.
    QVERIFY(errorOf([] { buildParameterSet("sci", "", {"h_min=0.2", "h_max=0.1"}); }).contains("h_min"));
    QVERIFY(errorOf([] { buildParameterSet("sci", "", {"h_min=0.2", "h_max=0.3"}); }).isEmpty());
    QVERIFY(errorOf([] { buildParameterSet("sci", "", {"object_min_size=500", "object_max_size=400"}); }).contains("object_min_size"));
    const nlohmann::json file = {{"algorithm", "sci"}, {"params", {{"h_min", 0.2}, {"h_max", 0.1}}}};
    QVERIFY(errorOf([&] {
              ParameterSet::fromJson(file, "sci", SegmenterRegistry::instance().get("sci").schema(), "sci.json");
            }).contains("sci.json"));
    // The segmenter itself refuses a set assembled in code that breaks a rule.
    const Segmenter& sci = SegmenterRegistry::instance().get("sci");
    ParameterSet p = sci.defaults();
    p.assign(sci.schema(), "h_min=0.2");
    p.assign(sci.schema(), "h_max=0.1");
    QVERIFY(errorOf([&] { sci.segment(Scan(), p, nullptr); }).contains("h_min"));

    // A sweep grid with one breaking combination fails at parse time, naming it.
    const nlohmann::json def = {{"algorithm", "sci"}, {"grid", {{"h_min", {0.01, 0.2}}, {"h_max", {0.1, 0.5}}}},
                                {"scenes", {"x"}}};
    const QString g = errorOf([&] { parseExperimentDefinition(def, "grid.json", "."); });
    QVERIFY2(g.contains("grid.json") && g.contains("h_min") && g.contains("h_max=0.1, h_min=0.2"), qPrintable(g));
  }

  /// JSON keeps each value's type: ints as integers, bools as true/false.
  void jsonKeepsTypes() {
    const auto s = demoSchema();
    ParameterSet set("demo", s);
    const auto j = set.toJson()["params"];
    QVERIFY(j["size"].is_number_integer());
    QCOMPARE(j["size"].get<int>(), 10);
    QVERIFY(j["flag"].is_boolean());
    QVERIFY(j["tol"].is_number_float());
    QVERIFY(j["mode"].is_string());
    const Segmenter& cbs = SegmenterRegistry::instance().get("cbs");
    const auto c = cbs.defaults().toJson()["params"];
    QCOMPARE(c["convex_merge"].dump(), std::string("true"));
    QCOMPARE(c["min_segment_size"].dump(), std::string("40"));
    // Files written with doubles for ints and bools (older RASOR) still load.
    const nlohmann::json old = {{"params", {{"size", 12.0}, {"flag", 0.0}}}};
    const auto back = ParameterSet::fromJson(old, "demo", s, "old.json");
    QCOMPARE(back.integer("size"), 12);
    QVERIFY(!back.flag("flag"));
  }

  /// The typed configs take their defaults from the schema (spc's struct once said k = 2 and
  /// ncut_max = 0.1 while the schema said 8 and 0.03); the preprocessing struct's own
  /// initializers agree with its schema.
  void configsFollowTheSchema() {
    const auto* spc = dynamic_cast<const SpcSegmenter*>(&SegmenterRegistry::instance().get("spc"));
    QVERIFY(spc);
    const SpcConfig c = spc->config(spc->defaults());
    QCOMPARE(c.k, 8);
    QCOMPARE(c.ncut_max, 0.03);
    QVERIFY(c.kselect == SpcConfig::K::Recursive);
    const auto* sci = dynamic_cast<const SciSegmenter*>(&SegmenterRegistry::instance().get("sci"));
    QVERIFY(sci);
    const SciConfig sc = sci->config(sci->defaults());
    QCOMPARE(sc.h_max, 0.5f);
    QVERIFY(std::abs(sc.gamma - 30.0 * M_PI / 180.0) < 1e-6);
    QCOMPARE(sc.ring, sc.hull.max_distance);
    const ParameterSet pre("pre", preprocessBinding().schema());
    QVERIFY(samePreprocessing(preprocessParams(pre), PreprocessParams{}));
    const RecognitionParams r = recognitionBinding().read(ParameterSet("r", recognitionBinding().schema()));
    QCOMPARE(r.k, RecognitionParams{}.k);
    QCOMPARE(r.size_tolerance, RecognitionParams{}.size_tolerance);
  }

  void everyRegisteredSchemaIsConsistent() {
    const auto& reg = SegmenterRegistry::instance();
    QVERIFY(!reg.names().empty());
    for (const auto& name : reg.names()) {
      const auto& seg = reg.get(name);
      std::set<std::string> keys;
      for (const auto& sp : seg.schema().specs()) {
        QVERIFY2(keys.insert(sp.key).second, sp.key.c_str());
        QVERIFY2(!sp.label.empty() && !sp.help.empty(), sp.key.c_str());
        if (sp.type == ParamType::Int || sp.type == ParamType::Double) {
          QVERIFY2(sp.min <= sp.default_number && sp.default_number <= sp.max, (name + "." + sp.key).c_str());
          QVERIFY2(sp.step > 0, sp.key.c_str());
        }
      }
      // defaults must validate against their own schema
      const auto set = ParameterSet::fromJson(seg.defaults().toJson(), name, seg.schema(), name);
      QVERIFY(set == seg.defaults());
    }
    QVERIFY(errorOf([] {}).isEmpty());
    try {
      reg.get("nonexistent");
      QFAIL("no exception");
    } catch (const AlgorithmError& e) {
      QVERIFY(QString(e.what()).contains("euclidean"));
    }
  }
};

QTEST_APPLESS_MAIN(TestParams)
#include "tst_params.moc"
