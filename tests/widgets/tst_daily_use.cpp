// The GUI for daily use (issue 16), offscreen: nothing lost on quit / close / open, sweep and
// file parameter sets keep their names, the wheel changes no value without focus, the panels fit
// at 1280x720 (fresh and restored) with nothing clipped, and the live source keeps the stream.
#include <QAbstractSlider>
#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QDockWidget>
#include <QFile>
#include <QDoubleSpinBox>
#include <QGroupBox>
#include <QLabel>
#include <QPushButton>
#include <QScrollArea>
#include <QScrollBar>
#include <QSettings>
#include <QSignalSpy>
#include <QSlider>
#include <QSpinBox>
#include <QTemporaryDir>
#include <QToolButton>
#include <QTabBar>
#include <QtTest>

#include "common/synthetic_tabletop.h"
#include "core/io/scene.h"
#include "core/segmentation/segmenter.h"
#include "core/sensors/replay_source.h"
#include "widgets/annotation_panel.h"
#include "widgets/main_window.h"
#include "widgets/parameter_panel.h"
#include "widgets/parameter_set_picker.h"
#include "widgets/source_controller.h"
#include "widgets/source_panel.h"

using namespace rasor;

namespace {

constexpr int kWaitMs = 30000;

QString writeTabletopScene(const QTemporaryDir& dir) {
  const Scan scan = test::syntheticTabletop();
  Scene s;
  s.name = "tabletop";
  s.group = "test";
  for (const char* name : {"scan_000.pcd", "scan_001.pcd", "scan_002.pcd"}) {
    saveLabelledPcd(dir.filePath(name).toStdString(), *scan.cloud, {{"label", &scan.gt_labels}});
    s.scan_files.push_back(name);
  }
  saveSceneJson(s, dir.path().toStdString());
  return dir.path();
}

/// Slider rows of the parameter panel that lie fully inside the scroll area's viewport.
int visibleSliderRows(MainWindow& w) {
  auto* scroll = w.findChild<QScrollArea*>("parameterScroll");
  if (!scroll) return -1;
  const QRect port = scroll->viewport()->rect();
  int n = 0;
  for (QSlider* s : w.parameterPanel()->findChildren<QSlider*>()) {
    if (!s->isVisibleTo(&w)) continue;
    const QRect r(s->mapTo(scroll->viewport(), QPoint(0, 0)), s->size());
    if (port.contains(r)) ++n;
  }
  return n;
}

/// Widgets of the docks narrower than they can be drawn, or sticking out of their parent.
QStringList clippedWidgets(MainWindow& w) {
  QStringList out;
  for (const char* dock : {"controlsDock", "sourceDock"}) {
    auto* d = w.findChild<QDockWidget*>(dock);
    if (!d || !d->widget()) continue;
    for (QWidget* c : d->widget()->findChildren<QWidget*>()) {
      if (!c->isVisibleTo(&w) || !c->parentWidget()) continue;
      if (QString(c->metaObject()->className()).contains("Private") || c->objectName().startsWith("qt_")) continue;
      if (qobject_cast<QAbstractSpinBox*>(c->parentWidget()) || qobject_cast<QComboBox*>(c->parentWidget())) continue;
      const QSize min = c->minimumSizeHint();
      const bool narrow = min.isValid() && c->width() < min.width() && !qobject_cast<QLabel*>(c);
      const QWidget* p = c->parentWidget();
      const bool out_right = c->geometry().right() > p->width() || c->x() < 0;
      if (narrow || out_right)
        out << QString("%1 %2: %3x%4 (needs %5) at x %6 in %7 of width %8")
                   .arg(c->metaObject()->className(), c->objectName())
                   .arg(c->width()).arg(c->height()).arg(min.width()).arg(c->x())
                   .arg(p->objectName()).arg(p->width());
    }
  }
  return out;
}

void sendWheel(QWidget* target, int notches) {
  const QPoint pos = target->rect().center();
  QWheelEvent e(pos, target->mapToGlobal(pos), QPoint(), QPoint(0, 120 * notches), Qt::NoButton, Qt::NoModifier,
                Qt::NoScrollPhase, false);
  QApplication::sendEvent(target, &e);
}

/// A live source stand-in whose device refuses to start.
class BrokenDevice : public FrameSource {
 public:
  std::string description() const override { return "test device"; }
  void start() override { throw SensorError("test device", "", "cannot start the device: USB transfer failed"); }
  void stop() override {}
  bool running() const override { return false; }
};

/// A source that delivers one frame from start() itself, on the caller's thread: the hand-over
/// notification is then pending in the event queue exactly as when a replay delivered a frame
/// just before the GUI switched sources (the race of a failed live start under load).
class OneFrameSource : public FrameSource {
 public:
  explicit OneFrameSource(std::shared_ptr<const Scan> scan) : scan_(std::move(scan)) {}
  std::string description() const override { return "one frame"; }
  void start() override {
    Frame f;
    f.scan = scan_;
    deliver(f);
  }
  void stop() override {}
  bool running() const override { return false; }

