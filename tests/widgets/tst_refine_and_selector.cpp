// What rasor-cli segment does with --refine and --selector, done from the window: the Refine box
// (enabled only with a recognition model) segments unrecognised candidates again, and a selector
// file opened into the algorithm box chooses algorithm and parameter set per scan until another
// algorithm is picked.
#include <QComboBox>
#include <QCheckBox>
#include <QGroupBox>
#include <QSignalSpy>
#include <QtTest>

#include "common/euclidean_set.h"
#include "common/selector_data.h"
#include "common/synthetic_tabletop.h"
#include "common/testdata.h"
#include "core/common/build_info.h"
#include "core/io/scene.h"
#include "core/recognition/default_model.h"
#include "core/segmentation/segmenter.h"
#include "core/selection/selector.h"
#include "widgets/main_window.h"
#include "widgets/parameter_panel.h"

using namespace rasor;
using rasor::test::euclideanWith;

namespace {

constexpr int kWaitMs = 120000;

/// A selector whose training scenes were all won by its second candidate (cbs, "picked-cbs"),
/// so it picks that one for any scan.
std::string writeSelector(const std::string& path) {
  std::vector<test::SelectorRow> rows;
  for (int i = 0; i < 4; ++i) rows.push_back({i < 2 ? "a" : "b", {double(i)}, {0.2, 0.9}});
  const SelectorData d =
      test::selectorData({test::namedDefaults("euclidean", "never"), test::namedDefaults("cbs", "picked-cbs")}, rows);
  AlgorithmSelector::train(d, "knn", 1).save(path);
  return path;
}

}  // namespace

class TstRefineAndSelector : public QObject {
  Q_OBJECT

 private slots:
  void refineFromTheWindow();
  void joinsShownInTheTitle();
  void selectorFromTheAlgorithmBox();
};

void TstRefineAndSelector::refineFromTheWindow() {
  MainWindow w;
  w.setErrorDialogsEnabled(false);
  auto* box = w.findChild<QGroupBox*>("refineGroup");
  QVERIFY(box);
  QVERIFY(!box->isEnabled());                  // no model: nothing tells known from unknown
  QVERIFY(!w.setRefinement("euclidean", 2, 50));
  QVERIFY(!w.refinement());
  QVERIFY(w.loadRecognitionModel(QString::fromStdString(defaultModelPath())));
  QVERIFY(box->isEnabled());
  QVERIFY(!box->isChecked());
  // 0.10 m joins the three boxes into one candidate, which the model does not know.
  QVERIFY(w.adoptParameterSet(euclideanWith(0.10), "test"));
  QSignalSpy shown(&w, &MainWindow::segmentationShown);
  w.setScan(test::syntheticTabletop(0.004f));
  QVERIFY(shown.wait(kWaitMs));
  QTRY_VERIFY_WITH_TIMEOUT(!w.findChild<SegmentationController*>("segmentationController")->busy(), kWaitMs);
  QVERIFY(w.currentResult());
  QCOMPARE(w.currentResult()->refine_attempts, 0);
  const std::size_t joined = w.currentSegmentation()->objectCount();

  QVERIFY(!w.setRefinement("no-such-algorithm", 2, 50));
  shown.clear();
  QVERIFY(w.setRefinement("euclidean", 2, 50));  // re-segments
  QVERIFY(box->isChecked());
  const auto r = w.refinement();
  QVERIFY(r);
  QCOMPARE(r->stages.size(), std::size_t(1));
  QCOMPARE(r->stages.front().algorithm(), std::string("euclidean"));
  QCOMPARE(r->options.max_depth, 2);
  QCOMPARE(r->options.min_points, 50);
  QVERIFY(r->options.join);  // parts of a known object are joined unless the box says no
  auto* join = w.findChild<QCheckBox*>("refineJoinCheck");
  QVERIFY(join && join->isChecked());
  QTRY_VERIFY_WITH_TIMEOUT(shown.count() >= 1 && w.currentResult() && w.currentResult()->refine_attempts > 0, kWaitMs);
  const SegmentationResult* refined = w.currentResult();
  qInfo("joined %zu candidate(s); refined: %d attempts, %d splits, %zu candidates", joined, refined->refine_attempts,
        refined->refine_splits, refined->segmentation.objectCount());
  // Every final candidate is recognised (known or not) once, as rasor-cli segment --refine does.
  QVERIFY(refined->recognitions);
  QCOMPARE(refined->recognitions->size(), refined->segmentation.objectCount());
  // A split is kept only when it recognises something; otherwise the candidate stays whole.
  if (refined->refine_splits == 0) QCOMPARE(refined->segmentation.objectCount(), joined);
  QVERIFY2(w.findChild<QGroupBox*>("resultGroup")->title().contains("refined with euclidean"),
           qPrintable(w.findChild<QGroupBox*>("resultGroup")->title()));

  // The join can be switched off (rasor-cli segment --no-join); that re-segments too.
  shown.clear();
  join->setChecked(false);
  QVERIFY(!w.refinement()->options.join);
  QTRY_VERIFY_WITH_TIMEOUT(shown.count() >= 1, kWaitMs);
  QCOMPARE(w.currentResult()->refine_joins, 0);


  // Unchecking the box re-segments without refinement.
  shown.clear();
  box->setChecked(false);
  QVERIFY(!w.refinement());
  QTRY_VERIFY_WITH_TIMEOUT(shown.count() >= 1 && w.currentResult()->refine_attempts == 0, kWaitMs);
}

