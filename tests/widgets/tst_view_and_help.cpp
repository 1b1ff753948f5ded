// The view and the help of the daily-use GUI (issue 16), offscreen: the best shipped algorithm at
// start, the camera pivots on and frames the objects (not the back wall), one wheel notch zooms
// 1.1x, a pick and a recognised name of one segment share one label, "Ground truth" colouring
// without labels says so, the newest stream frame is shown before its own result, and the Help
// menu lists the shortcuts and the library versions.
#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QMenu>
#include <QMenuBar>
#include <QPushButton>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QWheelEvent>
#include <QtTest>

#include <pcl/pcl_config.h>
#include <vtkCamera.h>
#include <vtkRenderer.h>
#include <vtkVersion.h>

#include "common/synthetic_tabletop.h"
#include "core/io/scene.h"
#include "core/segmentation/segmenter.h"
#include "widgets/annotation_panel.h"
#include "widgets/cloud_view.h"
#include "widgets/help_menu.h"
#include "widgets/label_layout.h"
#include "widgets/main_window.h"
#include "widgets/object_framing.h"
#include "widgets/source_controller.h"
#include "core/sensors/replay_source.h"

using namespace rasor;

namespace {

constexpr int kWaitMs = 30000;

void sendWheel(QWidget* target, int notches) {
  const QPoint pos = target->rect().center();
  QWheelEvent e(pos, target->mapToGlobal(pos), QPoint(), QPoint(0, 120 * notches), Qt::NoButton, Qt::NoModifier,
                Qt::NoScrollPhase, false);
  QApplication::sendEvent(target, &e);
}

bool inside(const QVector3D& p, const ObjectBounds& b) {
  constexpr float e = 1e-3f;
  return p.x() >= b.lo.x() - e && p.x() <= b.hi.x() + e && p.y() >= b.lo.y() - e && p.y() <= b.hi.y() + e &&
         p.z() >= b.lo.z() - e && p.z() <= b.hi.z() + e;
}

/// The synthetic tabletop as an organized grid (as a sensor delivers it), shifted by `dx` m.
Scan organizedTabletop(float dx) {
  Scan s = test::syntheticTabletop();
  const std::uint32_t rows = 4;
  const std::size_t n = s.cloud->size() / rows * rows;
  auto cloud = std::make_shared<Cloud>(*s.cloud);
  cloud->resize(n);
  cloud->width = static_cast<std::uint32_t>(n / rows);
  cloud->height = rows;
  cloud->is_dense = false;
  for (auto& p : *cloud) p.x += dx;
  s.cloud = cloud;
  s.gt_labels.resize(n);
  return s;
}

/// The tabletop in front of a sparse back wall 3 m away (5 cm grid: no cluster, no object), as
/// in a room scan: the middle of the whole cloud's depth is then far behind the objects.
Scan tabletopBeforeAWall() {
  Scan s = test::syntheticTabletop();
  for (float x = -1.0f; x <= 1.0f; x += 0.05f)
    for (float y = -1.0f; y <= 0.25f; y += 0.05f) {
      PointT p;
      p.x = x;
      p.y = y;
      p.z = 3.0f;
      p.r = p.g = p.b = 200;
      p.a = 255;
      s.cloud->push_back(p);
      s.gt_labels.push_back(0);
    }
  s.cloud->width = static_cast<std::uint32_t>(s.cloud->size());
  s.cloud->height = 1;
  return s;
}

}  // namespace

class TstViewAndHelp : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() { registerMetaTypes(); }
  void init() {
    w_ = std::make_unique<MainWindow>();
    w_->setErrorDialogsEnabled(false);
  }
  void cleanup() { w_.reset(); }

  void startsWithTheBestShippedAlgorithm();
  void cameraPivotsOnAndFramesTheObjects();
  void wheelNotchZooms1_1x();
  void pickAndRecognitionShareOneLabel();
  void mergeLabelsKeepsDistantLabelsApart();
  void groundTruthColouringWithoutLabelsSaysSo();
  void newestFrameIsShownBeforeItsResult();
  void helpMenuListsShortcutsAndVersions();
  void streamFramesAreThinnedOnlyWhilePlaying();
  void onlyWhatChangedIsUploaded();
  void displayOnlyStreamsWithoutSegmenting();

 private:
  std::unique_ptr<MainWindow> w_;
};