 private:
  std::shared_ptr<const Scan> scan_;
};

}  // namespace

class TstDailyUse : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    registerMetaTypes();
    QVERIFY(settings_dir_.isValid());
    QSettings::setDefaultFormat(QSettings::IniFormat);
    QSettings::setPath(QSettings::IniFormat, QSettings::UserScope, settings_dir_.path());
    QCoreApplication::setOrganizationName("RASOR-test");
    QCoreApplication::setApplicationName("tst_daily_use");
  }
  void init() {
    w_ = std::make_unique<MainWindow>();
    w_->setErrorDialogsEnabled(false);
    w_->parameterSetPicker()->setUserDirectory(user_sets_.path());
  }
  void cleanup() { w_.reset(); }

  void quitCloseAndOpenAskAboutUnsavedEdits();
  void sweepAndFileSetsKeepTheirName();
  void wheelWithoutFocusScrollsThePanel();
  void panelsFitAt1280x720FreshAndRestored();
  void noPanelWidgetIsClipped();
  void dockTabsLeaveTheSourcePanelWhole();
  void unitsAndPreprocessingSection();
  void liveStartWithoutDeviceKeepsTheStream();
  void sourceSwitchWithAFramePendingKeepsDelivering();
  void deviceListRefreshedWhenADeviceAppears();
  void recordIntoANewFolder();

 private:
  std::unique_ptr<MainWindow> w_;
  QTemporaryDir user_sets_;
  QTemporaryDir settings_dir_;
};

void TstDailyUse::quitCloseAndOpenAskAboutUnsavedEdits() {
  QTemporaryDir dir, other;
  MainWindow& w = *w_;
  QVERIFY(w.setAlgorithm("euclidean"));
  QVERIFY(w.openPath(writeTabletopScene(dir)));
  const QString other_path = writeTabletopScene(other);
  QStringList asked;
  MainWindow::UnsavedChoice answer = MainWindow::UnsavedChoice::Cancel;
  w.setUnsavedQuestion([&](const QString& action) {
    asked << action;
    return answer;
  });
  w.show();

  // Nothing edited: no question.
  w.annotationPanel()->append("MUG");
  w.annotationPanel()->markSaved();
  QVERIFY(w.confirmUnsavedAnnotation("test"));
  QVERIFY(asked.isEmpty());

  w.annotationPanel()->append("BOWL");
  QVERIFY(w.annotationPanel()->dirty());
  // Cancel: Ctrl+Q, window close, Close Scene and opening another scene all stay.
  auto* quit = w.findChild<QAction*>("actionQuit");
  QVERIFY(quit);
  QCOMPARE(quit->shortcut(), QKeySequence(Qt::CTRL | Qt::Key_Q));
  quit->trigger();
  QVERIFY(w.isVisible());
  QVERIFY(!w.close());
  QVERIFY(w.isVisible());
  w.findChild<QAction*>("actionCloseScene")->trigger();
  QVERIFY(w.currentScan());
  QVERIFY(!w.openPath(other_path));
  w.openPathAsync(other_path);
  QVERIFY(!w.opening());
  QCOMPARE(QFileInfo(QString::fromStdString(w.currentScene().path)).absoluteFilePath(), QFileInfo(dir.path()).absoluteFilePath());
  QCOMPARE(asked.size(), 5);
  QVERIFY2(asked[0].contains("quit"), qPrintable(asked[0]));
  QVERIFY(asked[2].contains("close"));
  QVERIFY(w.annotationPanel()->dirty());

  // Save: written into scene.json, then the action goes on (here: opening the other scene).
  answer = MainWindow::UnsavedChoice::Save;
  QVERIFY(w.openPath(other_path));
  QCOMPARE(openScene(dir.path().toStdString()).annotation, (std::vector<std::string>{"MUG", "BOWL"}));
  QCOMPARE(asked.size(), 6);

  // Discard: Close Scene closes, without writing.
  w.annotationPanel()->append("BOOK");
  answer = MainWindow::UnsavedChoice::Discard;
  QVERIFY(w.closeScene());
  QVERIFY(!w.currentScan());
  QVERIFY(!w.sourceController()->source());
  QVERIFY(openScene(other.path().toStdString()).annotation.empty());

  // Discard on quit closes the window.
  QVERIFY(w.openPath(dir.path()));
  w.annotationPanel()->append("BOOK");
  QVERIFY(w.close());
  QVERIFY(!w.isVisible());
  QCOMPARE(asked.size(), 8);
}

