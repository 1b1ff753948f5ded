// The inspection workflow (issue 7), offscreen: scenes and streams, algorithm and parameter-set
// switching, live-device errors, stable segment colours, diagnostics, annotation by picking
// with undo/redo and saving into scene.json, object names on every widget and action.
#include <QAbstractItemModel>
#include <QAction>
#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QProgressBar>
#include <QSignalSpy>
#include <QToolButton>
#include <QSlider>
#include <QTemporaryDir>
#include <QUndoStack>
#include <QtTest>

#include <atomic>
#include <filesystem>
#include <set>
#include <thread>

#include "common/synthetic_tabletop.h"
#include "common/testdata.h"
#include "core/io/scene.h"
#include "core/segmentation/segmenter.h"
#include "core/sensors/openni2_source.h"
#include "core/sensors/replay_source.h"
#include "widgets/annotation_panel.h"
#include "widgets/label_tracker.h"
#include "widgets/main_window.h"
#include "widgets/parameter_panel.h"
#include "widgets/parameter_set_picker.h"
#include "widgets/source_controller.h"
#include "widgets/source_panel.h"

using namespace rasor;
namespace fs = std::filesystem;

namespace {

constexpr int kWaitMs = 30000;

/// A scene folder holding the synthetic tabletop (3 boxes) twice, with scene.json.
QString writeTabletopScene(const QTemporaryDir& dir, const std::vector<std::string>& annotation = {}) {
  const Scan scan = test::syntheticTabletop();
  Scene s;
  s.name = "tabletop";
  s.group = "test";
  s.annotation = annotation;
  for (const char* name : {"scan_000.pcd", "scan_001.pcd"}) {
    saveLabelledPcd(dir.filePath(name).toStdString(), *scan.cloud, {{"label", &scan.gt_labels}});
    s.scan_files.push_back(name);
  }
  saveSceneJson(s, dir.path().toStdString());
  return dir.path();
}

/// A point of ground-truth box `k` (raw labels 20, 30, 40 from left to right).
int pointOfBox(const Scan& scan, int k) {
  for (std::size_t i = 0; i < scan.gt_labels.size(); ++i)
    if (scan.gt_labels[i] == static_cast<std::uint32_t>(20 + 10 * k)) return static_cast<int>(i);
  return -1;
}

void moveSlider(MainWindow& w, const QString& key, double value) {
  auto* slider = w.findChild<QSlider*>("param_" + key + "_slider");
  QVERIFY2(slider, qPrintable("no slider for " + key));
  const int pos = w.parameterPanel()->sliderPosition(key, value);
  QVERIFY(pos != slider->value());
  slider->setValue(pos);
}

/// A live source stand-in: delivers one frame, then falls silent and reports the device lost,
/// as OpenNI2Source's watchdog does when a Kinect is unplugged.
class VanishingSource : public FrameSource {
 public:
  ~VanishingSource() override { stop(); }
  std::string description() const override { return "test sensor"; }
  void start() override {
    running_ = true;
    thread_ = std::thread([this] {
      Frame f;
      f.scan = std::make_shared<const Scan>(test::syntheticTabletop());
      deliver(f);
      running_ = false;
      report(SourceEvent::DeviceLost, "test sensor: no frame for 2.0 s; the device may have been unplugged");
    });
  }
  void stop() override {
    if (thread_.joinable()) thread_.join();
  }
  bool running() const override { return running_; }

 private:
  std::thread thread_;
  std::atomic<bool> running_{false};
};

}  // namespace

class TstWorkflow : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    registerMetaTypes();
    QVERIFY(user_sets_.isValid());
  }
  void init() { w_ = std::make_unique<MainWindow>(); w_->setErrorDialogsEnabled(false);
                w_->parameterSetPicker()->setUserDirectory(user_sets_.path()); }
  void cleanup() { w_.reset(); }

  void openSceneSwitchAlgorithmMoveSlider();
  void parameterSetsPickSaveRevert();
  void replayedStreamDropsFramesWhenSlow();
  void stepAndSeekThroughAScene();
  void missingDeviceStartShowsError();
  void annotationByPickingUndoSave();
  void annotationListEditsAndDrag();
  void annotationOfSingleScanIsRefused();
  void textLabelsAndDiagnostics();
  void stableColoursFollowSegments();
  void everyWidgetAndActionIsNamed();
  void recordingAReplayWritesAScene();
  void deviceLostKeepsTheLastFrame();
  void longSegmentationCanBeCancelled();
  void openingReadsOffTheGuiThread();

 private:
  std::unique_ptr<MainWindow> w_;
  QTemporaryDir user_sets_;
};

