// The live view on a real X server (xvfb, llvmpipe): a virtual-Kinect scene replayed through the
// real window by the replay benchmark (rasor --bench-replay), segmenting and display only. The
// counters must be consistent (never more segmented or shown than received), frames must reach
// the screen while the worker segments, and display only must segment nothing.
#include <QApplication>
#include <QCheckBox>
#include <QSurfaceFormat>
#include <QTemporaryDir>
#include <QtTest>

#include "core/common/build_info.h"
#include "core/io/scene.h"
#include "widgets/cloud_view.h"
#include "widgets/main_window.h"
#include "widgets/replay_bench.h"

using namespace rasor;

class TstLiveView : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    QVERIFY(dir_.isValid());
    // Six 640x480 organized frames of the default tabletop (sensor noise differs per frame),
    // written as a recorded scene would be.
    const Scene scene = openScene(resourceRoot() + "/scenes/tabletop/default.json", 6);
    writeScene(scene, dir_.path().toStdString());
  }
  void segmentingCountersAreConsistent();
  void displayOnlySegmentsNothing();

 private:
  QTemporaryDir dir_;
};

namespace {
QString describe(const ReplayBenchResult& r) {
  return QString("received %1, segmented %2, shown %3, renders %4 in %5 s")
      .arg(r.received)
      .arg(r.segmented)
      .arg(r.shown)
      .arg(r.renders)
      .arg(r.seconds, 0, 'f', 1);
}

/// Replays the recorded scene in `w` (1280x720, euclidean, on screen) for `seconds`; `opened`
/// is false when the window could not be set up or the scene not opened.
ReplayBenchResult replayIn(MainWindow& w, const QString& folder, double seconds, bool segment) {
  w.setErrorDialogsEnabled(false);
  w.resize(1280, 720);
  if (!w.setAlgorithm("euclidean")) return {};
  w.show();
  if (!QTest::qWaitForWindowExposed(&w)) return {};
  return runReplayBench(*qApp, w, folder, seconds, segment);
}
}  // namespace

void TstLiveView::segmentingCountersAreConsistent() {
  MainWindow w;
  const ReplayBenchResult r = replayIn(w, dir_.path(), 4.0, true);
  QVERIFY(r.opened);
  const QString what = describe(r);
  QVERIFY2(r.received >= 3, qPrintable(what));
  QVERIFY2(r.segmented >= 1, qPrintable(what));
  QVERIFY2(r.shown >= 2, qPrintable(what));
  QVERIFY2(r.segmented <= r.received, qPrintable(what));
  QVERIFY2(r.shown <= r.received, qPrintable(what));
  // Re-colouring a frame when its result arrives renders again without counting as shown.
  QVERIFY2(r.shown <= r.renders, qPrintable(what));
  QVERIFY(r.handover_ms > 0);
}

void TstLiveView::displayOnlySegmentsNothing() {
  MainWindow w;
  const ReplayBenchResult r = replayIn(w, dir_.path(), 3.0, false);
  QVERIFY(r.opened);
  const QString what = describe(r);
  QVERIFY(!w.streamSegmentation());
  QVERIFY(!w.findChild<QCheckBox*>("segmentStreamCheck")->isChecked());
  QVERIFY2(r.segmented == 0, qPrintable(what));
  QVERIFY2(r.received >= 3, qPrintable(what));
  QVERIFY2(r.shown >= 2 && r.shown <= r.received, qPrintable(what));
}

int main(int argc, char** argv) {
  // VTK needs a core-profile context; the default format must be set before the application.
  QSurfaceFormat::setDefaultFormat(CloudView::defaultFormat());
  QApplication app(argc, argv);
  TstLiveView tc;
  return QTest::qExec(&tc, argc, argv);
}

#include "tst_live_view.moc"