void TstDailyUse::sweepAndFileSetsKeepTheirName() {
  MainWindow& w = *w_;
  QVERIFY(w.setAlgorithm("cbs"));
  w.setScan(test::syntheticTabletop(), "synthetic");
  const Segmenter& e = SegmenterRegistry::instance().get("euclidean");
  ParameterSet set = e.defaults();
  set.set(e.schema(), "cluster_tolerance", 0.1);
  set.setName("euclidean-7");
  QSignalSpy shown(&w, &MainWindow::segmentationShown);
  QVERIFY(w.adoptParameterSet(set, "/tmp/sweep"));
  QCOMPARE(w.algorithm(), QString("euclidean"));
  QCOMPARE(w.algorithmCombo()->currentText(), QString("euclidean"));
  ParameterSetPicker* picker = w.parameterSetPicker();
  QCOMPARE(picker->combo()->currentText(), QString("euclidean-7"));
  QCOMPARE(w.parameterPanel()->parameters().number("cluster_tolerance"), 0.1);
  auto* title = w.findChild<QGroupBox*>("resultGroup");
  QVERIFY2(title->title().contains("euclidean-7"), qPrintable(title->title()));
  QTRY_VERIFY_WITH_TIMEOUT(w.currentSegmentation() && w.segmentCount() == 1, kWaitMs);

  // An edit marks it modified; Revert returns to the sweep's set, not to the schema defaults.
  auto* spin = qobject_cast<QDoubleSpinBox*>(w.parameterPanel()->spinBox("cluster_tolerance"));
  spin->setValue(0.03);
  QVERIFY(picker->modified());
  QVERIFY(title->title().contains("modified"));
  w.findChild<QPushButton*>("parameterSetRevertButton")->click();
  QCOMPARE(w.parameterPanel()->parameters().number("cluster_tolerance"), 0.1);
  QVERIFY(!picker->modified());
  QCOMPARE(picker->combo()->currentText(), QString("euclidean-7"));
  // Adopting the same set again does not list it twice.
  const int n = picker->combo()->count();
  QVERIFY(w.adoptParameterSet(set, "/tmp/sweep"));
  QCOMPARE(picker->combo()->count(), n);

  // File > Open Parameter Set: by path, any algorithm; a broken file is reported by name.
  QTemporaryDir dir;
  const Segmenter& l = SegmenterRegistry::instance().get("lccp");
  ParameterSet lset = l.defaults();
  lset.setName("my lccp");
  const QString path = dir.filePath("mine.json");
  lset.save(path.toStdString());
  QVERIFY(w.findChild<QAction*>("actionOpenParameterSet"));
  QVERIFY2(w.openParameterSet(path), qPrintable(w.lastError()));
  QCOMPARE(w.algorithm(), QString("lccp"));
  QCOMPARE(picker->combo()->currentText(), QString("my lccp"));
  QCOMPARE(picker->currentPath(), QFileInfo(path).absoluteFilePath());
  QVERIFY(title->title().contains("my lccp"));
  QFile bad(dir.filePath("bad.json"));
  QVERIFY(bad.open(QIODevice::WriteOnly));
  bad.write("{ not json");
  bad.close();
  QVERIFY(!w.openParameterSet(bad.fileName()));
  QVERIFY2(w.lastError().contains("bad.json"), qPrintable(w.lastError()));
  QCOMPARE(w.algorithm(), QString("lccp"));
}

