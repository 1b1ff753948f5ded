#pragma once
/// RASOR's main window: wires the 3-D view, the stream source, the algorithm and parameter-set
/// pickers, the schema-generated parameter panel, the segmentation worker and the annotation
/// panel together. It holds no algorithm logic of its own.
#include <QElapsedTimer>
#include <QList>
#include <QMainWindow>
#include <QPair>
#include <QRect>
#include <QString>
#include <QVector3D>

#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>

#include "core/io/scene.h"
#include "core/scoring/metrics.h"
#include "core/segmentation/segmentation.h"
#include "widgets/cloud_view.h"
#include "widgets/label_tracker.h"
#include "widgets/segmentation_controller.h"
#include "widgets/source_controller.h"

class QAction;
class QComboBox;
class QDoubleSpinBox;
class QDockWidget;
class QScrollArea;
class QGroupBox;
class QLabel;
class QMenu;
class QProgressBar;
class QTimer;
class QToolButton;

namespace rasor {

class AlgorithmSelector;
class AnnotationPanel;
class RefinePanel;
class ResultsView;
class ParameterPanel;
class ParameterSetPicker;
class SourcePanel;

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  /// How the points are coloured. Values are the display-mode combo's indices.
  enum class DisplayMode { Rgb = 0, Segments = 1, GroundTruth = 2, Diagnostics = 3 };

  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  /// Opens a PCD/PLY file, a scene folder, a scene.json or a scene description and shows its
  /// first scan, then segments it; the scene's scans become the replay stream (paused). On
  /// failure reports the file and problem (message box when dialogs are enabled, always on
  /// stderr and through errorReported) and returns false; the previous scan stays shown.
  bool openPath(const QString& path);
  /// Like openPath, but reads the scene and its first scan on a worker thread, so the window
  /// stays responsive; scanShown (or errorReported) follows. A later open supersedes it. The
  /// menus, the source panel and recent files use this.
  void openPathAsync(const QString& path);
  /// True while an openPathAsync is reading.
  bool opening() const { return opening_ > 0; }
  /// Shows an in-memory scan (e.g. from a stream) and segments it. `title` names it in the UI.
  void setScan(Scan scan, const QString& title = QString());

  /// Selects an algorithm by registry name; rebuilds the parameter panel with its defaults and
  /// re-segments. False for unknown names.
  bool setAlgorithm(const QString& name);
  QString algorithm() const;
  /// Selects a listed parameter set of the current algorithm by name and re-segments.
  bool setParameterSet(const QString& name);
  /// Reads a selector file (rasor-cli train-selector), offers it in the algorithm box as
  /// "selector: NAME" and chooses it: from then on the selector picks algorithm and parameter
  /// set for every scan, as `rasor-cli segment --selector` does. False (error reported, the
  /// algorithm unchanged) when the file cannot be read.
  bool openSelector(const QString& path);
  /// The algorithm-box entry of the selector in use ("selector: NAME"), "" without one.
  QString selectorEntry() const { return selector_entry_; }
  /// Refinement of unrecognised candidates (rasor-cli segment --refine) as the Refine box sets
  /// it; nullopt when off. It needs the recognition model.
  std::optional<Refinement> refinement() const;
  /// Turns refinement on with `algorithm`'s defaults as the stage (the Refine box, or rasor
  /// --refine); false for an unknown algorithm or without a recognition model.
  bool setRefinement(const QString& algorithm, int depth, int min_points);

  void setDisplayMode(DisplayMode mode);
  DisplayMode displayMode() const { return mode_; }

  /// Re-segments the current scan with the panel's parameters (no-op without a scan).
  /// Returns the worker request id, 0 when nothing was requested.
  quint64 resegment();

