#pragma once
/// RASOR's main window: wires the 3-D view, the algorithm picker, the schema-generated parameter
/// panel and the segmentation worker together. It holds no algorithm logic of its own.
#include <QMainWindow>
#include <QString>

#include <memory>
#include <optional>

#include "core/io/scene.h"
#include "core/segmentation/segmentation.h"
#include "widgets/cloud_view.h"
#include "widgets/segmentation_worker.h"

class QAction;
class QComboBox;
class QDoubleSpinBox;
class QLabel;

namespace rasor {

class ParameterPanel;

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  /// How the points are coloured. Values are the display-mode combo's indices.
  enum class DisplayMode { Rgb = 0, Segments = 1, GroundTruth = 2 };

  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  /// Opens a PCD/PLY file, a scene folder, a scene.json or a scene description and shows its
  /// first scan, then segments it. On failure reports the file and problem (message box when
  /// dialogs are enabled, always on stderr and through errorReported) and returns false; the
  /// previous scan stays shown.
  bool openPath(const QString& path);
  /// Shows an in-memory scan (e.g. from a stream) and segments it. `title` names it in the UI.
  void setScan(Scan scan, const QString& title = QString());

  /// Selects an algorithm by registry name; rebuilds the parameter panel with its defaults and
  /// re-segments. False for unknown names.
  bool setAlgorithm(const QString& name);
  QString algorithm() const;

  void setDisplayMode(DisplayMode mode);
  DisplayMode displayMode() const { return mode_; }

  /// Re-segments the current scan with the panel's parameters (no-op without a scan).
  /// Returns the worker request id, 0 when nothing was requested.
  quint64 resegment();

  /// The newest segmentation result shown, or nullptr before the first one for this scan.
  const Segmentation* currentSegmentation() const { return segmentation_ ? &*segmentation_ : nullptr; }
  /// Object segments of the current result, -1 when there is none.
  int segmentCount() const;
  /// Worker wall-clock time of the current result (ms), 0 when there is none.
  double lastSegmentationMs() const { return last_ms_; }
  ScanPtr currentScan() const { return scan_; }
  /// The open scene (empty name when the scan was set directly).
  const Scene& currentScene() const { return scene_; }

  /// Message boxes for errors (default on). Tests switch them off so nothing blocks.
  void setErrorDialogsEnabled(bool on) { dialogs_ = on; }
  /// Text of the last reported error ("" when none).
  const QString& lastError() const { return last_error_; }

  CloudView* cloudView() const { return view_; }
  ParameterPanel* parameterPanel() const { return panel_; }
  SegmentationWorker* worker() const { return worker_; }
  QComboBox* algorithmCombo() const { return algorithm_combo_; }
  QComboBox* displayModeCombo() const { return mode_combo_; }

 signals:
  /// A segmentation result was received and displayed.
  void segmentationShown(quint64 request_id);
  /// A new scan is shown.
  void scanShown();
  /// An error was reported to the user (same text as on stderr).
  void errorReported(const QString& message);

 private:
  void buildUi();
  void openDialog();
  void openFolderDialog();
  void saveViewDialog();
  void onParametersChanged(const ParameterSet& params);
  void onFinished(quint64 id, const Segmentation& seg, double ms);
  void onFailed(quint64 id, const QString& message);
  void applyDisplayMode();
  void updateStatus();
  void updateGroundTruthAvailability();
  void reportError(const QString& title, const QString& message);

  CloudView* view_ = nullptr;
  /// Owns view_ when it is not part of the window (no OpenGL on this platform).
  std::unique_ptr<CloudView> detached_view_;
  ParameterPanel* panel_ = nullptr;
  SegmentationWorker* worker_ = nullptr;
  QComboBox* algorithm_combo_ = nullptr;
  QComboBox* mode_combo_ = nullptr;
  QDoubleSpinBox* point_size_ = nullptr;
  QLabel* points_label_ = nullptr;
  QLabel* segments_label_ = nullptr;
  QLabel* time_label_ = nullptr;
  QLabel* busy_label_ = nullptr;
  QAction* open_action_ = nullptr;

  Scene scene_;
  ScanPtr scan_;
  std::vector<std::uint32_t> gt_objects_;
  std::optional<Segmentation> segmentation_;
  double last_ms_ = 0;
  DisplayMode mode_ = DisplayMode::Segments;
  bool dialogs_ = true;
  QString last_error_;
  QString last_dir_;
};

}  // namespace rasor