void TstDailyUse::wheelWithoutFocusScrollsThePanel() {
  MainWindow& w = *w_;
  QVERIFY(w.setAlgorithm("cbs"));
  w.resize(1280, 720);
  w.show();
  QVERIFY(QTest::qWaitForWindowExposed(&w));
  // Preprocessing open: the panel is taller than its scroll area.
  w.findChild<QToolButton*>("group_preprocess_toggle")->setChecked(true);
  QApplication::processEvents();
  auto* scroll = w.findChild<QScrollArea*>("parameterScroll");
  QScrollBar* bar = scroll->verticalScrollBar();
  QVERIFY2(bar->maximum() > 0, "the panel must be taller than its scroll area for this test");
  const QString key = w.parameterPanel()->keys().front();
  QSlider* slider = w.parameterPanel()->slider(key);
  QVERIFY(slider);
  QSignalSpy changed(w.parameterPanel(), &ParameterPanel::parametersChanged);
  const int before = slider->value();
  const int scrolled = bar->value();
  sendWheel(slider, -1);
  QCOMPARE(slider->value(), before);
  QCOMPARE(changed.count(), 0);
  QVERIFY2(bar->value() > scrolled, "the wheel over an unfocused slider scrolls the panel");
  QWidget* spin = w.parameterPanel()->spinBox(key);
  sendWheel(spin, -1);
  QCOMPARE(changed.count(), 0);
  QCOMPARE(slider->focusPolicy(), Qt::StrongFocus);

  // With focus (a click or Tab) the wheel edits.
  w.activateWindow();
  QVERIFY(QTest::qWaitForWindowActive(&w));
  slider->setFocus(Qt::OtherFocusReason);
  QTRY_VERIFY(slider->hasFocus());
  sendWheel(slider, 1);
  QVERIFY(slider->value() != before);
  QCOMPARE(changed.count(), 1);
}