  /// Everything of the newest result shown (parameter set used, refinement counts, ...), or
  /// nullptr before the first one for this scan.
  const SegmentationResult* currentResult() const { return controller_->shown(); }
  /// The newest segmentation result shown, or nullptr before the first one for this scan.
  const Segmentation* currentSegmentation() const {
    const SegmentationResult* r = controller_->shown();
    return r ? &r->segmentation : nullptr;
  }
  /// The scan the current segmentation belongs to (while streaming it may lag the newest frame).
  ScanPtr segmentedScan() const {
    const SegmentationResult* r = controller_->shown();
    return r ? r->scan : nullptr;
  }
  /// Ground-truth metrics of the current result (when its scan has ground truth).
  std::optional<SegmentationMetrics> currentMetrics() const {
    const SegmentationResult* r = controller_->shown();
    return r ? r->metrics : std::nullopt;
  }
  /// Per-point colour ids of the current result (segment labels made stable between frames).
  const std::vector<std::uint32_t>& displayLabels() const { return display_labels_; }
  /// Object segments of the current result, -1 when there is none.
  int segmentCount() const;
  /// Worker wall-clock time of the current result (ms), 0 when there is none.
  double lastSegmentationMs() const {
    const SegmentationResult* r = controller_->shown();
    return r ? r->ms : 0;
  }
  /// The newest scan (opened, set or streamed).
  const ScanPtr& currentScan() const { return controller_->scan(); }
  /// The scan the 3-D view shows: in segment colourings the newest frame when the current result
  /// fits its pixel grid (organized frames of one sensor), else the segmented scan.
  ScanPtr shownScan() const { return view_scan_; }
  /// The open scene (empty name when the scan was set directly).
  const Scene& currentScene() const { return scene_; }

  /// Stream statistics since the source was set: frames shown, frames whose segmentation was
  /// skipped because a newer frame arrived first, and results per second over the last 2 s.
  int framesReceived() const { return source_->framesReceived(); }
  int framesDropped() const;
  double processingRate() const;
  /// GUI-thread time of the last streamed frame's hand-over: display update (conversion into VTK
  /// arrays, colours, labels) and the segmentation request, without the GL render (ms).
  double lastFrameMs() const { return last_frame_ms_; }
  /// Points drawn at most per frame while a stream plays (0 = all); paused frames are drawn in
  /// full. Default: kSoftwareStreamDisplayPoints on a software GPU (llvmpipe), else 0.
  void setStreamDisplayPoints(std::size_t n) { stream_display_points_ = n; }
  std::size_t streamDisplayPoints() const { return stream_display_points_; }
  /// Every 4th row and column of a 640x480 frame: llvmpipe on two loaded cores draws it in about
  /// 25 ms instead of 180 ms for the whole frame (rasor --bench-replay, README).
  static constexpr std::size_t kSoftwareStreamDisplayPoints = 20000;
  /// Index of the newest streamed frame (-1 before the first).
  int streamFrameIndex() const { return stream_index_; }
  /// Segments every streamed frame (default) or only shows it (display only: the frames are
  /// drawn at the sensor rate, coloured by the last result while it fits the sensor grid, else in
  /// RGB). Parameter edits still segment the shown frame.
  void setStreamSegmentation(bool on);
  bool streamSegmentation() const { return stream_segmentation_; }
  /// Counters since the window was made, consistent by construction: every streamed frame the
  /// GUI took (framesHandedOver), stream results shown (one per frame at most, so never more
  /// than frames handed over) and streamed frames that reached the screen (a render whose
  /// content is a newer stream frame than the previous render's; a re-render of the same frame,
  /// e.g. for new colours, does not count).
  int framesHandedOver() const { return controller_->framesOpened(); }
  int streamResultsShown() const { return stream_results_shown_; }
  int streamFramesRendered() const { return stream_frames_rendered_; }

  /// How long work must run before the busy indicator with Cancel appears (ms, default 500).
  void setBusyIndicatorDelay(int ms);
  int busyIndicatorDelay() const;
  /// Cancels the running and pending segmentation (the Cancel button of the busy indicator).
  void cancelSegmentation();