void TstViewAndHelp::startsWithTheBestShippedAlgorithm() {
  // grouping is registered in this build: the window starts with it, not the euclidean baseline.
  QVERIFY(SegmenterRegistry::instance().find("grouping"));
  QCOMPARE(MainWindow::defaultAlgorithm(), QString("grouping"));
  QCOMPARE(w_->algorithm(), QString("grouping"));
  QCOMPARE(w_->algorithmCombo()->currentText(), QString("grouping"));
  QVERIFY(w_->algorithmCombo()->findText("euclidean") >= 0);  // the baseline stays selectable
  QVERIFY(w_->algorithmCombo()->findText("auto") >= 0);
}

void TstViewAndHelp::cameraPivotsOnAndFramesTheObjects() {
  MainWindow& w = *w_;
  QVERIFY(w.setAlgorithm("euclidean"));
  QSignalSpy shown(&w, &MainWindow::segmentationShown);
  w.setScan(tabletopBeforeAWall(), "tabletop");
  QTRY_VERIFY_WITH_TIMEOUT(shown.count() >= 1 && w.segmentCount() == 3, kWaitMs);
  CloudView* view = w.cloudView();
  const auto box = objectBounds(*w.segmentedScan()->cloud, w.currentSegmentation()->labels);
  QVERIFY(box);
  QVERIFY(box->hi.z() < 2.0f);  // the wall is no object
  // The box of the objects lies well inside the box of the whole cloud (table and floor).
  QVERIFY(box->points > 0 && box->points < static_cast<int>(w.segmentedScan()->size()));

  // After the scan's first result the camera rotates about the objects' depth, on the view axis
  // of the sensor's view (the picture does not jump); Reset View alone goes back to the middle
  // of the whole cloud.
  auto depthOf = [&](const QVector3D& p) {
    vtkCamera* cam = view->renderer()->GetActiveCamera();
    double pos[3], dir[3];
    cam->GetPosition(pos);
    cam->GetDirectionOfProjection(dir);
    return (p.x() - pos[0]) * dir[0] + (p.y() - pos[1]) * dir[1] + (p.z() - pos[2]) * dir[2];
  };
  QVERIFY2(std::abs(depthOf(view->focalPoint()) - depthOf(box->centroid)) < 1e-4,
           qPrintable(QString("focal depth %1, objects %2").arg(depthOf(view->focalPoint())).arg(depthOf(box->centroid))));
  const double pivoted = view->cameraDistance();
  view->resetCamera();
  qInfo("focal distance about the objects %.4f m, about the whole cloud %.4f m", pivoted, view->cameraDistance());
  QVERIFY2(std::abs(view->cameraDistance() - pivoted) > 0.5, "the whole cloud's middle is elsewhere than the objects");
  w.findChild<QAction*>("actionResetView")->trigger();  // the action re-pivots on the objects
  QVERIFY(std::abs(view->cameraDistance() - pivoted) < 1e-6);

  // Frame Objects looks at the objects' box from close by.
  view->resetCamera();
  auto* frame = w.findChild<QAction*>("actionFrameObjects");
  QVERIFY(frame);
  QCOMPARE(frame->shortcut(), QKeySequence(Qt::CTRL | Qt::Key_F));
  const double far = view->cameraDistance();
  frame->trigger();
  QVERIFY(inside(view->focalPoint(), *box));
  QVERIFY2(view->cameraDistance() < far, "framing the objects moves the camera closer than the whole-cloud view");
  // The box fits in the view: its half diagonal is seen under at most half the view angle.
  const double radius = 0.5 * static_cast<double>((box->hi - box->lo).length());
  const double half_angle = std::atan(radius / view->cameraDistance()) * 180.0 / M_PI;
  QVERIFY2(half_angle < 30.0, qPrintable(QString::number(half_angle)));

  // Clicking a point pivots on it.
  const auto& p = (*w.segmentedScan()->cloud)[0];
  emit view->pointPicked(0);
  QVERIFY((view->focalPoint() - QVector3D(p.x, p.y, p.z)).length() < 1e-4f);

  // Without a result Frame Objects frames the whole cloud instead of doing nothing.
  QVERIFY(w.closeScene());
  frame->trigger();  // must not crash
}