void TstDailyUse::panelsFitAt1280x720FreshAndRestored() {
  {
    MainWindow& w = *w_;
    QVERIFY(w.setAlgorithm("cbs"));
    w.restoreSettings();  // nothing saved yet: the fresh layout, saved on close
    w.resize(1280, 720);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QApplication::processEvents();
    const int fresh = visibleSliderRows(w);
    qInfo("fresh layout at 1280x720: %d slider rows visible", fresh);
    QVERIFY2(fresh >= 8, qPrintable(QString("fresh layout: %1 slider rows visible").arg(fresh)));
    // The algorithm's own parameters come first; preprocessing starts collapsed.
    const ParameterSpec* first = w.parameterPanel()->schema().find(w.parameterPanel()->keys().front().toStdString());
    QVERIFY(first && first->group != "preprocess");
    QVERIFY(!w.findChild<QWidget*>("group_preprocess")->isVisibleTo(&w));
    QVERIFY(w.tabifiedDockWidgets(w.findChild<QDockWidget*>("sourceDock"))
                .contains(w.findChild<QDockWidget*>("annotationDock")));  // a tab behind Source
    // An old-style arrangement: Annotation split off and tall.
    auto* source = w.findChild<QDockWidget*>("sourceDock");
    auto* ann = w.findChild<QDockWidget*>("annotationDock");
    w.splitDockWidget(source, ann, Qt::Vertical);
    w.resizeDocks({ann}, {400}, Qt::Vertical);
    QVERIFY(w.close());
  }
  w_ = std::make_unique<MainWindow>();
  MainWindow& w = *w_;
  w.setErrorDialogsEnabled(false);
  QVERIFY(w.setAlgorithm("cbs"));
  w.restoreSettings();
  w.show();
  QVERIFY(QTest::qWaitForWindowExposed(&w));
  QApplication::processEvents();
  QCOMPARE(w.size(), QSize(1280, 720));
  QVERIFY(w.screen()->availableGeometry().width() >= 1600);  // the saved layout was restored, not reset
  const int restored = visibleSliderRows(w);
  qInfo("restored layout at 1280x720: %d slider rows visible", restored);
  QVERIFY2(restored >= 8, qPrintable(QString("restored layout: %1 slider rows visible").arg(restored)));
  QVERIFY(w.tabifiedDockWidgets(w.findChild<QDockWidget*>("sourceDock"))
              .contains(w.findChild<QDockWidget*>("annotationDock")));

  // A layout saved for a bigger screen is not restored.
  QVERIFY(MainWindow::layoutFits(QRect(0, 0, 1280, 720), QRect(0, 0, 1600, 1000)));
  QVERIFY(!MainWindow::layoutFits(QRect(0, 0, 1600, 1000), QRect(0, 0, 1280, 720)));
  QVERIFY(!MainWindow::layoutFits(QRect(1700, 0, 800, 600), QRect(0, 0, 1600, 1000)));
}

void TstDailyUse::dockTabsLeaveTheSourcePanelWhole() {
  MainWindow& w = *w_;
  auto* dock = w.findChild<QDockWidget*>("sourceDock");
  for (const QSize size : {QSize(1200, 760), QSize(1280, 720), QSize(1600, 1000)}) {
    w.resize(size);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    w.restoreSettings();  // arranges the docks for this size, as at start
    QApplication::processEvents();
    // The Source / Annotation tab bar sits below the docks it switches: it must not cover the
    // panel's last row (the rate line), and the panel must get the height its rows need.
    const QRect panel(dock->widget()->mapTo(&w, QPoint(0, 0)), dock->widget()->size());
    QTabBar* tabs = nullptr;
    for (QTabBar* bar : w.findChildren<QTabBar*>())
      for (int i = 0; bar->isVisible() && i < bar->count(); ++i)
        if (bar->tabText(i) == dock->windowTitle()) tabs = bar;
    QVERIFY(tabs);
    const QRect bar(tabs->mapTo(&w, QPoint(0, 0)), tabs->size());
    const QString what = QString("%1x%2: panel %3..%4, tab bar %5..%6, panel needs %7")
                             .arg(size.width()).arg(size.height())
                             .arg(panel.top()).arg(panel.bottom()).arg(bar.top()).arg(bar.bottom())
                             .arg(dock->widget()->minimumSizeHint().height());
    QVERIFY2(!panel.intersects(bar), qPrintable(what));
    QVERIFY2(panel.height() >= dock->widget()->minimumSizeHint().height(), qPrintable(what));
  }
}

void TstDailyUse::noPanelWidgetIsClipped() {
  MainWindow& w = *w_;
  w.resize(1280, 720);
  w.show();
  QVERIFY(QTest::qWaitForWindowExposed(&w));
  for (const auto& name : SegmenterRegistry::instance().names()) {
    QVERIFY(w.setAlgorithm(QString::fromStdString(name)));
    w.findChild<QToolButton*>("group_preprocess_toggle")->setChecked(true);
    QApplication::processEvents();
    const QStringList clipped = clippedWidgets(w);
    QVERIFY2(clipped.isEmpty(), qPrintable(QString::fromStdString(name) + ":\n" + clipped.join("\n")));
  }
}

