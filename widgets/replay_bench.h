#pragma once
/// `rasor --bench-replay FOLDER`: drives the real window with a looped replay and reports where
/// the frames go (received by the GUI, segmented, rendered) and the per-stage medians.
#include <QString>

#include <cstddef>

class QApplication;

namespace rasor {

class MainWindow;

/// What one replay benchmark measured. Counts are of stream frames during the run; by the
/// window's counters segmented <= received and shown <= received always hold.
struct ReplayBenchResult {
  bool opened = false;
  double seconds = 0;      ///< wall-clock length of the run (s)
  int received = 0;        ///< frames the GUI thread took from the source
  int segmented = 0;       ///< stream results shown
  int shown = 0;           ///< renders that put a newer stream frame on the screen
  int renders = 0;         ///< all renders (also re-colouring the same frame)
  int dropped = 0;         ///< frames never segmented (replaced in the hand-over or in the worker queue)
  double segmentation_ms = 0;  ///< median worker time per result
  double handover_ms = 0;      ///< median GUI-thread time per frame without the render
  double upload_ms = 0;        ///< median of it spent converting into VTK arrays
  double render_ms = 0;        ///< median VTK render (paintGL) time
  double stall_ms = 0;         ///< median event-loop stall > 0.5 ms
  std::size_t stalls = 0;
  std::size_t display_budget = 0;  ///< points drawn at most per playing frame (0 = all)
  std::size_t drawn = 0;           ///< points drawn in the last frame
};

/// Opens `folder` in `window` and plays it looped at 30 Hz for `seconds` (display only when
/// `segment` is false), counting and timing as described in ReplayBenchResult. Runs the event
/// loop of `app` for that time; the window should be shown.
ReplayBenchResult runReplayBench(QApplication& app, MainWindow& window, const QString& folder, double seconds,
                                 bool segment = true);

/// runReplayBench, printed: frames/s received, segmented and shown, and the stage medians.
/// Returns the process exit code (1 when the folder cannot be opened).
int benchReplay(QApplication& app, MainWindow& window, const QString& folder, double seconds, bool segment = true);

}  // namespace rasor