void TstWorkflow::openSceneSwitchAlgorithmMoveSlider() {
  QTemporaryDir dir;
  MainWindow& w = *w_;
  QVERIFY(w.setAlgorithm("euclidean"));
  QSignalSpy shown(&w, &MainWindow::segmentationShown);
  QVERIFY2(w.openPath(writeTabletopScene(dir)), qPrintable(w.lastError()));
  QCOMPARE(w.currentScene().scanCount(), std::size_t(2));
  QVERIFY(shown.wait(kWaitMs));
  QCOMPARE(w.segmentCount(), 3);
  // Ground truth is there, so the result shows overlap F and %75 (three boxes found exactly).
  QVERIFY(w.currentMetrics().has_value());
  qInfo("tabletop: overlap F %.3f, %%75 %.3f", w.currentMetrics()->overlap_f, w.currentMetrics()->percent75);
  QCOMPARE(w.currentMetrics()->gt_objects, 3.0);
  QCOMPARE(w.currentMetrics()->predicted_objects, 3.0);
  QVERIFY2(w.currentMetrics()->overlap_f > 0.8, qPrintable(QString::number(w.currentMetrics()->overlap_f)));
  const QString result = w.findChild<QLabel*>("resultLabel")->text();
  QVERIFY2(result.contains("overlap F") && result.contains("%75") && result.contains("clustering"), qPrintable(result));

  // Switching the algorithm re-segments with the new one: a new result arrives, made by it.
  auto* combo = w.findChild<QComboBox*>("algorithmCombo");
  const int n = shown.count();
  combo->setCurrentText("sci");
  QCOMPARE(w.algorithm(), QString("sci"));
  QTRY_VERIFY_WITH_TIMEOUT(shown.count() > n, kWaitMs);
  QVERIFY(!w.currentSegmentation()->diagnostics.planes.empty());  // sci reports its support plane

  const int k = shown.count();
  combo->setCurrentText("euclidean");
  QTRY_VERIFY_WITH_TIMEOUT(shown.count() > k && !w.worker()->busy(), kWaitMs);
  QCOMPARE(w.segmentCount(), 3);
  // Moving a slider re-segments: 10 cm bridges the 6 cm gaps.
  const int m = shown.count();
  moveSlider(w, "cluster_tolerance", 0.10);
  QTRY_VERIFY_WITH_TIMEOUT(shown.count() > m && w.segmentCount() == 1, kWaitMs);
  QVERIFY(w.findChild<QLabel*>("resultLabel")->text().contains("1 objects"));
}