void TstDailyUse::unitsAndPreprocessingSection() {
  MainWindow& w = *w_;
  QVERIFY(w.setAlgorithm("sci"));
  QCOMPARE(ParameterPanel::displayUnit("m^2"), QString::fromUtf8("m²"));
  auto* spin = qobject_cast<QDoubleSpinBox*>(w.parameterPanel()->spinBox("object_top_max_area"));
  QVERIFY(spin);
  QCOMPARE(spin->suffix(), QString::fromUtf8(" m²"));
  QVERIFY(!w.parameterPanel()->editor("object_top_max_area")->toolTip().contains("^"));
  auto* toggle = w.findChild<QToolButton*>("group_preprocess_toggle");
  QVERIFY(toggle && !toggle->isChecked());
  toggle->setChecked(true);
  QVERIFY(w.findChild<QWidget*>("group_preprocess")->isVisibleTo(w.parameterPanel()));
  // The choice is kept when the algorithm changes.
  QVERIFY(w.setAlgorithm("euclidean"));
  QVERIFY(w.findChild<QToolButton*>("group_preprocess_toggle")->isChecked());
}

void TstDailyUse::liveStartWithoutDeviceKeepsTheStream() {
  QTemporaryDir dir;
  MainWindow& w = *w_;
  QVERIFY(w.setAlgorithm("euclidean"));
  SourcePanel* panel = w.sourcePanel();
  panel->setDeviceLister([] { return std::vector<SensorDeviceInfo>{}; });
  QVERIFY(w.openPath(writeTabletopScene(dir)));
  panel->refreshDevices();
  auto* live = w.findChild<QPushButton*>("liveButton");
  QVERIFY(!live->isEnabled());
  QVERIFY(panel->deviceCombo()->currentText().contains("No OpenNI2 device"));

  // Playing, then Start live without a device: one clean sentence, the stream plays on.
  ReplaySource* replay = w.sourceController()->replay();
  QVERIFY(replay);
  QSignalSpy frames(&w, &MainWindow::frameShown);
  w.findChild<QCheckBox*>("loopCheck")->setChecked(true);
  w.findChild<QPushButton*>("playButton")->click();
  QVERIFY(frames.wait(kWaitMs));
  w.setLiveDeviceCheck([] { return false; });
  QSignalSpy errors(&w, &MainWindow::errorReported);
  QVERIFY(!w.startLive());
  QCOMPARE(errors.count(), 1);
  QVERIFY2(w.lastError().startsWith("No OpenNI2 device connected"), qPrintable(w.lastError()));
  QCOMPARE(w.lastError().count("OpenNI2"), 1);
  QCOMPARE(w.sourceController()->replay(), replay);
  QVERIFY(replay->running());
  QVERIFY(w.findChild<QPushButton*>("playButton")->isEnabled());
  QVERIFY(w.findChild<QPushButton*>("stepButton")->isEnabled());
  QVERIFY(w.findChild<QCheckBox*>("loopCheck")->isEnabled());
  const int n = frames.count();
  QTRY_VERIFY_WITH_TIMEOUT(frames.count() > n, kWaitMs);

  // A device that is listed but fails to start: its error, and the scene's replay is back.
  panel->setDeviceLister([] { return std::vector<SensorDeviceInfo>{{"test://1", "Test", "Vendor"}}; });
  panel->refreshDevices();
  QVERIFY(live->isEnabled());
  w.setLiveDeviceCheck([] { return true; });
  w.setLiveSourceFactory([](const QString&) { return std::make_unique<BrokenDevice>(); });
  QVERIFY(!w.startLive("test://1"));
  QVERIFY2(w.lastError().contains("USB transfer failed"), qPrintable(w.lastError()));
  QVERIFY(w.sourceController()->replay());
  QVERIFY(w.sourceController()->replay()->running());
  QVERIFY(w.sourceController()->replay()->loop());
  QVERIFY(w.findChild<QPushButton*>("playButton")->isEnabled());
  const int m = frames.count();
  QTRY_VERIFY_WITH_TIMEOUT(frames.count() > m, kWaitMs);
}