/// The library's sideboard-2 with grouping refined by grouping: the coffee machine's parts join
/// (the shipped model knows the machine), and the result box's title says how many.
void TstRefineAndSelector::joinsShownInTheTitle() {
  MainWindow w;
  w.setErrorDialogsEnabled(false);
  QVERIFY(w.loadRecognitionModel(QString::fromStdString(defaultModelPath())));
  QSignalSpy shown(&w, &MainWindow::segmentationShown);
  w.findChild<QComboBox*>("algorithmCombo")->setCurrentText("grouping");
  QVERIFY(w.setRefinement("grouping", 3, 200));
  w.setScan(openScene(rasor::sourceDir() + "/scenes/sideboard/sideboard-2.json").scan(0));
  QTRY_VERIFY_WITH_TIMEOUT(shown.count() >= 1 && w.currentResult() && w.currentResult()->refine_joins > 0, kWaitMs);
  const int joins = w.currentResult()->refine_joins;
  const QString title = w.findChild<QGroupBox*>("resultGroup")->title();
  QVERIFY2(title.contains(joins == 1 ? QString("1 join)") : QString("%1 joins)").arg(joins)), qPrintable(title));
}

void TstRefineAndSelector::selectorFromTheAlgorithmBox() {
  const std::string path = writeSelector(test::outputPath("window_selector.json"));
  MainWindow w;
  w.setErrorDialogsEnabled(false);
  QVERIFY(w.setAlgorithm("euclidean"));
  QSignalSpy errors(&w, &MainWindow::errorReported);
  QVERIFY(!w.openSelector(QString::fromStdString(test::outputPath("no-such-selector.json"))));
  QCOMPARE(errors.count(), 1);
  QVERIFY(errors.first().at(0).toString().contains("no-such-selector.json"));
  QCOMPARE(w.algorithm(), QString("euclidean"));  // unchanged

  QSignalSpy shown(&w, &MainWindow::segmentationShown);
  w.setScan(test::syntheticTabletop(0.004f));
  QVERIFY(shown.wait(kWaitMs));
  shown.clear();
  QVERIFY(w.openSelector(QString::fromStdString(path)));
  QCOMPARE(w.selectorEntry(), QString("selector: window_selector"));
  auto* combo = w.findChild<QComboBox*>("algorithmCombo");
  QCOMPARE(combo->currentText(), w.selectorEntry());
  QVERIFY(!w.parameterPanel()->isEnabled());  // the selector chooses the set
  QTRY_VERIFY_WITH_TIMEOUT(shown.count() >= 1 && w.currentResult() && w.currentResult()->params.algorithm() == "cbs",
                           kWaitMs);
  QCOMPARE(w.currentResult()->params.name(), std::string("picked-cbs"));
  const QString title = w.findChild<QGroupBox*>("resultGroup")->title();
  QVERIFY2(title.contains("window_selector") && title.contains("chose cbs, set picked-cbs"), qPrintable(title));

  // Picking an algorithm in the box ends the selector's choice.
  shown.clear();
  combo->setCurrentText("euclidean");
  QVERIFY(w.selectorEntry().isEmpty());
  QVERIFY(w.parameterPanel()->isEnabled());
  QTRY_VERIFY_WITH_TIMEOUT(
      shown.count() >= 1 && w.currentResult() && w.currentResult()->params.algorithm() == "euclidean", kWaitMs);
  // The entry stays in the box and can be chosen again.
  QVERIFY(combo->findText("selector: window_selector") >= 0);
  QVERIFY(w.setAlgorithm("selector: window_selector"));
  QCOMPARE(w.selectorEntry(), QString("selector: window_selector"));
}

QTEST_MAIN(TstRefineAndSelector)
#include "tst_refine_and_selector.moc"