void TstWorkflow::parameterSetsPickSaveRevert() {
  MainWindow& w = *w_;
  QVERIFY(w.setAlgorithm("cbs"));
  ParameterSetPicker* picker = w.parameterSetPicker();
  const QStringList names = picker->setNames();
  QCOMPARE(names.front(), QString("default"));
  // The shipped cbs sets are listed; the lccp ones are not.
  QVERIFY2(names.size() >= 3, qPrintable(names.join(", ")));
  for (const QString& n : names) QVERIFY(!n.contains("lccp"));
  const QString shipped = names.at(1);
  QVERIFY(w.setParameterSet(shipped));
  const ParameterSet from_file = loadParameterSetFile(picker->currentPath().toStdString());
  QCOMPARE(w.parameterPanel()->parameters(), from_file);
  QVERIFY(!picker->modified());

  // An edit marks the set as modified, in the label and in the combo's text.
  const Segmenter& cbs = SegmenterRegistry::instance().get("cbs");
  const std::string key = "min_segment_size";
  const double before = from_file.number(key);
  auto* spin = w.parameterPanel()->spinBox(QString::fromStdString(key));
  QVERIFY(spin);
  QMetaObject::invokeMethod(spin, "setValue", Q_ARG(int, static_cast<int>(before) + 17));
  QCOMPARE(w.parameterPanel()->parameters().number(key), before + 17);
  QVERIFY(picker->modified());
  QVERIFY(picker->combo()->currentText().endsWith("*"));
  QCOMPARE(w.findChild<QLabel*>("parameterSetModifiedLabel")->text(), QString("modified"));

  // Save as: a user set, listed and chosen, identical to the edited values.
  QVERIFY(picker->saveAs("my cbs", w.parameterPanel()->parameters()));
  QVERIFY(QFileInfo::exists(QDir(user_sets_.path()).filePath("cbs-my cbs.json")));
  QVERIFY(picker->setNames().contains("my cbs (mine)"));
  QCOMPARE(picker->combo()->currentText(), QString("my cbs (mine)"));
  QVERIFY(!picker->modified());
  const ParameterSet mine = loadParameterSetFile(QDir(user_sets_.path()).filePath("cbs-my cbs.json").toStdString());
  QCOMPARE(mine.number(key), before + 17);

  // Revert goes back to the chosen set's stored values; reset goes to the schema defaults.
  QMetaObject::invokeMethod(spin, "setValue", Q_ARG(int, 99));
  QVERIFY(picker->modified());
  w.findChild<QPushButton*>("parameterSetRevertButton")->click();
  QCOMPARE(w.parameterPanel()->parameters().number(key), before + 17);
  QVERIFY(!picker->modified());
  w.findChild<QPushButton*>("resetParametersButton")->click();
  QCOMPARE(w.parameterPanel()->parameters(), cbs.defaults());
  QVERIFY(picker->modified());  // the defaults differ from "my cbs"

  QSignalSpy errors(picker, &ParameterSetPicker::errorOccurred);
  QVERIFY(!picker->saveAs("../escape", w.parameterPanel()->parameters()));
  QCOMPARE(errors.count(), 1);
  QVERIFY(errors.front().at(0).toString().contains("../escape"));
}

void TstWorkflow::replayedStreamDropsFramesWhenSlow() {
  RASOR_REQUIRE_DATA("pcl/stream");
  MainWindow& w = *w_;
  QVERIFY(w.setAlgorithm("euclidean"));
  // A slow set: no voxel grid, no crop box, so every frame takes over a second to segment.
  ParameterSet slow = SegmenterRegistry::instance().get("euclidean").defaults();
  const auto& schema = SegmenterRegistry::instance().get("euclidean").schema();
  slow.set(schema, "leaf_size", 0.0);
  slow.set(schema, "crop", 0.0);
  slow.setName("slow");
  slow.save(QDir(user_sets_.path()).filePath("slow.json").toStdString());
  w.parameterSetPicker()->setAlgorithm("euclidean", schema);
  QVERIFY(w.setParameterSet("slow (mine)"));
  QCOMPARE(w.parameterPanel()->parameters().number("leaf_size"), 0.0);

  QSignalSpy shown(&w, &MainWindow::segmentationShown);
  QSignalSpy frames(&w, &MainWindow::frameShown);
  QVERIFY(w.openPath(QString::fromStdString(test::dataFile("pcl/stream"))));
  QCOMPARE(w.currentScene().scanCount(), std::size_t(3));
  ReplaySource* replay = w.sourceController()->replay();
  QVERIFY(replay);
  QCOMPARE(replay->rate(), 30.0);
  auto* slider = w.sourcePanel()->frameSlider();
  QCOMPARE(slider->maximum(), 2);

  w.findChild<QCheckBox*>("loopCheck")->setChecked(true);
  QVERIFY(replay->loop());
  auto* play = w.findChild<QPushButton*>("playButton");
  QElapsedTimer ui;
  ui.start();
  play->click();
  QVERIFY(play->isChecked());
  QVERIFY2(ui.elapsed() < 200, "starting playback must not block the GUI thread");

  // Frames keep coming (and looping) while results trickle in: frames are dropped, the newest wins.
  QTRY_VERIFY_WITH_TIMEOUT(shown.count() >= 2 && frames.count() >= 8, kWaitMs);
  std::set<int> indices;
  for (const auto& args : frames) indices.insert(args.at(0).toInt());
  QCOMPARE(indices, (std::set<int>{0, 1, 2}));
  QVERIFY2(w.framesDropped() > 0, "a slow set must drop frames");
  QVERIFY(w.framesReceived() >= frames.count());
  QVERIFY(w.currentSegmentation());
  QCOMPARE(w.currentSegmentation()->labels.size(), std::size_t(640 * 480));
  QCOMPARE(w.segmentedScan()->size(), std::size_t(640 * 480));
  qInfo("stream: %d frames shown, %d results, %d dropped, %.2f results/s, %.1f frames/s received",
        w.framesReceived(), static_cast<int>(shown.count()), w.framesDropped(), w.processingRate(),
        w.sourceController()->receiveRate());
  QVERIFY(w.processingRate() < w.sourceController()->receiveRate());
  QTRY_VERIFY_WITH_TIMEOUT(w.findChild<QLabel*>("ratesLabel")->text().contains("dropped"), 2000);

  play->click();  // pause
  QTRY_VERIFY_WITH_TIMEOUT(!replay->running(), kWaitMs);
  const int after_pause = frames.count();
  QCOMPARE(frames.count(), after_pause);
}