void TstDailyUse::sourceSwitchWithAFramePendingKeepsDelivering() {
  // The first source's frame is still queued for the GUI when the source is replaced: that
  // notification is void, and the new source's frames must still arrive.
  auto scan = std::make_shared<const Scan>(test::syntheticTabletop());
  SourceController c;
  QSignalSpy arrived(&c, &SourceController::frameArrived);
  c.setSource(std::make_unique<OneFrameSource>(scan));
  QVERIFY(c.start());
  c.setSource(std::make_unique<OneFrameSource>(scan));  // no event processed in between
  QVERIFY(c.start());
  QTRY_COMPARE_WITH_TIMEOUT(arrived.count(), 1, 2000);
  QCOMPARE(c.framesReceived(), 1);
  QTest::qWait(50);
  QCOMPARE(arrived.count(), 1);  // the replaced source's frame is not delivered late
}

void TstDailyUse::deviceListRefreshedWhenADeviceAppears() {
  // A stand-in for /dev/bus/usb: a device node appearing in a bus folder is a plug-in.
  QTemporaryDir usb;
  QVERIFY(QDir(usb.path()).mkdir("001"));
  MainWindow& w = *w_;
  SourcePanel* panel = w.sourcePanel();
  std::vector<SensorDeviceInfo> devices;
  panel->setDeviceLister([&] { return devices; });
  panel->refreshDevices();
  auto* live = w.findChild<QPushButton*>("liveButton");
  QVERIFY(!live->isEnabled());
  panel->setDeviceWatchPaths({usb.path()});
  QVERIFY(panel->deviceWatchPaths().contains(usb.filePath("001")));

  devices = {{"test://2", "Xtion PRO LIVE", "ASUS"}};
  QFile node(usb.filePath("001/005"));
  QVERIFY(node.open(QIODevice::WriteOnly));
  node.close();
  QTRY_VERIFY_WITH_TIMEOUT(panel->hasDevice(), 10000);
  QVERIFY(panel->deviceCombo()->currentText().contains("Xtion PRO LIVE"));
  QVERIFY(live->isEnabled());

  // Unplugged: the list says so again and Start live is off.
  devices.clear();
  QVERIFY(QFile::remove(usb.filePath("001/005")));
  QTRY_VERIFY_WITH_TIMEOUT(!panel->hasDevice(), 10000);
  QVERIFY(!live->isEnabled());
  QVERIFY(panel->deviceCombo()->currentText().contains("No OpenNI2 device"));
}

void TstDailyUse::recordIntoANewFolder() {
  QTemporaryDir dir, out;
  MainWindow& w = *w_;
  QVERIFY(w.setAlgorithm("euclidean"));
  QVERIFY(w.openPath(writeTabletopScene(dir)));
  const QString folder = out.filePath("new/recording");
  w.sourcePanel()->setRecordFolderChooser([&] { return folder; });
  w.findChild<QPushButton*>("recordButton")->click();
  QVERIFY2(w.sourceController()->recording(), qPrintable(w.lastError()));
  QSignalSpy frames(&w, &MainWindow::frameShown);
  w.findChild<QPushButton*>("stepButton")->click();
  QVERIFY(frames.wait(kWaitMs));
  w.findChild<QPushButton*>("recordButton")->click();
  QVERIFY(!w.sourceController()->recording());
  QCOMPARE(openScene(folder.toStdString()).scanCount(), std::size_t(1));
}

int main(int argc, char** argv) {
  // A 1600x1000 screen (the offscreen default is 800x600, where no 1280x720 layout would fit).
  QTemporaryDir config;
  QFile f(config.filePath("screens.json"));
  if (f.open(QIODevice::WriteOnly))
    f.write(R"({"screens": [{"name": "test", "x": 0, "y": 0, "width": 1600, "height": 1000,
                             "logicalDpi": 96, "logicalBaseDpi": 96, "dpr": 1}]})");
  f.close();
  if (qgetenv("QT_QPA_PLATFORM").startsWith("offscreen"))
    qputenv("QT_QPA_PLATFORM", QByteArray("offscreen:configfile=") + f.fileName().toLocal8Bit());
  QApplication app(argc, argv);
  QTEST_SET_MAIN_SOURCE_PATH
  TstDailyUse t;
  return QTest::qExec(&t, argc, argv);
}
#include "tst_daily_use.moc"
