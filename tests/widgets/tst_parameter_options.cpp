// The GUI side of the typed parameters (issues 15 and 16): `rasor --params FILE --set key=value`
// builds the same set as `rasor-cli segment` and rejects the same input, the window adopts it by
// name, and the parameter panel shows a broken cross-field rule and sends no set until it holds.
#include <QDoubleSpinBox>
#include <QLabel>
#include <QProcess>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QtTest>

#include "core/recognition/default_model.h"
#include "common/synthetic_tabletop.h"
#include "common/test_paths.h"
#include "core/common/error.h"
#include "core/segmentation/segmenter.h"
#include "widgets/main_window.h"
#include "widgets/parameter_options.h"
#include "widgets/parameter_panel.h"
#include "widgets/parameter_set_picker.h"

using namespace rasor;

namespace {

/// The message of the rasor::Error `f` throws ("" when it throws none).
template <typename F>
QString errorOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return QString::fromStdString(e.what());
  }
  return QString();
}

}  // namespace

class TstParameterOptions : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    registerMetaTypes();
    QVERIFY(dir_.isValid());
  }

  void sameSetAsTheCli();
  void sameErrorsAsTheCli();
  void windowAdoptsTheSetByName();
  void panelShowsABrokenRule();
  void guiBinaryRejectsBadOptions();

 private:
  QTemporaryDir dir_;
};

void TstParameterOptions::sameSetAsTheCli() {
  const Segmenter& cbs = SegmenterRegistry::instance().get("cbs");
  const ParameterSpec* found = nullptr;
  for (const ParameterSpec& s : cbs.schema().specs())
    if (s.type == ParamType::Double && s.group == "algorithm" && s.max > s.default_number + s.step) {
      found = &s;
      break;
    }
  QVERIFY(found);
  const ParameterSpec& spec = *found;
  const std::string key = spec.key;
  ParameterSet file_set = cbs.defaults();
  const double changed = spec.default_number + spec.step;
  file_set.set(cbs.schema(), key, changed);
  file_set.setName("tuned");
  const std::string path = dir_.filePath("cbs-tuned.json").toStdString();
  file_set.save(path);

  // No --algorithm: the file names it (the window's current algorithm is only the fallback).
  const ParameterSet from_file = parameterSetFromOptions("", path, {}, "euclidean");
  QCOMPARE(QString::fromStdString(from_file.algorithm()), QString("cbs"));
  QCOMPARE(from_file.number(key), changed);
  QVERIFY(from_file.values() == buildParameterSet("cbs", path, {}).values());
  QCOMPARE(QString::fromStdString(from_file.name()), QString("tuned"));

  // --set on top of the file, exactly as rasor-cli segment -p FILE -s ... does it.
  const std::vector<std::string> sets{key + "=" + std::to_string(spec.default_number)};
  const ParameterSet both = parameterSetFromOptions("", path, sets, "euclidean");
  QVERIFY(both.values() == buildParameterSet("cbs", path, sets).values());
  QCOMPARE(both.number(key), spec.default_number);
  QCOMPARE(QString::fromStdString(both.name()), QString("tuned + --set"));

  // Only --set: the fallback algorithm's defaults with the assignment.
  const ParameterSet only = parameterSetFromOptions("", "", {key + "=" + std::to_string(changed)}, "cbs");
  QVERIFY(only.values() == buildParameterSet("cbs", "", {key + "=" + std::to_string(changed)}).values());
  QVERIFY(QString::fromStdString(only.name()).endsWith("+ --set"));
}

void TstParameterOptions::sameErrorsAsTheCli() {
  // Unknown key, out of range, broken cross-field rule, unknown algorithm, missing file: each
  // error names what is wrong, and is the one the CLI gives.
  const QString unknown = errorOf([] { parameterSetFromOptions("sci", "", {"no_such_key=1"}, "cbs"); });
  QVERIFY2(unknown.contains("no_such_key"), qPrintable(unknown));
  QCOMPARE(unknown, errorOf([] { buildParameterSet("sci", "", {"no_such_key=1"}); }));
  const QString range = errorOf([] { parameterSetFromOptions("sci", "", {"h_max=99"}, "cbs"); });
  QVERIFY2(range.contains("h_max"), qPrintable(range));
  const QString rule = errorOf([] { parameterSetFromOptions("sci", "", {"h_min=0.15", "h_max=0.1"}, "cbs"); });
  QVERIFY2(rule.contains("h_min") && rule.contains("below h_max"), qPrintable(rule));
  // One assignment may repair what another breaks: rules are checked after all of them.
  QVERIFY(errorOf([] { parameterSetFromOptions("sci", "", {"h_max=0.1", "h_min=0.05"}, "cbs"); }).isEmpty());
  const QString alg = errorOf([] { parameterSetFromOptions("nope", "", {}, "cbs"); });
  QVERIFY2(alg.contains("nope"), qPrintable(alg));
  const std::string missing = dir_.filePath("missing.json").toStdString();
  const QString file = errorOf([&] { parameterSetFromOptions("cbs", missing, {}, "cbs"); });
  QVERIFY2(file.contains("missing.json"), qPrintable(file));
}

