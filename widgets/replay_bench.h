#pragma once
/// `rasor --bench-replay FOLDER`: drives the real window with a looped replay and reports where
/// the frames go (received by the GUI, segmented, rendered) and the per-stage medians.
#include <QString>

class QApplication;

namespace rasor {

class MainWindow;

/// Opens `folder` in `window`, plays it looped at 30 Hz for `seconds` and prints frames/s
/// received, segmented and shown, and the medians of segmentation, GUI-thread frame handling and
/// render time (ms). Returns the process exit code (1 when the folder cannot be opened).
int benchReplay(QApplication& app, MainWindow& window, const QString& folder, double seconds);

}  // namespace rasor
