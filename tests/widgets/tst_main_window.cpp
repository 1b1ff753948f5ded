// Widget tests of the main window, parameter panel and segmentation worker (offscreen platform:
// the GL view is never shown here, so it must cope with having no context).
#include <QAction>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QFile>
#include <QLabel>
#include <QSignalSpy>
#include <QSlider>
#include <QSpinBox>
#include <QTemporaryDir>
#include <QtTest>

#include "common/synthetic_tabletop.h"
#include "common/testdata.h"
#include "core/segmentation/segmenter.h"
#include "widgets/cloud_view.h"
#include "widgets/main_window.h"
#include "widgets/parameter_panel.h"
#include "widgets/segmentation_worker.h"

using namespace rasor;

namespace {

constexpr int kWaitMs = 60000;

ParameterSet euclideanWith(double tolerance) {
  const Segmenter& s = SegmenterRegistry::instance().get("euclidean");
  ParameterSet p = s.defaults();
  p.set(s.schema(), "cluster_tolerance", tolerance);
  return p;
}

/// Moves a numeric parameter's slider to the position of `value`, as a user would.
void moveSlider(MainWindow& w, const QString& key, double value) {
  auto* slider = w.findChild<QSlider*>("param_" + key + "_slider");
  QVERIFY2(slider, qPrintable("no slider for " + key));
  const int pos = w.parameterPanel()->sliderPosition(key, value);
  QVERIFY(pos != slider->value());
  slider->setValue(pos);
}

}  // namespace

class TstMainWindow : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() { registerMetaTypes(); }

  void panelHasOneEditorPerKey();
  void panelSliderAndSpinStayInStep();
  void panelLogSliderReachesSmallValues();
  void windowListsRegistryAlgorithms();
  void sliderChangesSegmentCount();
  void realScanSliderChangesSegmentCount();
  void latestRequestWins();
  void workerReportsFailures();
  void openWrittenPcdWithGroundTruth();
  void openErrorsNameTheFile();
  void cloudViewWithoutContext();
  void windowShowsWithoutOpenGl();
};

void TstMainWindow::panelHasOneEditorPerKey() {
  const Segmenter& seg = SegmenterRegistry::instance().get("euclidean");
  ParameterPanel panel;
  panel.setSchema("euclidean", seg.schema());
  QCOMPARE(panel.keys().size(), static_cast<int>(seg.schema().specs().size()));
  for (const ParameterSpec& s : seg.schema().specs()) {
    const QString key = QString::fromStdString(s.key);
    const auto editors = panel.findChildren<QWidget*>("param_" + key);
    QCOMPARE(editors.size(), 1);
    QCOMPARE(panel.editor(key), editors.front());
    QVERIFY(editors.front()->toolTip().contains(QString::fromStdString(s.help)));
    switch (s.type) {
      case ParamType::Int:
      case ParamType::Double: {
        QCOMPARE(panel.findChildren<QSlider*>("param_" + key + "_slider").size(), 1);
        QWidget* spin = panel.findChild<QWidget*>("param_" + key + "_spin");
        QVERIFY(spin);
        const QString suffix = s.type == ParamType::Int ? qobject_cast<QSpinBox*>(spin)->suffix()
                                                         : qobject_cast<QDoubleSpinBox*>(spin)->suffix();
        QCOMPARE(suffix.trimmed(), ParameterPanel::displayUnit(s.unit));
        break;
      }
      case ParamType::Bool:
        QVERIFY(qobject_cast<QCheckBox*>(editors.front()));
        break;
      case ParamType::Choice:
        QVERIFY(qobject_cast<QComboBox*>(editors.front()));
        break;
    }
  }
  // Rebuilding for the same schema must not leave the old editors behind.
  panel.setSchema("euclidean", seg.schema());
  QCOMPARE(panel.findChildren<QWidget*>("param_cluster_tolerance").size(), 1);
  QCOMPARE(panel.parameters(), seg.defaults());
}