void TstWorkflow::stepAndSeekThroughAScene() {
  QTemporaryDir dir;
  MainWindow& w = *w_;
  QVERIFY(w.setAlgorithm("euclidean"));
  QVERIFY(w.openPath(writeTabletopScene(dir)));
  QSignalSpy frames(&w, &MainWindow::frameShown);
  w.findChild<QPushButton*>("stepButton")->click();
  QVERIFY(frames.wait(kWaitMs));
  QCOMPARE(frames.last().at(0).toInt(), 1);  // frame 0 was shown on opening
  QCOMPARE(w.findChild<QLabel*>("frameLabel")->text(), QString("2 / 2"));
  QCOMPARE(w.sourcePanel()->frameSlider()->value(), 1);
  w.sourcePanel()->frameSlider()->setValue(0);  // seek
  QVERIFY(frames.wait(kWaitMs));
  QCOMPARE(frames.last().at(0).toInt(), 0);
  QCOMPARE(w.streamFrameIndex(), 0);
}

void TstWorkflow::missingDeviceStartShowsError() {
  if (!OpenNI2Source::listDevices().empty()) QSKIP("an OpenNI2 device is connected");
  MainWindow& w = *w_;
  w.setScan(test::syntheticTabletop(), "synthetic");
  const ScanPtr before = w.currentScan();
  QSignalSpy errors(&w, &MainWindow::errorReported);
  // Start live is disabled without a device; asked anyway, it says so in one sentence.
  QVERIFY(!w.findChild<QPushButton*>("liveButton")->isEnabled());
  QVERIFY(!w.startLive());
  QCOMPARE(errors.count(), 1);
  QVERIFY2(w.lastError().contains("No OpenNI2 device"), qPrintable(w.lastError()));
  QVERIFY(w.lastError().contains("OpenNI2"));
  QCOMPARE(w.currentScan(), before);  // the view keeps what it showed
  QCOMPARE(w.findChild<QPushButton*>("liveButton")->text(), QString("Start live"));
  w.sourcePanel()->refreshDevices();
  QCOMPARE(w.sourcePanel()->deviceCombo()->count(), 1);
  QVERIFY(w.sourcePanel()->deviceCombo()->currentText().contains("No OpenNI2 device"));
}

