// The parameter schema is the single source of truth: JSON sets, --set k=v and ranges.
#include <QtTest>

#include <fstream>
#include <functional>
#include <set>
#include <nlohmann/json.hpp>

#include "common/testdata.h"
#include "core/common/error.h"
#include "core/segmentation/segmenter.h"

using namespace rasor;

namespace {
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