void TstViewAndHelp::wheelNotchZooms1_1x() {
  MainWindow& w = *w_;
  QVERIFY(w.setAlgorithm("euclidean"));
  w.setScan(test::syntheticTabletop(), "tabletop");
  CloudView* view = w.cloudView();
  QCOMPARE(CloudView::kWheelZoomPerNotch, 1.1);
  const double d0 = view->cameraDistance();
  sendWheel(view, 1);
  QVERIFY2(std::abs(d0 / view->cameraDistance() - 1.1) < 1e-6, qPrintable(QString::number(d0 / view->cameraDistance())));
  sendWheel(view, -1);
  QVERIFY(std::abs(view->cameraDistance() - d0) < 1e-6);
  // Three notches are 1.33x, not the 5.5x that flew past the objects before.
  sendWheel(view, 3);
  QVERIFY(std::abs(d0 / view->cameraDistance() - 1.331) < 1e-3);
  // A touchpad's small deltas add up to one notch.
  const double d3 = view->cameraDistance();
  for (int i = 0; i < 4; ++i) {
    const QPoint pos = view->rect().center();
    QWheelEvent e(pos, view->mapToGlobal(pos), QPoint(), QPoint(0, 30), Qt::NoButton, Qt::NoModifier,
                  Qt::NoScrollPhase, false);
    QApplication::sendEvent(view, &e);
  }
  QVERIFY(std::abs(d3 / view->cameraDistance() - 1.1) < 1e-6);
}

void TstViewAndHelp::pickAndRecognitionShareOneLabel() {
  MainWindow& w = *w_;
  QVERIFY(w.setAlgorithm("euclidean"));
  QSignalSpy shown(&w, &MainWindow::segmentationShown);
  w.setScan(test::syntheticTabletop(), "tabletop");
  QTRY_VERIFY_WITH_TIMEOUT(shown.count() >= 1 && w.segmentCount() == 3, kWaitMs);
  const Segmentation& seg = *w.currentSegmentation();
  const Cloud& cloud = *w.segmentedScan()->cloud;
  int first = -1;
  for (std::size_t i = 0; i < seg.labels.size() && first < 0; ++i)
    if (seg.labels[i] != 0) first = static_cast<int>(i);
  QVERIFY(first >= 0);
  std::vector<std::uint32_t> only(seg.labels.size(), 0);
  for (std::size_t i = 0; i < seg.labels.size(); ++i)
    if (seg.labels[i] == seg.labels[static_cast<std::size_t>(first)]) only[i] = 1;
  const auto segment = objectBounds(cloud, only);
  QVERIFY(segment);

  // A recognised name at (nearly) the segment's centroid and one on another object.
  w.setTextLabels({{segment->centroid + QVector3D(0.01f, 0, 0), "BOWL"}, {segment->centroid + QVector3D(0.5f, 0, 0), "MUG"}});
  QCOMPARE(w.cloudView()->textLabels().size(), 2);
  w.annotationPanel()->setPicking(true);
  w.annotationPanel()->setCurrentName("CUP");
  QVERIFY(w.pickPoint(first));
  const QStringList labels = w.cloudView()->textLabels();
  QCOMPARE(labels.size(), 2);  // not three: the pick took the recognition of its segment
  QVERIFY2(labels.contains(QString::fromUtf8("1. CUP \u00B7 seen BOWL")), qPrintable(labels.join(" | ")));
  QVERIFY(labels.contains("MUG"));
}

