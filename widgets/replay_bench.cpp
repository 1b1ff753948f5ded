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

ReplayBenchResult runReplayBench(QApplication& app, MainWindow& window, const QString& folder, double seconds,
                                 bool segment) {
  ReplayBenchResult r;
  if (!window.openPath(folder)) return r;
  r.opened = true;
  window.setStreamSegmentation(segment);
  std::vector<double> seg_ms, render_ms, gui_ms, frame_ms, upload_ms;
  QObject::connect(&window, &MainWindow::frameShown, &app, [&](int) {
    frame_ms.push_back(window.lastFrameMs());
    if (window.cloudView()) upload_ms.push_back(window.cloudView()->lastUploadMs());
  });
  const int results0 = window.streamResultsShown();
  QObject::connect(&window, &MainWindow::segmentationShown, &app, [&](quint64) {
    if (window.streamResultsShown() > results0) seg_ms.push_back(window.lastSegmentationMs());
  });
  QObject::connect(window.cloudView(), &CloudView::frameRendered, &app, [&](double ms) { render_ms.push_back(ms); });
  window.findChild<QCheckBox*>("loopCheck")->setChecked(true);
  if (ReplaySource* rs = window.sourceController()->replay()) rs->setRate(30);
  // The window's own counters, as differences over the run.
  const int received0 = window.framesHandedOver(), shown0 = window.streamFramesRendered();
  const int dropped0 = window.framesDropped();
  QElapsedTimer clock;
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
  probe.stop();
  r.seconds = static_cast<double>(clock.elapsed()) / 1000.0;
  if (ReplaySource* rs = window.sourceController()->replay()) rs->pause();
  r.received = window.framesHandedOver() - received0;
  r.segmented = window.streamResultsShown() - results0;
  r.shown = window.streamFramesRendered() - shown0;
  r.renders = static_cast<int>(render_ms.size());
  r.dropped = window.framesDropped() - dropped0;
  r.segmentation_ms = median(seg_ms);
  r.handover_ms = median(frame_ms);
  r.upload_ms = median(upload_ms);
  r.render_ms = median(render_ms);
  r.stall_ms = median(gui_ms);
  r.stalls = gui_ms.size();
  r.display_budget = window.streamDisplayPoints();
  r.drawn = window.cloudView() ? window.cloudView()->drawnPoints() : 0;
  return r;
}

int benchReplay(QApplication& app, MainWindow& window, const QString& folder, double seconds, bool segment) {
  const ReplayBenchResult r = runReplayBench(app, window, folder, seconds, segment);
  if (!r.opened) return 1;
  const double s = std::max(r.seconds, 1e-3);
  const QString what = segment ? window.algorithm() : QStringLiteral("display only");
  std::printf("bench-replay %s, %s, %.1f s: received %.1f frames/s, segmented %.1f/s, shown %.1f/s, dropped %d\n",
              folder.toLocal8Bit().constData(), what.toLocal8Bit().constData(), s, r.received / s, r.segmented / s,
              r.shown / s, r.dropped);
  std::printf("counts: received %d, segmented %d, shown %d, renders %d\n", r.received, r.segmented, r.shown,
              r.renders);
  std::printf("medians: segmentation %.1f ms (worker), frame hand-over on the GUI thread %.1f ms (of it conversion "
              "to VTK %.1f ms), render %.1f ms, GUI thread per shown frame %.1f ms; event-loop stalls > 0.5 ms: "
              "median %.1f ms (%zu); display budget %zu points, %zu drawn\n",
              r.segmentation_ms, r.handover_ms, r.upload_ms, r.render_ms, r.handover_ms + r.render_ms, r.stall_ms,
              r.stalls, r.display_budget, r.drawn);
  return 0;
}

}  // namespace rasor