  /// Test seams for startLive: the "is a device connected" check and the live source made.
  void setLiveDeviceCheck(std::function<bool()> check) { live_device_check_ = std::move(check); }
  void setLiveSourceFactory(std::function<std::unique_ptr<FrameSource>(const QString&)> f) { live_factory_ = std::move(f); }
  /// Message boxes for errors (default on). Tests switch them off so nothing blocks.
  void setErrorDialogsEnabled(bool on) { dialogs_ = on; }
  /// Text of the last reported error ("" when none).
  const QString& lastError() const { return last_error_; }

  /// Restores window geometry, dock layout, last folder and recent files from QSettings; from
  /// then on they are saved when the window closes. Off unless called (tests never touch them).
  void restoreSettings();
  /// True when a window of frame geometry `window` lies fully on `screen` (available area);
  /// a saved layout that does not is replaced by the default one.
  static bool layoutFits(const QRect& window, const QRect& screen);
  /// Puts Annotation into the Source dock's tabs and gives the parameters the dock height the
  /// stream controls do not need (the default layout; restoreSettings applies it as well).
  void arrangeDocks();

  /// Points the camera at the object segments of the shown result (their bounding box fills the
  /// view); the whole cloud without a result. View > Frame Objects.
  void frameObjects();
  /// The algorithm chosen at start: `auto` when registered, else the best shipped one.
  static QString defaultAlgorithm();

  /// Loads a VFH recognition model (`rasor-cli train`): from then on every result's object
  /// candidates are recognised in the worker, their names drawn at the centroids (unknown
  /// segments stay unlabelled) and, for scenes with an annotation, the recognition score shown.
  /// Reports an error naming the file and returns false when it cannot be loaded.
  bool loadRecognitionModel(const QString& path);
  /// Opens a sweep results folder (`rasor-cli sweep`) in the results window: score-matrix heat
  /// map, profile and vote charts; double-clicking a cell opens that scan with that parameter
  /// set here. Reports an error naming the folder and returns false when it is not a sweep.
  bool openResults(const QString& folder);
  /// The results window (nullptr until results were opened).
  ResultsView* resultsView() const { return results_; }

  /// Recognitions of the shown result (empty without a model), left to right.
  const std::vector<Recognition>& recognitions() const { return recognitions_; }
  /// Recognition score of the shown result against the scene's annotation (nullopt without a
  /// model or an annotation).
  const std::optional<AnnotationScore>& recognitionScore() const { return recognition_score_; }

  /// Writes the annotation into the open scene folder's scene.json (atomically). Reports an
  /// error and returns false for scenes that are not folders (a bare scan, a description).
  bool saveAnnotation();

  /// The answer to "the annotation has unsaved edits".
  enum class UnsavedChoice { Save, Discard, Cancel };
  /// Asks what to do with unsaved annotation edits; `action` names what is about to happen
  /// ("quit", "open another scene", ...). The default asks with a message box when dialogs are
  /// enabled and discards otherwise; tests install their own answer.
  using UnsavedQuestion = std::function<UnsavedChoice(const QString& action)>;
  void setUnsavedQuestion(UnsavedQuestion question) { unsaved_question_ = std::move(question); }
  /// With unsaved annotation edits: asks, saves when told to. True when the caller may go on
  /// (nothing unsaved, saved, or discarded); false on Cancel or when saving failed.
  bool confirmUnsavedAnnotation(const QString& action);
  /// Closes the open scene (asking about unsaved annotation edits first): stops the stream,
  /// clears the view, the result and the annotation. False when the user cancelled.
  bool closeScene();

  /// Adopts a parameter set from elsewhere (a sweep cell, a file) for its algorithm: selects the
  /// algorithm, lists the set by its name in the parameter-set box (Revert returns to it) and
  /// re-segments. `origin` is shown as its tool tip (file or sweep folder). False for an
  /// unknown algorithm.
  bool adoptParameterSet(const ParameterSet& set, const QString& origin);
  /// Loads a parameter-set JSON file (`rasor-cli sweep`, Save as, hand-written) and adopts it.
  /// Reports an error naming the file and returns false when it cannot be read.
  bool openParameterSet(const QString& path);