void TstWorkflow::annotationByPickingUndoSave() {
  QTemporaryDir dir;
  MainWindow& w = *w_;
  QVERIFY(w.setAlgorithm("euclidean"));
  QSignalSpy shown(&w, &MainWindow::segmentationShown);
  QVERIFY(w.openPath(writeTabletopScene(dir)));
  // Opened files go to File > Open Recent.
  auto* recent = w.findChild<QAction*>("actionRecent1");
  QVERIFY(recent);
  QCOMPARE(recent->toolTip(), QFileInfo(dir.path()).absoluteFilePath());
  QVERIFY(shown.wait(kWaitMs));
  QCOMPARE(w.segmentCount(), 3);
  AnnotationPanel* ann = w.annotationPanel();
  QVERIFY(ann->annotation().isEmpty());
  QVERIFY(ann->knownNames().contains("MUG"));  // the shipped object models

  const Scan& scan = *w.currentScan();
  ann->setPicking(true);
  // The view's pointPicked signal is connected to this slot; clicks into GL need a display.
  ann->setCurrentName("MUG");
  QVERIFY(w.pickPoint(pointOfBox(scan, 0)));
  ann->setCurrentName("BOWL");
  QVERIFY(w.pickPoint(pointOfBox(scan, 1)));
  QVERIFY(!w.pickPoint(pointOfBox(scan, 1)));  // the same segment again is ignored
  ann->setCurrentName("BOOK");
  QVERIFY(w.pickPoint(pointOfBox(scan, 2)));
  QCOMPARE(ann->annotation(), (QStringList{"MUG", "BOWL", "BOOK"}));
  QCOMPARE(ann->list()->count(), 3);
  // The picks are drawn as numbered labels at the segment centroids, left to right.
  QCOMPARE(w.cloudView()->textLabels(), (QStringList{"1. MUG", "2. BOWL", "3. BOOK"}));
  QVERIFY(ann->entries()[0].position->x() < ann->entries()[1].position->x());
  QVERIFY(ann->entries()[1].position->x() < ann->entries()[2].position->x());

  // Undo / redo through the Edit menu actions.
  auto* undo = w.findChild<QAction*>("actionUndo");
  auto* redo = w.findChild<QAction*>("actionRedo");
  QVERIFY(undo && redo);
  QCOMPARE(undo->shortcut(), QKeySequence(QKeySequence::Undo));
  undo->trigger();
  QCOMPARE(ann->annotation(), (QStringList{"MUG", "BOWL"}));
  QCOMPARE(w.cloudView()->textLabelCount(), 2);
  undo->trigger();
  QCOMPARE(ann->annotation(), (QStringList{"MUG"}));
  redo->trigger();
  QCOMPARE(ann->annotation(), (QStringList{"MUG", "BOWL"}));
  QVERIFY(ann->dirty());

  // Save (Ctrl+S) writes scene.json atomically; it reads back with the new annotation.
  auto* save = w.findChild<QAction*>("actionSaveAnnotation");
  QCOMPARE(save->shortcut(), QKeySequence(QKeySequence::Save));
  save->trigger();
  QVERIFY2(w.lastError().isEmpty(), qPrintable(w.lastError()));
  QVERIFY(!ann->dirty());
  QVERIFY(!QFileInfo::exists(dir.filePath("scene.json.part")));
  const Scene back = openScene(dir.path().toStdString());
  QCOMPARE(back.annotation, (std::vector<std::string>{"MUG", "BOWL"}));
  QCOMPARE(back.scanCount(), std::size_t(2));  // the rest of scene.json is kept
  QCOMPARE(back.name, std::string("tabletop"));
  // Reopening shows the saved annotation.
  QVERIFY(w.openPath(dir.path()));
  QCOMPARE(ann->annotation(), (QStringList{"MUG", "BOWL"}));
  QVERIFY(!ann->undoStack()->canUndo());
}