void TstViewAndHelp::mergeLabelsKeepsDistantLabelsApart() {
  const QVector3D a(0, 0, 1), b(0.3f, 0, 1);
  // Same name: the pick alone says it.
  auto out = mergeLabels({{a, "MUG", 1}}, {{a + QVector3D(0, 0.02f, 0), "MUG"}});
  QCOMPARE(out.size(), std::size_t(1));
  QCOMPARE(out[0].text, QString("1. MUG"));
  // Farther than kSameSegmentM: two labels.
  out = mergeLabels({{a, "MUG", 1}}, {{a + QVector3D(kSameSegmentM + 0.01f, 0, 0), "BOWL"}});
  QCOMPARE(out.size(), std::size_t(2));
  // Each recognition is taken once, by the nearest pick; numbering follows the annotation list.
  out = mergeLabels({{a, "CUP", 2}, {a + QVector3D(0.01f, 0, 0), "TEA", 3}, {b, "BOX", 5}},
                    {{a + QVector3D(0.012f, 0, 0), "BOWL"}, {b, "BOX"}});
  QStringList texts;
  for (const auto& l : out) texts << l.text;
  QCOMPARE(texts, (QStringList{"2. CUP", QString::fromUtf8("3. TEA \u00B7 seen BOWL"), "5. BOX"}));
  // No picks: the recognised names as they are.
  out = mergeLabels({}, {{a, "BOWL"}, {b, "BOX"}});
  QCOMPARE(out.size(), std::size_t(2));
}

void TstViewAndHelp::groundTruthColouringWithoutLabelsSaysSo() {
  MainWindow& w = *w_;
  QVERIFY(w.setAlgorithm("euclidean"));
  Scan plain = test::syntheticTabletop();
  plain.gt_labels.clear();
  w.setScan(std::move(plain), "no gt");
  w.setDisplayMode(MainWindow::DisplayMode::GroundTruth);
  QVERIFY2(w.cloudView()->overlayText().contains("no ground-truth"), qPrintable(w.cloudView()->overlayText()));
  QVERIFY(!w.cloudView()->showingLabels());
  // With ground truth the labels are shown and nothing is said.
  w.setScan(test::syntheticTabletop(), "gt");
  w.setDisplayMode(MainWindow::DisplayMode::GroundTruth);
  QVERIFY(w.cloudView()->showingLabels());
  QVERIFY(!w.cloudView()->overlayText().contains("no ground-truth"));
}

void TstViewAndHelp::newestFrameIsShownBeforeItsResult() {
  MainWindow& w = *w_;
  QVERIFY(w.setAlgorithm("euclidean"));
  QSignalSpy shown(&w, &MainWindow::segmentationShown);
  w.setScan(organizedTabletop(0), "frame 0");
  QTRY_VERIFY_WITH_TIMEOUT(shown.count() >= 1 && w.segmentCount() == 3, kWaitMs);
  const ScanPtr segmented = w.segmentedScan();
  QVERIFY(segmented->organized());

  // A newer frame of the same sensor grid: shown at once, coloured by the previous result
  // (its own result cannot have arrived: no event was processed since).
  auto next = std::make_shared<const Scan>(organizedTabletop(0.001f));
  emit w.sourceController()->frameArrived(next, 1, 3);
  QCOMPARE(w.currentScan(), ScanPtr(next));
  QCOMPARE(w.shownScan(), ScanPtr(next));
  QCOMPARE(w.segmentedScan(), segmented);
  QVERIFY(w.cloudView()->showingLabels());

  // A cloud of another size cannot take those colours: the segmented frame stays shown.
  Scan other = test::syntheticTabletop();
  auto smaller = std::make_shared<const Scan>(std::move(other));
  emit w.sourceController()->frameArrived(smaller, 2, 3);
  QCOMPARE(w.currentScan(), ScanPtr(smaller));
  QCOMPARE(w.shownScan(), segmented);
  QVERIFY(w.cloudView()->showingLabels());

  // RGB shows every frame as it comes.
  w.setDisplayMode(MainWindow::DisplayMode::Rgb);
  QCOMPARE(w.shownScan(), ScanPtr(smaller));
  QTRY_VERIFY_WITH_TIMEOUT(!w.worker()->busy(), kWaitMs);
}