  CloudView* cloudView() const { return view_; }
  ParameterPanel* parameterPanel() const { return panel_; }
  ParameterSetPicker* parameterSetPicker() const { return set_picker_; }
  SegmentationWorker* worker() const { return controller_->worker(); }
  SegmentationController* segmentationController() const { return controller_; }
  SourceController* sourceController() const { return source_; }
  SourcePanel* sourcePanel() const { return source_panel_; }
  AnnotationPanel* annotationPanel() const { return annotation_; }
  QComboBox* algorithmCombo() const { return algorithm_combo_; }
  QComboBox* displayModeCombo() const { return mode_combo_; }

 public slots:
  /// The 3-D view's pick: the point with this scan index was clicked. With annotation picking
  /// on, its segment is appended to the annotation. Returns true when an entry was added.
  bool pickPoint(int scan_index);
  /// Texts to draw in the view at 3-D positions (sensor frame, metres), e.g. recognised object
  /// names at segment centroids; replaces the previous ones. Annotation picks are drawn as well.
  void setTextLabels(const QList<QPair<QVector3D, QString>>& labels);
  /// A line about recognition (e.g. its score against the scene's annotation) shown in the
  /// result box under the segmentation figures; "" removes it.
  void setRecognitionSummary(const QString& text);
  /// Starts the live OpenNI2 device `uri` ("" = first). Errors (no device) are reported in one
  /// sentence; the open scene's stream stays (or is put back where it was when the device fails
  /// to start).
  bool startLive(const QString& uri = QString());
  void stopLive();

 signals:
  /// A segmentation result was received and displayed.
  void segmentationShown(quint64 request_id);
  /// A new scan is shown.
  void scanShown();
  /// A streamed frame arrived and is now the current scan.
  void frameShown(int index);
  /// An error was reported to the user (same text as on stderr).
  void errorReported(const QString& message);

 protected:
  void closeEvent(QCloseEvent* e) override;

 private:
  /// What reading a scene for opening produced (on a worker thread).
  struct Opened {
    Scene scene;
    Scan scan;
    QString error;
  };
  static Opened readForOpening(const QString& path);
  bool finishOpening(const QString& path, Opened opened);

  void buildUi();
  void buildMenus();
  void openDialog();
  void openFolderDialog();
  void saveViewDialog();
  void saveWindowDialog();
  void saveParameterSetDialog();
  void recordRequested(const QString& folder);
  void onStreamFrame(ScanPtr scan, int index, int count);
  void onSourceEvent(SourceEvent e, const QString& message);
  void onParametersChanged(const ParameterSet& params);
  void onResult(quint64 id, const SegmentationResult& result, bool stream);
  void onFailed(quint64 id, const QString& message);
  void applyDisplayMode();
  void updateStatus();
  void updateRates();
  /// Arms the busy indicator (after a request) or hides it (when the worker is idle).
  void updateBusy();
  void updateTextLabels();
  void updateGroundTruthAvailability();
  void addRecentFile(const QString& path);
  void rebuildRecentMenu();
  void reportError(const QString& title, const QString& message);