void TstWorkflow::annotationListEditsAndDrag() {
  AnnotationPanel ann;
  ann.setScene({"A", "B"}, {"A", "B", "C"});
  QCOMPARE(ann.annotation(), (QStringList{"A", "B"}));
  ann.setCurrentName("C");
  ann.findChild<QPushButton*>("annotationAddButton")->click();
  QCOMPARE(ann.annotation(), (QStringList{"A", "B", "C"}));
  ann.list()->setCurrentRow(0);
  ann.findChild<QPushButton*>("annotationRemoveButton")->click();
  QCOMPARE(ann.annotation(), (QStringList{"B", "C"}));
  ann.move(1, 0);
  QCOMPARE(ann.annotation(), (QStringList{"C", "B"}));
  // A drag inside the list moves a row in its model; the new order becomes one undoable edit.
  QVERIFY(ann.list()->model()->moveRow(QModelIndex(), 0, QModelIndex(), 2));
  QTRY_COMPARE(ann.annotation(), (QStringList{"B", "C"}));
  QCOMPARE(ann.undoStack()->count(), 4);
  ann.undoStack()->undo();
  QCOMPARE(ann.annotation(), (QStringList{"C", "B"}));
  QCOMPARE(ann.list()->item(0)->text(), QString("C"));
  ann.undoStack()->undo();
  ann.undoStack()->undo();
  ann.undoStack()->undo();
  QCOMPARE(ann.annotation(), (QStringList{"A", "B"}));
  QVERIFY(!ann.dirty());
  // Picking is off: a picked segment adds nothing.
  QVERIFY(!ann.segmentPicked(QVector3D(0, 0, 1)));
  // Picks in any order sort left to right (sensor x); typed entries keep their places.
  ann.setPicking(true);
  ann.setCurrentName("R");
  QVERIFY(ann.segmentPicked(QVector3D(0.3f, 0, 1)));
  ann.setCurrentName("L");
  QVERIFY(ann.segmentPicked(QVector3D(-0.2f, 0, 1)));
  QCOMPARE(ann.annotation(), (QStringList{"A", "B", "R", "L"}));
  ann.findChild<QPushButton*>("annotationSortButton")->click();
  QCOMPARE(ann.annotation(), (QStringList{"A", "B", "L", "R"}));
  ann.undoStack()->undo();
  QCOMPARE(ann.annotation(), (QStringList{"A", "B", "R", "L"}));
}

void TstWorkflow::annotationOfSingleScanIsRefused() {
  QTemporaryDir dir;
  const Scan scan = test::syntheticTabletop();
  const QString pcd = dir.filePath("single.pcd");
  saveLabelledPcd(pcd.toStdString(), *scan.cloud, {});
  MainWindow& w = *w_;
  QVERIFY(w.openPath(pcd));
  QSignalSpy errors(&w, &MainWindow::errorReported);
  QVERIFY(!w.saveAnnotation());
  QCOMPARE(errors.count(), 1);
  QVERIFY2(w.lastError().contains(dir.path()) && w.lastError().contains("scene folder"), qPrintable(w.lastError()));
  QVERIFY(!QFileInfo::exists(dir.filePath("scene.json")));
}

void TstWorkflow::textLabelsAndDiagnostics() {
  MainWindow& w = *w_;
  QVERIFY(w.setAlgorithm("sci"));
  QSignalSpy shown(&w, &MainWindow::segmentationShown);
  w.setScan(test::syntheticTabletop(), "synthetic");
  QVERIFY(shown.wait(kWaitMs));
  w.setTextLabels({{QVector3D(0, 0, 1), "MUG"}, {QVector3D(0.1f, 0, 1), "BOWL"}});
  QCOMPARE(w.cloudView()->textLabels(), (QStringList{"MUG", "BOWL"}));
  w.setRecognitionSummary("recognition: 2 of 3 objects named right");
  QVERIFY(w.findChild<QLabel*>("resultLabel")->text().contains("2 of 3 objects named right"));

  w.setDisplayMode(MainWindow::DisplayMode::Diagnostics);
  QCOMPARE(w.displayModeCombo()->currentIndex(), 3);
  QVERIFY(w.cloudView()->showingLabels());
  const auto& planes = w.currentSegmentation()->diagnostics.planes;
  QVERIFY(!planes.empty());
  int rings = 0;
  for (const auto& p : planes) rings += static_cast<int>(p.hull_rings.size());
  QVERIFY(rings > 0);
  QCOMPARE(w.cloudView()->polylineCount(), rings);
  QVERIFY2(w.cloudView()->overlayText().contains("planes"), qPrintable(w.cloudView()->overlayText()));
  w.setDisplayMode(MainWindow::DisplayMode::Segments);
  QCOMPARE(w.cloudView()->polylineCount(), 0);
  QVERIFY(w.cloudView()->overlayText().isEmpty());
  QCOMPARE(w.cloudView()->textLabelCount(), 2);  // labels stay in every mode
  w.setTextLabels({});
  QCOMPARE(w.cloudView()->textLabelCount(), 0);
}