void TstMainWindow::panelSliderAndSpinStayInStep() {
  const Segmenter& seg = SegmenterRegistry::instance().get("euclidean");
  ParameterPanel panel;
  panel.setSchema("euclidean", seg.schema());
  QSignalSpy spy(&panel, &ParameterPanel::parametersChanged);
  auto* slider = panel.slider("cluster_tolerance");
  auto* spin = qobject_cast<QDoubleSpinBox*>(panel.spinBox("cluster_tolerance"));
  QVERIFY(slider && spin);
  QCOMPARE(spin->value(), 0.02);

  slider->setValue(panel.sliderPosition("cluster_tolerance", 0.05));
  QCOMPARE(spy.count(), 1);
  QCOMPARE(spin->value(), 0.05);
  auto sent = spy.takeFirst().at(0).value<ParameterSet>();
  QCOMPARE(sent.number("cluster_tolerance"), 0.05);
  QCOMPARE(sent.algorithm(), std::string("euclidean"));

  spin->setValue(0.1);
  QCOMPARE(spy.count(), 1);
  QCOMPARE(slider->value(), panel.sliderPosition("cluster_tolerance", 0.1));
  QCOMPARE(panel.parameters().number("cluster_tolerance"), 0.1);

  auto* check = qobject_cast<QCheckBox*>(panel.editor("remove_plane"));
  QVERIFY(check && check->isChecked());
  check->setChecked(false);
  QCOMPARE(spy.count(), 2);
  QVERIFY(!panel.parameters().flag("remove_plane"));

  // Programmatic updates do not echo back as user changes.
  panel.setParameters(seg.defaults());
  QCOMPARE(spy.count(), 2);
  QCOMPARE(spin->value(), 0.02);
  QVERIFY(check->isChecked());
  panel.resetToDefaults();
  QCOMPARE(spy.count(), 2);  // already at the defaults: nothing changed
}

void TstMainWindow::panelLogSliderReachesSmallValues() {
  const Segmenter& seg = SegmenterRegistry::instance().get("euclidean");
  ParameterPanel panel;
  panel.setSchema("euclidean", seg.schema());
  // min_cluster_size spans 1..100000: the default 50 must sit well inside the slider, not at its end.
  auto* slider = panel.slider("min_cluster_size");
  QVERIFY(slider);
  const int pos50 = panel.sliderPosition("min_cluster_size", 50);
  QCOMPARE(slider->value(), pos50);
  QVERIFY(pos50 > slider->maximum() / 5);
  QVERIFY(pos50 < slider->maximum() / 2);
  QCOMPARE(panel.sliderValue("min_cluster_size", slider->minimum()), 1.0);
  QCOMPARE(panel.sliderValue("min_cluster_size", slider->maximum()), 100000.0);
  QVERIFY(std::abs(panel.sliderValue("min_cluster_size", pos50) - 50) <= 1);
}

void TstMainWindow::windowListsRegistryAlgorithms() {
  MainWindow w;
  w.setErrorDialogsEnabled(false);
  auto* combo = w.findChild<QComboBox*>("algorithmCombo");
  QVERIFY(combo);
  const auto names = SegmenterRegistry::instance().names();
  QCOMPARE(combo->count(), static_cast<int>(names.size()));
  for (int i = 0; i < combo->count(); ++i) {
    QCOMPARE(combo->itemText(i).toStdString(), names[static_cast<std::size_t>(i)]);
    combo->setCurrentIndex(i);
    QCOMPARE(w.algorithm(), combo->itemText(i));
    QCOMPARE(w.parameterPanel()->keys().size(),
             static_cast<int>(SegmenterRegistry::instance().get(names[i]).schema().specs().size()));
  }
  QVERIFY(w.findChild<QAction*>("actionOpen"));
  QVERIFY(w.findChild<QAction*>("actionQuit"));
  QVERIFY(w.findChild<QAction*>("actionResetView"));
  QVERIFY(w.findChild<QComboBox*>("displayModeCombo"));
  QVERIFY(!w.setAlgorithm("no-such-algorithm"));
}