void TstViewAndHelp::helpMenuListsShortcutsAndVersions() {
  MainWindow& w = *w_;
  auto* help = w.findChild<QMenu*>("menuHelp");
  QVERIFY(help);
  QVERIFY(w.menuBar()->actions().contains(help->menuAction()));
  QCOMPARE(w.menuBar()->actions().last(), help->menuAction());  // Help is the last menu
  auto* shortcuts = w.findChild<QAction*>("actionShortcuts");
  auto* about = w.findChild<QAction*>("actionAbout");
  QVERIFY(shortcuts && about);
  QVERIFY(help->actions().contains(shortcuts) && help->actions().contains(about));
  QCOMPARE(shortcuts->shortcut(), QKeySequence(Qt::Key_F1));

  const QString text = HelpMenu::aboutText();
  QVERIFY2(text.contains(qVersion()) && text.contains(QString("VTK ") + vtkVersion::GetVTKVersion()) &&
               text.contains(QString("PCL ") + PCL_VERSION_PRETTY),
           qPrintable(text));
  QVERIFY(text.contains(RASOR_VERSION));

  const QStringList keys = HelpMenu::shortcutList(&w);
  const QString all = keys.join("\n");
  for (const char* what : {"Quit", "Frame Objects", "Reset View", "Save Annotation", "Keyboard Shortcuts"})
    QVERIFY2(all.contains(what), qPrintable(QString("%1 missing in\n%2").arg(what, all)));
  QVERIFY(all.contains(QKeySequence(Qt::CTRL | Qt::Key_Q).toString(QKeySequence::NativeText) + ": Quit"));
  QVERIFY(all.contains("1.1x per notch"));
  QStringList unique = keys;
  QCOMPARE(unique.removeDuplicates(), qsizetype(0));
}

void TstViewAndHelp::streamFramesAreThinnedOnlyWhilePlaying() {
  // The view alone: every k-th row and column within the budget, colours still per scan point.
  const Scan grid = organizedTabletop(0);
  CloudView view;
  view.setScan(grid, true, 2000);
  QVERIFY2(view.drawnPoints() <= 2000 && view.drawnPoints() > 500, qPrintable(QString::number(view.drawnPoints())));
  QVERIFY(view.showLabels(std::vector<std::uint32_t>(grid.size(), 1)));
  view.setScan(grid, true, 0);
  QCOMPARE(view.drawnPoints(), grid.validCount());

  // The window: thinned while the replay plays, in full once it is paused.
  QTemporaryDir dir;
  Scene scene;
  scene.name = "grid";
  for (int i = 0; i < 3; ++i) {
    const Scan frame = organizedTabletop(0.001f * static_cast<float>(i));
    const std::string name = "frame_" + std::to_string(i) + ".pcd";
    saveLabelledPcd(dir.filePath(QString::fromStdString(name)).toStdString(), *frame.cloud, {});
    scene.scan_files.push_back(name);
  }
  saveSceneJson(scene, dir.path().toStdString());
  MainWindow& w = *w_;
  QVERIFY(w.setAlgorithm("euclidean"));
  w.setStreamDisplayPoints(2000);
  QVERIFY(w.openPath(dir.path()));
  QCOMPARE(w.cloudView()->drawnPoints(), w.currentScan()->validCount());  // opened, not playing
  QSignalSpy frames(&w, &MainWindow::frameShown);
  w.sourceController()->replay()->setLoop(true);
  w.findChild<QPushButton*>("playButton")->click();
  QTRY_VERIFY_WITH_TIMEOUT(frames.count() >= 3, kWaitMs);
  QVERIFY2(w.cloudView()->drawnPoints() <= 2000, qPrintable(QString::number(w.cloudView()->drawnPoints())));
  w.findChild<QPushButton*>("playButton")->click();  // pause
  QTRY_VERIFY_WITH_TIMEOUT(!w.sourceController()->replay()->running(), kWaitMs);
  QTRY_COMPARE_WITH_TIMEOUT(w.cloudView()->drawnPoints(), w.shownScan()->validCount(), kWaitMs);
  QVERIFY(w.lastFrameMs() > 0);
}