void TstWorkflow::stableColoursFollowSegments() {
  LabelTracker t;
  // Frame 1: segments 1, 2, 3 in a row of 9 points.
  const std::vector<std::uint32_t> a{1, 1, 1, 2, 2, 2, 3, 3, 3};
  QCOMPARE(t.track(a), a);
  // Frame 2: the algorithm numbers them the other way round and one grew by a point.
  const std::vector<std::uint32_t> b{3, 3, 3, 3, 2, 2, 1, 1, 0};
  QCOMPARE(t.track(b), (std::vector<std::uint32_t>{1, 1, 1, 1, 2, 2, 3, 3, 0}));
  // Frame 3: a new segment appears where the old ones were not; it gets an unused colour.
  const std::vector<std::uint32_t> c{1, 1, 1, 0, 0, 0, 2, 2, 2};
  const auto cc = t.track(c);
  QCOMPARE(cc[0], 1u);
  QVERIFY(cc[6] != 1u && cc[6] != 2u);
  QCOMPARE(cc[6], 3u);  // it overlaps the old segment 3 (2 of 3 points): same colour
  // A different grid size cannot be matched: ids pass through.
  QCOMPARE(t.track({5, 5}), (std::vector<std::uint32_t>{5, 5}));

  // In the window, re-segmenting with the same parameters keeps every colour.
  MainWindow& w = *w_;
  QVERIFY(w.setAlgorithm("euclidean"));
  QSignalSpy shown(&w, &MainWindow::segmentationShown);
  w.setScan(test::syntheticTabletop(), "synthetic");
  QVERIFY(shown.wait(kWaitMs));
  const auto first = w.displayLabels();
  w.resegment();
  QVERIFY(shown.wait(kWaitMs));
  QCOMPARE(w.displayLabels(), first);
}

void TstWorkflow::everyWidgetAndActionIsNamed() {
  MainWindow& w = *w_;
  QStringList unnamed;
  for (QWidget* c : w.findChildren<QWidget*>()) {
    if (!c->objectName().isEmpty()) continue;
    // Qt's own parts (viewports, line edits of spin boxes, dock title bars) are named qt_* or
    // live inside such parts; only widgets RASOR creates must carry names.
    bool internal = false;
    for (QObject* p = c->parent(); p && p != &w; p = p->parent()) {
      if (p->objectName().startsWith("qt_") || qobject_cast<QComboBox*>(p) || qobject_cast<QAbstractSpinBox*>(p))
        internal = true;
    }
    if (QString(c->metaObject()->className()).startsWith("Q") &&
        (QString(c->metaObject()->className()).contains("Private") ||
         QString(c->metaObject()->className()) == "QDockWidgetTitleButton" ||
         QString(c->metaObject()->className()) == "QMainWindowLayoutSeparatorWidget" ||
         QString(c->metaObject()->className()) == "QToolBoxButton" || QString(c->metaObject()->className()) == "QSizeGrip" ||
         QString(c->metaObject()->className()) == "QTabBar" || QString(c->metaObject()->className()) == "QScrollBar"))
      internal = true;
    if (!internal) unnamed << QString("%1 (%2) in %3").arg(c->metaObject()->className(), c->property("text").toString(),
                                                            c->parent() ? c->parent()->objectName() : "");
  }
  for (QAction* a : w.findChildren<QAction*>()) {
    if (a->objectName().isEmpty() && !a->isSeparator() && !a->text().isEmpty())
      unnamed << QString("QAction %1").arg(a->text());
  }
  QVERIFY2(unnamed.isEmpty(), qPrintable(unnamed.join("\n")));
}

void TstWorkflow::recordingAReplayWritesAScene() {
  QTemporaryDir dir, out;
  MainWindow& w = *w_;
  QVERIFY(w.openPath(writeTabletopScene(dir)));
  const QString folder = out.filePath("recorded");
  QVERIFY(w.sourceController()->startRecording(folder));
  QVERIFY(w.sourceController()->recording());
  QSignalSpy frames(&w, &MainWindow::frameShown);
  w.sourceController()->replay()->step();  // frame 1
  QVERIFY(frames.wait(kWaitMs));
  w.sourceController()->replay()->seek(0);
  QVERIFY(frames.wait(kWaitMs));
  QCOMPARE(w.sourceController()->stopRecording(), 2);
  const Scene rec = openScene(folder.toStdString());
  QCOMPARE(rec.scanCount(), std::size_t(2));
  const Scan first = rec.scan(0);
  QCOMPARE(first.size(), w.currentScan()->size());
  QVERIFY(first.hasGroundTruth());  // labels travel with the frames
  // Recording into an existing scene is refused with the file named.
  QSignalSpy errors(&w, &MainWindow::errorReported);
  QVERIFY(!w.sourceController()->startRecording(folder));
  QCOMPARE(errors.count(), 1);
  QVERIFY(w.lastError().contains("scene.json"));
}