void TstMainWindow::sliderChangesSegmentCount() {
  MainWindow w;
  w.setErrorDialogsEnabled(false);
  QVERIFY(w.setAlgorithm("euclidean"));
  QSignalSpy shown(&w, &MainWindow::segmentationShown);
  w.setScan(test::syntheticTabletop(), "synthetic");
  QCOMPARE(w.displayMode(), MainWindow::DisplayMode::Segments);
  QVERIFY(shown.wait(kWaitMs));
  QVERIFY(w.currentSegmentation());
  QCOMPARE(w.segmentCount(), 3);
  QCOMPARE(w.currentSegmentation()->labels.size(), w.currentScan()->size());
  QVERIFY(w.findChild<QLabel*>("segmentsLabel")->text().contains("3 objects"));
  QVERIFY(w.findChild<QLabel*>("pointsLabel")->text().contains(QString::number(w.currentScan()->size())));
  QVERIFY(w.findChild<QLabel*>("timeLabel")->text().contains("ms"));

  // 10 cm bridges the 6 cm gaps between the boxes.
  moveSlider(w, "cluster_tolerance", 0.10);
  QVERIFY(shown.wait(kWaitMs));
  QCOMPARE(w.parameterPanel()->parameters().number("cluster_tolerance"), 0.10);
  QCOMPARE(w.segmentCount(), 1);
  QVERIFY(w.findChild<QLabel*>("segmentsLabel")->text().contains("1 objects"));

  moveSlider(w, "cluster_tolerance", 0.02);
  QVERIFY(shown.wait(kWaitMs));
  QCOMPARE(w.segmentCount(), 3);
}

void TstMainWindow::realScanSliderChangesSegmentCount() {
  RASOR_REQUIRE_DATA("mosd/learn/learn0.pcd");
  MainWindow w;
  w.setErrorDialogsEnabled(false);
  QVERIFY(w.setAlgorithm("euclidean"));
  QSignalSpy shown(&w, &MainWindow::segmentationShown);
  QVERIFY(w.openPath(QString::fromStdString(test::dataFile("mosd/learn/learn0.pcd"))));
  QCOMPARE(w.currentScan()->size(), std::size_t(640 * 480));
  QVERIFY(w.currentScan()->hasGroundTruth());
  QVERIFY(shown.wait(kWaitMs));
  const int before = w.segmentCount();
  QVERIFY2(before >= 2, qPrintable(QString("segments at defaults: %1").arg(before)));
  QVERIFY(w.findChild<QLabel*>("pointsLabel")->text().contains("307200"));

  moveSlider(w, "cluster_tolerance", 0.15);
  QVERIFY(shown.wait(kWaitMs));
  const int after = w.segmentCount();
  QVERIFY2(after != before, qPrintable(QString("segments %1 -> %2").arg(before).arg(after)));
  QVERIFY(after < before);  // a larger tolerance can only merge clusters
}

