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
  std::vector<double> seg_ms, render_ms, gui_ms;
  int received = 0, segmented = 0, rendered = 0;
  QElapsedTimer clock;
  QObject::connect(&window, &MainWindow::frameShown, &app, [&](int) { ++received; });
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
  std::printf("medians: segmentation %.1f ms, render %.1f ms, GUI-thread blocks %.1f ms (%zu blocks > 0.5 ms)\n",
              median(seg_ms), median(render_ms), median(gui_ms), gui_ms.size());
  return 0;
}

}  // namespace rasor