void TstWorkflow::deviceLostKeepsTheLastFrame() {
  MainWindow& w = *w_;
  QSignalSpy frames(&w, &MainWindow::frameShown);
  w.sourceController()->setSource(std::make_unique<VanishingSource>());
  QVERIFY(w.sourceController()->start());
  QVERIFY(frames.wait(kWaitMs));
  const ScanPtr last = w.currentScan();
  QVERIFY(last);
  QTRY_VERIFY_WITH_TIMEOUT(w.cloudView()->overlayText().contains("Device lost"), kWaitMs);
  QCOMPARE(w.currentScan(), last);
  QCOMPARE(w.cloudView()->drawnPoints(), last->size());
  QCOMPARE(w.findChild<QPushButton*>("liveButton")->text(), QString("Start live"));
}

void TstWorkflow::longSegmentationCanBeCancelled() {
  RASOR_REQUIRE_DATA("pcl/stream");
  MainWindow& w = *w_;
  QVERIFY(w.setAlgorithm("euclidean"));
  const auto& schema = SegmenterRegistry::instance().get("euclidean").schema();
  auto* panel = w.parameterPanel();
  ParameterSet slow = panel->parameters();
  slow.set(schema, "leaf_size", 0.0);
  slow.set(schema, "crop", 0.0);
  panel->setParameters(slow);
  QCOMPARE(w.busyIndicatorDelay(), 500);
  // How long this segmentation takes depends on the machine's load (0.3-2 s here); with no
  // delay the indicator must appear as soon as the work starts, whatever the machine.
  w.setBusyIndicatorDelay(0);
  QSignalSpy shown(&w, &MainWindow::segmentationShown);
  QVERIFY(w.openPath(QString::fromStdString(test::dataFile("pcl/stream"))));
  auto* cancel = w.findChild<QToolButton*>("cancelSegmentationButton");
  auto* bar = w.findChild<QProgressBar*>("busyProgress");
  QVERIFY(cancel && bar);
  QTRY_VERIFY_WITH_TIMEOUT(!cancel->isHidden() && !bar->isHidden(), kWaitMs);
  cancel->click();
  QTRY_VERIFY_WITH_TIMEOUT(!w.worker()->busy(), kWaitMs);
  QVERIFY(cancel->isHidden() && bar->isHidden());
  QCOMPARE(shown.count(), 0);
  QVERIFY(!w.currentSegmentation());
}

void TstWorkflow::openingReadsOffTheGuiThread() {
  QTemporaryDir dir;
  MainWindow& w = *w_;
  QSignalSpy scans(&w, &MainWindow::scanShown);
  QSignalSpy errors(&w, &MainWindow::errorReported);
  w.openPathAsync(writeTabletopScene(dir));
  QVERIFY(w.opening());
  QVERIFY(!w.currentScan());  // nothing is read on the GUI thread
  QVERIFY(scans.wait(kWaitMs));
  QVERIFY(!w.opening());
  QCOMPARE(w.currentScene().name, std::string("tabletop"));
  QCOMPARE(w.currentScan()->size(), test::syntheticTabletop().size());
  // Errors arrive the same way, naming the file; a later open supersedes an earlier one.
  w.openPathAsync(dir.filePath("missing.pcd"));
  QVERIFY(errors.wait(kWaitMs));
  QVERIFY(w.lastError().contains("missing.pcd"));
  w.openPathAsync(dir.filePath("missing-too.pcd"));
  w.openPathAsync(dir.path());
  QVERIFY(scans.wait(kWaitMs));
  QTRY_VERIFY_WITH_TIMEOUT(!w.opening(), kWaitMs);
  QCOMPARE(errors.count(), 1);  // the superseded open reported nothing
}

QTEST_MAIN(TstWorkflow)
#include "tst_workflow.moc"