void TstMainWindow::latestRequestWins() {
  SegmentationWorker worker;
  QSignalSpy finished(&worker, &SegmentationWorker::finished);
  QSignalSpy superseded(&worker, &SegmentationWorker::superseded);
  QSignalSpy failed(&worker, &SegmentationWorker::failed);
  // A dense scan, so that every run takes far longer than issuing all requests.
  auto scan = std::make_shared<const Scan>(test::syntheticTabletop(0.002f));

  // Alternate between a tolerance that joins the boxes and one that separates them; the last
  // request separates them, so only its result can give 3 objects.
  const double tolerances[] = {0.02, 0.10, 0.02, 0.10, 0.10, 0.02};
  QElapsedTimer timer;
  timer.start();
  quint64 last = 0;
  for (double t : tolerances) last = worker.request(scan, "euclidean", euclideanWith(t));
  QVERIFY2(timer.elapsed() < 200, "request() must not wait for the segmentation");
  QCOMPARE(last, quint64(6));
  QCOMPARE(worker.latestRequestId(), last);

  // Every request ends exactly once; the newest one's result is the one delivered last.
  QTRY_COMPARE_WITH_TIMEOUT(finished.count() + superseded.count(), 6, kWaitMs);
  QVERIFY(!worker.busy());
  QCOMPARE(failed.count(), 0);
  QVERIFY(finished.count() >= 1);
  QCOMPARE(finished.last().at(0).value<quint64>(), last);
  const auto result = finished.last().at(1).value<SegmentationResult>();
  QCOMPARE(result.segmentation.objectCount(), std::size_t(3));
  QVERIFY(result.ms > 0);
  QVERIFY(result.scan == scan);  // the result names the scan it belongs to
  QSet<quint64> ended;
  quint64 previous = 0;
  for (const auto& args : finished) {
    const quint64 id = args.at(0).value<quint64>();
    QVERIFY(id > previous);  // results never arrive out of order
    previous = id;
    ended.insert(id);
  }
  for (const auto& args : superseded) ended.insert(args.at(0).value<quint64>());
  QCOMPARE(ended, (QSet<quint64>{1, 2, 3, 4, 5, 6}));
  // Outdated requests are dropped, not run to completion one after the other (a scheduler stall
  // between two request() calls may let one of them finish, hence >= 4 rather than == 5).
  QVERIFY2(superseded.count() >= 4, qPrintable(QString("superseded: %1").arg(superseded.count())));

  // After cancelAll the cancelled request reports no result; a later one does.
  const int done = finished.count();
  worker.request(scan, "euclidean", euclideanWith(0.02));
  worker.cancelAll();
  const quint64 again = worker.request(scan, "euclidean", euclideanWith(0.10));
  QTRY_COMPARE_WITH_TIMEOUT(finished.count(), done + 1, kWaitMs);
  QTRY_VERIFY_WITH_TIMEOUT(!worker.busy(), kWaitMs);
  QCOMPARE(finished.count(), done + 1);
  QCOMPARE(finished.last().at(0).value<quint64>(), again);
  QCOMPARE(finished.last().at(1).value<SegmentationResult>().segmentation.objectCount(), std::size_t(1));
}

void TstMainWindow::workerReportsFailures() {
  SegmentationWorker worker;
  QSignalSpy failed(&worker, &SegmentationWorker::failed);
  auto scan = std::make_shared<const Scan>(test::syntheticTabletop());
  const quint64 id = worker.request(scan, "no-such-algorithm", euclideanWith(0.02));
  // The worker thread emits directly into the spy, possibly before a wait() could start.
  QTRY_COMPARE_WITH_TIMEOUT(failed.count(), 1, kWaitMs);
  QCOMPARE(failed.front().at(0).value<quint64>(), id);
  QVERIFY(failed.front().at(1).toString().contains("no-such-algorithm"));
}

void TstMainWindow::openWrittenPcdWithGroundTruth() {
  QTemporaryDir dir;
  QVERIFY(dir.isValid());
  const Scan scan = test::syntheticTabletop();
  const QString path = dir.filePath("tabletop.pcd");
  saveLabelledPcd(path.toStdString(), *scan.cloud, {{"label", &scan.gt_labels}});

  MainWindow w;
  w.setErrorDialogsEnabled(false);
  QVERIFY(w.setAlgorithm("euclidean"));  // the known answer below is the baseline's
  QSignalSpy shown(&w, &MainWindow::segmentationShown);
  QSignalSpy scans(&w, &MainWindow::scanShown);
  QVERIFY(w.openPath(path));
  QCOMPARE(scans.count(), 1);
  QCOMPARE(w.currentScan()->size(), scan.size());
  QVERIFY(w.currentScan()->hasGroundTruth());
  QVERIFY(w.windowTitle().contains("tabletop"));
  QVERIFY(shown.wait(kWaitMs));
  QCOMPARE(w.segmentCount(), 3);

  w.setDisplayMode(MainWindow::DisplayMode::GroundTruth);
  QCOMPARE(w.displayModeCombo()->currentIndex(), 2);
  QVERIFY(w.cloudView()->showingLabels());
  w.displayModeCombo()->setCurrentIndex(0);
  QCOMPARE(w.displayMode(), MainWindow::DisplayMode::Rgb);
  QVERIFY(!w.cloudView()->showingLabels());
  w.displayModeCombo()->setCurrentIndex(1);
  QVERIFY(w.cloudView()->showingLabels());
  QCOMPARE(w.cloudView()->drawnPoints(), scan.size());
}