void TstViewAndHelp::onlyWhatChangedIsUploaded() {
  // The view: setting what is already shown hands nothing to VTK.
  CloudView view;
  view.setScan(organizedTabletop(0), true);
  int u = view.contentUploads();
  const std::vector<TextLabel> labels{{QVector3D(0, 0, 1), "MUG"}};
  view.setTextLabels(labels);
  QCOMPARE(view.contentUploads(), ++u);
  view.setTextLabels(labels);
  view.setPolylines({}, QColor(255, 230, 40));
  u = view.contentUploads();
  view.setPolylines({}, QColor(255, 230, 40));
  view.setOverlayText("");
  QCOMPARE(view.contentUploads(), u);
  QCOMPARE(view.textLabelCount(), 1);
  view.setOverlayText("note");
  view.setOverlayText("note");
  QCOMPARE(view.contentUploads(), u + 1);

  // The window: a streamed frame of the same grid uploads its points and colours; a display
  // update with nothing new (same frame, result and colouring) uploads nothing.
  MainWindow& w = *w_;
  QVERIFY(w.setAlgorithm("euclidean"));
  QSignalSpy shown(&w, &MainWindow::segmentationShown);
  w.setScan(organizedTabletop(0), "frame 0");
  QTRY_VERIFY_WITH_TIMEOUT(shown.count() >= 1 && w.segmentCount() == 3, kWaitMs);
  CloudView* v = w.cloudView();
  const int serial = v->scanSerial();
  auto next = std::make_shared<const Scan>(organizedTabletop(0.001f));
  emit w.sourceController()->frameArrived(next, 1, 3);
  QCOMPARE(v->scanSerial(), serial + 1);
  QVERIFY(v->showingLabels());
  const int after_frame = v->contentUploads();
  w.setDisplayMode(MainWindow::DisplayMode::Segments);
  QCOMPARE(v->contentUploads(), after_frame);
  QCOMPARE(v->scanSerial(), serial + 1);
  // Another colouring recomputes the colours only.
  w.setDisplayMode(MainWindow::DisplayMode::Rgb);
  QCOMPARE(v->contentUploads(), after_frame + 1);
  QCOMPARE(v->scanSerial(), serial + 1);
  QTRY_VERIFY_WITH_TIMEOUT(!w.worker()->busy(), kWaitMs);
}

void TstViewAndHelp::displayOnlyStreamsWithoutSegmenting() {
  MainWindow& w = *w_;
  QVERIFY(w.setAlgorithm("euclidean"));
  QSignalSpy shown(&w, &MainWindow::segmentationShown);
  w.setScan(organizedTabletop(0), "frame 0");
  QTRY_VERIFY_WITH_TIMEOUT(shown.count() >= 1, kWaitMs);
  auto* box = w.findChild<QCheckBox*>("segmentStreamCheck");
  QVERIFY(box && box->isChecked());
  box->click();
  QVERIFY(!w.streamSegmentation());
  const int handed = w.framesHandedOver();
  for (int i = 1; i <= 3; ++i) {
    auto frame = std::make_shared<const Scan>(organizedTabletop(0.001f * static_cast<float>(i)));
    emit w.sourceController()->frameArrived(frame, i, 4);
    QCOMPARE(w.shownScan(), ScanPtr(frame));  // shown, coloured by the last result (same grid)
    QVERIFY(w.cloudView()->showingLabels());
  }
  QCOMPARE(w.framesHandedOver(), handed + 3);
  QVERIFY(!w.worker()->busy());
  QTest::qWait(100);
  QCOMPARE(w.streamResultsShown(), 0);
  QCOMPARE(shown.count(), 1);
  // Back on: the next frame is segmented again.
  box->click();
  QVERIFY(w.streamSegmentation());
  emit w.sourceController()->frameArrived(std::make_shared<const Scan>(organizedTabletop(0.004f)), 4, 4);
  QTRY_COMPARE_WITH_TIMEOUT(w.streamResultsShown(), 1, kWaitMs);
  QVERIFY(w.streamResultsShown() <= w.framesHandedOver());
}

QTEST_MAIN(TstViewAndHelp)
#include "tst_view_and_help.moc"
