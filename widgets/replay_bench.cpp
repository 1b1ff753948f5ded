#include "widgets/replay_bench.h"

#include <QApplication>
#include <QCheckBox>
#include <QElapsedTimer>
#include <QPushButton>
#include <QTimer>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "core/sensors/replay_source.h"
#include "widgets/cloud_view.h"
#include "widgets/main_window.h"

namespace rasor {

namespace {
double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}
}  // namespace

int benchReplay(QApplication& app, MainWindow& window, const QString& folder, double seconds) {
  if (!window.openPath(folder)) return 1;
  std::vector<double> seg_ms, render_ms, gui_ms, frame_ms, upload_ms;
  int received = 0, segmented = 0, rendered = 0;
  QElapsedTimer clock;
  QObject::connect(&window, &MainWindow::frameShown, &app, [&](int) {
    ++received;
    frame_ms.push_back(window.lastFrameMs());
    if (window.cloudView()) upload_ms.push_back(window.cloudView()->lastUploadMs());
  });
  QObject::connect(&window, &MainWindow::segmentationShown, &app, [&](quint64) {
    ++segmented;
    seg_ms.push_back(window.lastSegmentationMs());
  });
  QObject::connect(window.cloudView(), &CloudView::frameRendered, &app, [&](double ms) {
    ++rendered;
    render_ms.push_back(ms);
  });
  window.findChild<QCheckBox*>("loopCheck")->setChecked(true);
  if (ReplaySource* r = window.sourceController()->replay()) r->setRate(30);
  window.findChild<QPushButton*>("playButton")->click();
  clock.start();
  // A timer firing every 5 ms sees how late the event loop is: its lateness is GUI-thread work.
  QElapsedTimer tick;
  tick.start();
  QTimer probe;
  probe.setInterval(5);
  QObject::connect(&probe, &QTimer::timeout, &app, [&] {
    const double late = static_cast<double>(tick.nsecsElapsed()) / 1e6 - 5.0;
    tick.restart();
    if (late > 0.5) gui_ms.push_back(late);
  });
  probe.start();
  QTimer::singleShot(static_cast<int>(seconds * 1000), &app, &QApplication::quit);
  app.exec();
  const double s = static_cast<double>(clock.elapsed()) / 1000.0;
  std::printf("bench-replay %s, %s, %.1f s: received %.1f frames/s, segmented %.1f/s, shown (rendered) %.1f/s, "
              "dropped %d\n",
              folder.toLocal8Bit().constData(), window.algorithm().toLocal8Bit().constData(), s, received / s,
              segmented / s, rendered / s, window.framesDropped());
  std::printf("medians: segmentation %.1f ms (worker), frame hand-over on the GUI thread %.1f ms (of it conversion "
              "to VTK %.1f ms), render %.1f ms, GUI thread per shown frame %.1f ms; event-loop stalls > 0.5 ms: "
              "median %.1f ms (%zu); display budget %zu points, %zu drawn\n",
              median(seg_ms), median(frame_ms), median(upload_ms), median(render_ms),
              median(frame_ms) + median(render_ms), median(gui_ms), gui_ms.size(), window.streamDisplayPoints(),
              window.cloudView() ? window.cloudView()->drawnPoints() : std::size_t(0));
  return 0;
}

}  // namespace rasor