void TstMainWindow::openErrorsNameTheFile() {
  QTemporaryDir dir;
  QVERIFY(dir.isValid());
  const QString broken = dir.filePath("broken.pcd");
  {
    QFile f(broken);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
            "WIDTH 100\nHEIGHT 1\nPOINTS 100\nDATA ascii\n0 0 1\n0 0 2\n");
  }
  MainWindow w;
  w.setErrorDialogsEnabled(false);
  w.setScan(test::syntheticTabletop(), "synthetic");
  const std::size_t before = w.currentScan()->size();
  QSignalSpy errors(&w, &MainWindow::errorReported);

  QVERIFY(!w.openPath(broken));
  QCOMPARE(errors.count(), 1);
  QVERIFY2(w.lastError().contains("broken.pcd"), qPrintable(w.lastError()));
  QCOMPARE(w.currentScan()->size(), before);  // the previous scan stays

  QVERIFY(!w.openPath(dir.filePath("missing.ply")));
  QCOMPARE(errors.count(), 2);
  QVERIFY2(w.lastError().contains("missing.ply"), qPrintable(w.lastError()));

  const QString bad_json = dir.filePath("scene.json");
  {
    QFile f(bad_json);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("{ \"name\": \"x\", \"scans\": [ ");
  }
  QVERIFY(!w.openPath(bad_json));
  QCOMPARE(errors.count(), 3);
  QVERIFY2(w.lastError().contains("scene.json"), qPrintable(w.lastError()));
}

void TstMainWindow::cloudViewWithoutContext() {
  CloudView view;
  QVERIFY(!view.renderReady());
  QVERIFY(view.grabImage().isNull());
  QVERIFY(!view.saveImage(QString::fromStdString(test::outputPath("never_written.png"))));
  const Scan scan = test::syntheticTabletop();
  view.setScan(scan);
  QCOMPARE(view.drawnPoints(), scan.size());
  QVERIFY(!view.showLabels(std::vector<std::uint32_t>(3, 1)));  // wrong size: falls back to RGB
  QVERIFY(!view.showingLabels());
  QVERIFY(view.showLabels(scan.groundTruthObjects()));
  view.setPointSize(100);
  QCOMPARE(view.pointSize(), 20.0);
  view.resetCamera();
  view.clear();
  QCOMPARE(view.drawnPoints(), std::size_t(0));
  // Palette: label colours are distinct and saturated, label 0 is grey.
  QSet<QRgb> colours;
  for (std::uint32_t l = 1; l <= 24; ++l) {
    const QColor c = CloudView::labelColor(l);
    QVERIFY(c.hsvSaturationF() > 0.7);
    colours.insert(c.rgb());
  }
  QCOMPARE(colours.size(), 24);
  QCOMPARE(CloudView::labelColor(0).hsvSaturation(), 0);
}

void TstMainWindow::windowShowsWithoutOpenGl() {
  // The offscreen platform has no OpenGL: the window must still show (Qt 6.4 would crash
  // flushing a QOpenGLWidget there) and keep working, with the view detached from the window.
  if (CloudView::openGlAvailable()) QSKIP("this platform has OpenGL; the render tests cover it");
  MainWindow w;
  w.setErrorDialogsEnabled(false);
  QVERIFY(w.setAlgorithm("euclidean"));
  QVERIFY(w.findChild<QWidget*>("cloudViewPlaceholder"));
  QVERIFY(!w.findChild<CloudView*>());
  w.show();
  QVERIFY(QTest::qWaitForWindowExposed(&w));
  QSignalSpy shown(&w, &MainWindow::segmentationShown);
  w.setScan(test::syntheticTabletop(), "synthetic");
  QVERIFY(shown.wait(kWaitMs));
  moveSlider(w, "cluster_tolerance", 0.10);
  QVERIFY(shown.wait(kWaitMs));
  QCOMPARE(w.segmentCount(), 1);
  QVERIFY(!w.grab().isNull());
  QVERIFY(w.cloudView()->grabImage().isNull());
}

QTEST_MAIN(TstMainWindow)
#include "tst_main_window.moc"