void TstParameterOptions::windowAdoptsTheSetByName() {
  MainWindow w;
  w.setErrorDialogsEnabled(false);
  const ParameterSet set = parameterSetFromOptions("sci", "", {"h_max=0.3"}, w.algorithm().toStdString());
  QVERIFY(w.adoptParameterSet(set, "--set h_max=0.3"));
  QCOMPARE(w.algorithm(), QString("sci"));
  QCOMPARE(w.parameterPanel()->parameters().number("h_max"), 0.3);
  QCOMPARE(QString::fromStdString(w.parameterSetPicker()->current().name()), QString::fromStdString(set.name()));
  QVERIFY(!w.parameterSetPicker()->modified());
}

void TstParameterOptions::panelShowsABrokenRule() {
  MainWindow w;
  w.setErrorDialogsEnabled(false);
  QVERIFY(w.setAlgorithm("sci"));
  w.setScan(test::syntheticTabletop(), "tabletop");
  QVERIFY(w.resegment() != 0);
  ParameterPanel* panel = w.parameterPanel();
  auto* problem = panel->findChild<QLabel*>("param_rule_problem");
  QVERIFY(problem);
  QVERIFY(problem->isHidden());
  QVERIFY(panel->ruleProblem().isEmpty());
  auto* h_min = qobject_cast<QDoubleSpinBox*>(panel->spinBox("h_min"));
  auto* h_max = qobject_cast<QDoubleSpinBox*>(panel->spinBox("h_max"));
  QVERIFY(h_min && h_max);
  QSignalSpy sent(panel, &ParameterPanel::parametersChanged);

  h_max->setValue(0.05);  // still above h_min (0.01): sent
  QCOMPARE(sent.count(), 1);
  h_min->setValue(0.1);  // now above h_max: shown, not sent
  QCOMPARE(sent.count(), 1);
  QVERIFY(!problem->isHidden());
  QVERIFY2(panel->ruleProblem().contains("h_min") && panel->ruleProblem().contains("h_max"), qPrintable(panel->ruleProblem()));
  QCOMPARE(w.resegment(), quint64(0));  // the window sends no broken set either

  h_max->setValue(0.2);  // repaired: the problem goes, the set is sent
  QCOMPARE(sent.count(), 2);
  QVERIFY(problem->isHidden());
  QVERIFY(panel->ruleProblem().isEmpty());
  QCOMPARE(sent.last().at(0).value<ParameterSet>().number("h_min"), 0.1);
  QVERIFY(w.resegment() != 0);
  QTRY_VERIFY_WITH_TIMEOUT(!w.worker()->busy(), 60000);
}

void TstParameterOptions::guiBinaryRejectsBadOptions() {
  // The real binary: a bad --set ends with exit code 2 and the CLI's message, before any window.
  QProcess p;
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.insert("QT_QPA_PLATFORM", "offscreen");
  p.setProcessEnvironment(env);
  p.start(test::guiPath(), {"--algorithm", "sci", "--set", "h_min=0.15", "--set", "h_max=0.1", "--screenshot",
                            dir_.filePath("never.png")});
  QVERIFY(p.waitForFinished(60000));
  QCOMPARE(p.exitCode(), 2);
  const QString err = QString::fromLocal8Bit(p.readAllStandardError());
  QVERIFY2(err.contains("h_min") && err.contains("--set"), qPrintable(err));
  QVERIFY(!QFile::exists(dir_.filePath("never.png")));

  p.start(test::guiPath(), {"--params", dir_.filePath("missing.json"), "--screenshot", dir_.filePath("never.png")});
  QVERIFY(p.waitForFinished(60000));
  QCOMPARE(p.exitCode(), 2);
  QVERIFY(QString::fromLocal8Bit(p.readAllStandardError()).contains("missing.json"));

  // The selector and refinement options check what rasor-cli segment checks.
  const std::pair<QStringList, QString> bad[] = {
      {{"--selector", dir_.filePath("missing-selector.json")}, "missing-selector.json"},
      {{"--refine", "cbs"}, "--refine needs a recognition model"},
      {{"--model", QString::fromStdString(defaultModelPath()), "--refine", "no-such-algorithm"}, "no-such-algorithm"},
      {{"--model", QString::fromStdString(defaultModelPath()), "--refine", "cbs", "--depth", "0"}, "--depth"}};
  for (const auto& [args, expected] : bad) {
    p.start(test::guiPath(), args + QStringList{"--screenshot", dir_.filePath("never.png")});
    QVERIFY(p.waitForFinished(60000));
    const QString err = QString::fromLocal8Bit(p.readAllStandardError());
    QVERIFY2(p.exitCode() == 2 && err.contains(expected), qPrintable(args.join(" ") + ": " + err));
    QVERIFY(!QFile::exists(dir_.filePath("never.png")));
  }
}

QTEST_MAIN(TstParameterOptions)
#include "tst_parameter_options.moc"