  UnsavedQuestion unsaved_question_;
  bool had_result_for_scan_ = false;
  void pivotOnObjects();
  std::function<bool()> live_device_check_;
  std::function<std::unique_ptr<FrameSource>(const QString&)> live_factory_;
  QDockWidget* source_dock_ = nullptr;
  QDockWidget* annotation_dock_ = nullptr;
  QDockWidget* controls_dock_ = nullptr;
  QScrollArea* scroll_ = nullptr;
  void fitPanelWidth();
  QGroupBox* result_box_ = nullptr;
  void updateResultTitle();
  void openParameterSetDialog();
  CloudView* view_ = nullptr;
  /// Owns view_ when it is not part of the window (no OpenGL on this platform).
  std::unique_ptr<CloudView> detached_view_;
  ParameterPanel* panel_ = nullptr;
  ParameterSetPicker* set_picker_ = nullptr;
  SegmentationController* controller_ = nullptr;
  RefinePanel* refine_panel_ = nullptr;
  /// Selector files opened so far by algorithm-box entry, and the entry in use ("" = none).
  std::map<QString, std::shared_ptr<const AlgorithmSelector>> selectors_;
  QString selector_entry_;
  bool chooseSelector(const QString& entry);
  SourceController* source_ = nullptr;
  SourcePanel* source_panel_ = nullptr;
  AnnotationPanel* annotation_ = nullptr;
  QComboBox* algorithm_combo_ = nullptr;
  QComboBox* mode_combo_ = nullptr;
  QDoubleSpinBox* point_size_ = nullptr;
  QLabel* points_label_ = nullptr;
  QLabel* segments_label_ = nullptr;
  QLabel* time_label_ = nullptr;
  QLabel* busy_label_ = nullptr;
  QLabel* result_label_ = nullptr;
  QAction* open_action_ = nullptr;
  QMenu* recent_menu_ = nullptr;
  QTimer* rate_timer_ = nullptr;
  /// Busy indicator with Cancel, shown once a segmentation has run for half a second.
  QProgressBar* busy_progress_ = nullptr;
  QToolButton* cancel_button_ = nullptr;
  QTimer* busy_timer_ = nullptr;

  Scene scene_;
  /// Folder whose scene.json the annotation is saved into ("" when the scene is not a folder).
  QString scene_folder_;
  ScanPtr view_scan_;
  std::vector<std::uint32_t> gt_objects_;
  std::vector<std::uint32_t> display_labels_;
  LabelTracker tracker_;
  int stream_index_ = -1;
  bool stream_segmentation_ = true;
  /// Stream sequence numbers (SegmentationController::sequenceOf) of the view's content and of
  /// the last rendered content; 0 = not a stream frame.
  int view_seq_ = 0;
  int rendered_seq_ = 0;
  int stream_results_shown_ = 0;
  int stream_frames_rendered_ = 0;
  RateMeter shown_;  ///< newer stream frames rendered, for the "shown" rate
  /// The scan whose finite points the status bar counted last.
  std::weak_ptr<const Scan> status_valid_scan_;
  std::size_t status_valid_count_ = 0;
  double last_frame_ms_ = 0;
  std::size_t stream_display_points_ = 0;
  /// What the view's colours were last computed from (applyDisplayMode).
  struct ColourKey {
    int scan_serial = -1;
    const void* result = nullptr;
    quint64 result_id = 0;
    DisplayMode mode = DisplayMode::Rgb;
    bool have_result = false;
    bool no_gt = true;
    bool operator==(const ColourKey& o) const {
      return scan_serial == o.scan_serial && result == o.result && result_id == o.result_id && mode == o.mode &&
             have_result == o.have_result && no_gt == o.no_gt;
    }
  };
  ColourKey colour_key_;
  std::vector<TextLabel> external_labels_;
  /// Shown over the view until the stream plays again (e.g. "device lost").
  QString stream_notice_;
  QString recognition_summary_;
  std::vector<Recognition> recognitions_;
  std::optional<AnnotationScore> recognition_score_;
  void loadModelDialog();
  void openResultsDialog();
  void showExperiment(const QString& scan_path, const ParameterSet& set);
  ResultsView* results_ = nullptr;
  void showRecognitions();
  DisplayMode mode_ = DisplayMode::Segments;
  bool dialogs_ = true;
  bool settings_ = false;
  /// Asynchronous opens in flight, and the generation of the newest (older results are dropped).
  int opening_ = 0;
  int open_generation_ = 0;
  QString last_error_;
  QString last_dir_;
  QStringList recent_;
};

}  // namespace rasor
