#include "widgets/main_window.h"

#include "widgets/results_view.h"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QComboBox>
#include <QDir>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QFutureWatcher>
#include <QtConcurrent/QtConcurrentRun>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QScreen>
#include <QGuiApplication>
#include <QInputDialog>
#include <QLabel>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QScrollBar>
#include <QSettings>
#include <QStandardItemModel>
#include <QStatusBar>
#include <QTabBar>
#include <QTimer>
#include <QToolButton>
#include <QUndoStack>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>
#include <exception>
#include <iostream>

#include "core/sensors/openni2_source.h"
#include "core/sensors/replay_source.h"
#include "core/segmentation/segmenter.h"
#include "core/selection/selector.h"
#include "widgets/annotation_panel.h"
#include "widgets/cloud_view.h"
#include "widgets/help_menu.h"
#include "widgets/label_layout.h"
#include "widgets/object_framing.h"
#include "widgets/parameter_panel.h"
#include "widgets/parameter_set_picker.h"
#include "widgets/refine_panel.h"
#include "widgets/source_panel.h"
#include "widgets/wheel_guard.h"
#include "core/common/build_info.h"


namespace rasor {

namespace {
constexpr int kMaxRecent = 8;
/// Version of the saved dock layout; layouts saved by older arrangements are not restored.
constexpr int kLayoutVersion = 2;
/// Window over which the processing rate is measured (ms).

/// Names offered for annotation: the scene's own names, then the object models RASOR ships.
QLabel* namedLabel(const QString& text, const char* name, QWidget* parent) {
  auto* l = new QLabel(text, parent);
  l->setObjectName(name);
  return l;
}

QStringList knownObjectNames(const Scene& scene) {
  QStringList names;
  for (const auto& n : scene.annotation) names << QString::fromStdString(n);
  for (const auto& [id, n] : scene.object_names) names << QString::fromStdString(n);
  const QFileInfoList models =
      QDir(QString::fromStdString(rasor::resourceRoot()) + "/resources/objects").entryInfoList({"*.json"}, QDir::Files, QDir::Name);
  for (const QFileInfo& f : models) names << f.completeBaseName();
  names.removeDuplicates();
  return names;
}
}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  registerMetaTypes();
  if (CloudView::softwareRenderer()) stream_display_points_ = kSoftwareStreamDisplayPoints;
  // An explicit budget (0 = every point) for measuring or for a fast GPU that was not recognised.
  if (const QByteArray env = qgetenv("RASOR_STREAM_DISPLAY_POINTS"); !env.isEmpty())
    stream_display_points_ = static_cast<std::size_t>(std::max(0LL, env.toLongLong()));
  controller_ = new SegmentationController(this);
  controller_->setObjectName("segmentationController");
  source_ = new SourceController(this);
  source_->setObjectName("sourceController");
  buildUi();
  buildMenus();
  connect(controller_, &SegmentationController::resultReady, this, &MainWindow::onResult);
  connect(controller_, &SegmentationController::failed, this, &MainWindow::onFailed);
  connect(controller_, &SegmentationController::requestEnded, this, &MainWindow::updateBusy);
  connect(controller_, &SegmentationController::started, this, [this] { busy_label_->setText(tr("Segmenting…")); });
  connect(source_, &SourceController::frameArrived, this, &MainWindow::onStreamFrame);
  connect(source_, &SourceController::sourceEvent, this, &MainWindow::onSourceEvent);
  connect(view_, &CloudView::frameRendered, this, [this](double) {
    if (view_seq_ > rendered_seq_) {
      rendered_seq_ = view_seq_;
      ++stream_frames_rendered_;
      shown_.note();
    }
  });
  connect(source_, &SourceController::errorOccurred, this,
          [this](const QString& m) { reportError(tr("Stream"), m); });

  setAlgorithm(defaultAlgorithm());
  // After the first algorithm: a broken shipped set is reported when its algorithm is chosen,
  // not as a message box before the window exists.
  connect(set_picker_, &ParameterSetPicker::errorOccurred, this,
          [this](const QString& m) { reportError(tr("Parameter set"), m); });
  updateStatus();
  updateResultTitle();
}

MainWindow::~MainWindow() {
  // Results and frames arriving during teardown must not touch half-destroyed widgets.
  disconnect(controller_, nullptr, this, nullptr);
  disconnect(source_, nullptr, this, nullptr);
  source_->clear();
  if (source_->recording()) source_->stopRecording();
  controller_->cancel();
}

void MainWindow::buildUi() {
  setWindowTitle("RASOR");
  resize(1280, 800);
  setDockOptions(QMainWindow::AnimatedDocks | QMainWindow::AllowTabbedDocks);

  view_ = new CloudView;
  view_->setObjectName("cloudView");
  if (CloudView::openGlAvailable()) {
    setCentralWidget(view_);
  } else {
    // Kept out of the window (see CloudView::openGlAvailable) but fully usable through the API.
    detached_view_.reset(view_);
    auto* placeholder = new QLabel(
        tr("The 3-D view needs OpenGL, which the platform \"%1\" does not provide.").arg(QGuiApplication::platformName()),
        this);
    placeholder->setObjectName("cloudViewPlaceholder");
    placeholder->setAlignment(Qt::AlignCenter);
    setCentralWidget(placeholder);
  }
  connect(view_, &CloudView::pointPicked, this, &MainWindow::pickPoint);
  // Rotation and zoom pivot about what was clicked.
  connect(view_, &CloudView::pointPicked, this, [this](int i) {
    if (view_scan_ && i >= 0 && static_cast<std::size_t>(i) < view_scan_->size()) {
      const auto& p = (*view_scan_->cloud)[static_cast<std::size_t>(i)];
      view_->setPivot(QVector3D(p.x, p.y, p.z));
    }
  });

  // --- source dock ---
  auto* source_dock = new QDockWidget(tr("Source"), this);
  source_dock->setObjectName("sourceDock");
  source_panel_ = new SourcePanel(source_, source_dock);
  source_panel_->setObjectName("sourcePanel");
  source_dock->setWidget(source_panel_);
  addDockWidget(Qt::RightDockWidgetArea, source_dock);
  connect(source_panel_, &SourcePanel::openRequested, this, &MainWindow::openDialog);
  connect(source_panel_, &SourcePanel::openFolderRequested, this, &MainWindow::openFolderDialog);
  connect(source_panel_, &SourcePanel::liveRequested, this, &MainWindow::startLive);
  connect(source_panel_, &SourcePanel::liveStopRequested, this, &MainWindow::stopLive);
  connect(source_panel_, &SourcePanel::recordRequested, this, &MainWindow::recordRequested);
  connect(source_panel_, &SourcePanel::segmentStreamToggled, this, &MainWindow::setStreamSegmentation);

  // --- segmentation dock ---
  auto* dock = new QDockWidget(tr("Segmentation"), this);
  dock->setObjectName("controlsDock");
  auto* controls = new QWidget(dock);
  controls->setObjectName("controlsWidget");
  auto* v = new QVBoxLayout(controls);
  v->setContentsMargins(6, 4, 6, 4);
  v->setSpacing(4);
  auto* top = new QFormLayout;
  algorithm_combo_ = new QComboBox(controls);
  algorithm_combo_->setObjectName("algorithmCombo");
  for (const auto& n : SegmenterRegistry::instance().names()) {
    const Segmenter& s = SegmenterRegistry::instance().get(n);
    algorithm_combo_->addItem(QString::fromStdString(n));
    algorithm_combo_->setItemData(algorithm_combo_->count() - 1, QString::fromStdString(s.description()),
                                  Qt::ToolTipRole);
  }
  top->addRow(namedLabel(tr("Algorithm"), "algorithmLabel", controls), algorithm_combo_);
  set_picker_ = new ParameterSetPicker(controls);
  set_picker_->setObjectName("parameterSetPicker");
  top->addRow(namedLabel(tr("Parameter set"), "parameterSetLabel", controls), set_picker_);
  mode_combo_ = new QComboBox(controls);
  mode_combo_->setObjectName("displayModeCombo");
  mode_combo_->addItems({tr("RGB"), tr("Segments"), tr("Ground truth"), tr("Diagnostics")});
  mode_combo_->setItemData(3, tr("All segments with the algorithm's planes and hulls"), Qt::ToolTipRole);
  mode_combo_->setCurrentIndex(static_cast<int>(mode_));
  point_size_ = new QDoubleSpinBox(controls);
  point_size_->setObjectName("pointSizeSpin");
  point_size_->setRange(1, 20);
  point_size_->setDecimals(0);
  point_size_->setSuffix(" px");
  point_size_->setToolTip(tr("Point size"));
  point_size_->setValue(view_->pointSize());
  // Colouring and point size share a row: every row saved here is one more slider row.
  auto* mode_row = new QHBoxLayout;
  mode_row->setContentsMargins(0, 0, 0, 0);
  mode_row->addWidget(mode_combo_, 1);
  mode_row->addWidget(namedLabel(tr("Point size"), "pointSizeLabel", controls));
  mode_row->addWidget(point_size_);
  top->addRow(namedLabel(tr("Colour by"), "displayModeLabel", controls), mode_row);
  v->addLayout(top);

  panel_ = new ParameterPanel;
  panel_->setObjectName("parameterPanel");
  auto* scroll = new QScrollArea(controls);
  scroll->setObjectName("parameterScroll");
  scroll->setWidgetResizable(true);
  scroll->setFrameShape(QFrame::NoFrame);
  scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  // Always there: a bar that comes and goes (the result text below wraps into more or fewer
  // lines as its timings change) would change the dock's width and move the 3-D view.
  scroll->setVerticalScrollBarPolicy(Qt::ScrollBarAlwaysOn);
  scroll->setWidget(panel_);
  v->addWidget(scroll, 1);
  auto* reset_params = new QPushButton(tr("Reset to defaults"), controls);
  reset_params->setObjectName("resetParametersButton");
  v->addWidget(reset_params);
  refine_panel_ = new RefinePanel(controls);
  refine_panel_->setModelAvailable(false);  // until a recognition model is loaded
  v->addWidget(refine_panel_);

  auto* result_box = new QGroupBox(tr("Result"), controls);
  result_box_ = result_box;
  result_box->setObjectName("resultGroup");
  auto* rl = new QVBoxLayout(result_box);
  result_label_ = new QLabel(result_box);
  result_label_->setObjectName("resultLabel");
  result_label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  result_label_->setWordWrap(true);
  // Its text (timings, recognitions) changes with every result: it wraps into the dock's width
  // and never widens the dock, or the 3-D view's width would depend on when a result arrived.
  result_label_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  rl->addWidget(result_label_);
  v->addWidget(result_box);
  dock->setWidget(controls);
  addDockWidget(Qt::RightDockWidgetArea, dock);
  scroll_ = scroll;
  controls_dock_ = dock;

  // --- annotation dock ---
  auto* ann_dock = new QDockWidget(tr("Annotation"), this);
  ann_dock->setObjectName("annotationDock");
  annotation_ = new AnnotationPanel(ann_dock);
  annotation_->setObjectName("annotationPanel");
  ann_dock->setWidget(annotation_);
  addDockWidget(Qt::RightDockWidgetArea, ann_dock);
  source_dock_ = source_dock;
  annotation_dock_ = ann_dock;
  // Source and Annotation share one tabbed place of the height they need, not growing with the
  // window: the parameters get the rest (see arrangeDocks).
  for (QDockWidget* d : {source_dock, ann_dock}) d->setSizePolicy(QSizePolicy::Preferred, QSizePolicy::Maximum);
  arrangeDocks();
  source_dock->raise();
  WheelGuard::install(controls);
  WheelGuard::install(source_panel_);
  WheelGuard::install(annotation_);
  connect(annotation_, &AnnotationPanel::annotationChanged, this, &MainWindow::updateTextLabels);
  connect(annotation_, &AnnotationPanel::saveRequested, this, &MainWindow::saveAnnotation);

  connect(algorithm_combo_, &QComboBox::currentTextChanged, this, [this](const QString& n) { setAlgorithm(n); });
  connect(mode_combo_, qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this](int i) { setDisplayMode(static_cast<DisplayMode>(i)); });
  connect(point_size_, qOverload<double>(&QDoubleSpinBox::valueChanged), view_, &CloudView::setPointSize);
  connect(panel_, &ParameterPanel::parametersChanged, this, &MainWindow::onParametersChanged);
  connect(reset_params, &QPushButton::clicked, panel_, &ParameterPanel::resetToDefaults);
  connect(refine_panel_, &RefinePanel::changed, this, [this] {
    controller_->worker()->setRefinement(refine_panel_->refinement());
    updateResultTitle();
    resegment();
  });
  connect(set_picker_, &ParameterSetPicker::setChosen, this, [this](const ParameterSet& set) {
    panel_->setParameters(set);
    set_picker_->compareWith(panel_->parameters());
    updateResultTitle();
    resegment();
  });
  connect(set_picker_, &ParameterSetPicker::saveAsRequested, this, &MainWindow::saveParameterSetDialog);

  // --- status bar ---
  points_label_ = new QLabel(this);
  points_label_->setObjectName("pointsLabel");
  segments_label_ = new QLabel(this);
  segments_label_->setObjectName("segmentsLabel");
  time_label_ = new QLabel(this);
  time_label_->setObjectName("timeLabel");
  busy_label_ = new QLabel(this);
  busy_label_->setObjectName("busyLabel");
  statusBar()->setObjectName("statusBar");
  busy_progress_ = new QProgressBar(this);
  busy_progress_->setObjectName("busyProgress");
  busy_progress_->setRange(0, 0);  // no fraction is known: an indeterminate bar
  busy_progress_->setMaximumWidth(120);
  busy_progress_->hide();
  cancel_button_ = new QToolButton(this);
  cancel_button_->setObjectName("cancelSegmentationButton");
  cancel_button_->setText(tr("Cancel"));
  cancel_button_->setToolTip(tr("Stop the running segmentation"));
  cancel_button_->hide();
  connect(cancel_button_, &QToolButton::clicked, this, &MainWindow::cancelSegmentation);
  busy_timer_ = new QTimer(this);
  busy_timer_->setObjectName("busyTimer");
  busy_timer_->setSingleShot(true);
  busy_timer_->setInterval(500);
  connect(busy_timer_, &QTimer::timeout, this, [this] {
    if (!controller_->busy() && !opening()) return;
    busy_progress_->show();
    cancel_button_->show();
  });
  statusBar()->addPermanentWidget(busy_progress_);
  statusBar()->addPermanentWidget(cancel_button_);
  statusBar()->addPermanentWidget(busy_label_);
  statusBar()->addPermanentWidget(points_label_);
  statusBar()->addPermanentWidget(segments_label_);
  statusBar()->addPermanentWidget(time_label_);

  rate_timer_ = new QTimer(this);
  rate_timer_->setObjectName("rateTimer");
  rate_timer_->setInterval(500);
  connect(rate_timer_, &QTimer::timeout, this, &MainWindow::updateRates);
}

void MainWindow::buildMenus() {
  menuBar()->setObjectName("menuBar");
  QMenu* file = menuBar()->addMenu(tr("&File"));
  file->setObjectName("menuFile");
  file->menuAction()->setObjectName("actionMenuFile");
  open_action_ = file->addAction(tr("&Open…"), this, &MainWindow::openDialog);
  open_action_->setObjectName("actionOpen");
  open_action_->setShortcut(QKeySequence::Open);
  open_action_->setStatusTip(tr("Open a PCD or PLY scan, a scene.json or a scene description"));
  QAction* open_folder = file->addAction(tr("Open &Folder…"), this, &MainWindow::openFolderDialog);
  open_folder->setObjectName("actionOpenFolder");
  open_folder->setStatusTip(tr("Open a scene folder (scene.json or a folder of PCD files)"));
  QAction* open_set = file->addAction(tr("Open &Parameter Set…"), this, &MainWindow::openParameterSetDialog);
  open_set->setObjectName("actionOpenParameterSet");
  open_set->setStatusTip(tr("Load a parameter-set JSON file (any algorithm) and segment with it"));
  QAction* open_selector = file->addAction(tr("Open Se&lector…"), this, [this] {
    const QString path = QFileDialog::getOpenFileName(this, tr("Open selector"), last_dir_,
                                                      tr("Selectors (*.json);;All files (*)"));
    if (!path.isEmpty()) openSelector(path);
  });
  open_selector->setObjectName("actionOpenSelector");
  open_selector->setStatusTip(
      tr("Load a selector (rasor-cli train-selector): it chooses algorithm and parameter set for every scan"));
  recent_menu_ = file->addMenu(tr("Open &Recent"));
  recent_menu_->setObjectName("menuRecent");
  recent_menu_->menuAction()->setObjectName("actionMenuRecent");
  rebuildRecentMenu();
  file->addSeparator();
  QAction* save = file->addAction(tr("&Save Annotation"), this, &MainWindow::saveAnnotation);
  save->setObjectName("actionSaveAnnotation");
  save->setShortcut(QKeySequence::Save);
  save->setStatusTip(tr("Write the annotation into the scene's scene.json"));
  QAction* save_set = file->addAction(tr("Save Parameter Set &As…"), this, &MainWindow::saveParameterSetDialog);
  save_set->setObjectName("actionSaveParameterSet");
  QAction* load_model = file->addAction(tr("Load Recognition &Model…"), this, &MainWindow::loadModelDialog);
  load_model->setObjectName("loadModelAction");
  load_model->setStatusTip(tr("Load a VFH model (rasor-cli train) to recognise and label the segments"));
  QAction* open_results = file->addAction(tr("Open Sweep &Results…"), this, &MainWindow::openResultsDialog);
  open_results->setObjectName("openResultsAction");
  open_results->setStatusTip(tr("Open a rasor-cli sweep folder: score matrix, profiles, votes, export"));
  QAction* save_view = file->addAction(tr("Save &View as PNG…"), this, &MainWindow::saveViewDialog);
  save_view->setObjectName("actionSaveView");
  QAction* save_window = file->addAction(tr("Save &Window Screenshot…"), this, &MainWindow::saveWindowDialog);
  save_window->setObjectName("actionSaveWindow");
  file->addSeparator();
  QAction* close_scene = file->addAction(tr("&Close Scene"), this, [this] { closeScene(); });
  close_scene->setObjectName("actionCloseScene");
  close_scene->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_W));
  QAction* quit = file->addAction(tr("&Quit"), this, &QWidget::close);
  quit->setObjectName("actionQuit");
  quit->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_Q));  // QKeySequence::Quit is empty on some desktops

  QMenu* edit = menuBar()->addMenu(tr("&Edit"));
  edit->setObjectName("menuEdit");
  edit->menuAction()->setObjectName("actionMenuEdit");
  QAction* undo = annotation_->undoStack()->createUndoAction(this, tr("&Undo"));
  undo->setObjectName("actionUndo");
  undo->setShortcut(QKeySequence::Undo);
  QAction* redo = annotation_->undoStack()->createRedoAction(this, tr("&Redo"));
  redo->setObjectName("actionRedo");
  redo->setShortcut(QKeySequence::Redo);
  edit->addAction(undo);
  edit->addAction(redo);

  QMenu* view = menuBar()->addMenu(tr("&View"));
  view->setObjectName("menuView");
  view->menuAction()->setObjectName("actionMenuView");
  QAction* reset_view = view->addAction(tr("&Reset View"), this, [this] {
    view_->resetCamera();
    pivotOnObjects();  // the sensor's view, still rotating about the objects
  });
  reset_view->setObjectName("actionResetView");
  reset_view->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_R));
  QAction* frame = view->addAction(tr("&Frame Objects"), this, &MainWindow::frameObjects);
  frame->setObjectName("actionFrameObjects");
  frame->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_F));
  frame->setStatusTip(tr("Point the camera at the object segments (not the whole room)"));
  view->addSeparator();
  for (QDockWidget* d : findChildren<QDockWidget*>()) {
    QAction* toggle = d->toggleViewAction();
    toggle->setObjectName("actionShow_" + d->objectName());
    view->addAction(toggle);
  }

  menuBar()->addMenu(new HelpMenu(this));
}

// --- settings ----------------------------------------------------------------------------------

void MainWindow::arrangeDocks() {
  if (dockWidgetArea(annotation_dock_) != dockWidgetArea(source_dock_) || annotation_dock_->isFloating() ||
      !tabifiedDockWidgets(source_dock_).contains(annotation_dock_)) {
    annotation_dock_->setFloating(false);
    tabifyDockWidget(source_dock_, annotation_dock_);
  }
  // The stream controls need a few rows; the parameters get the rest of the height. The tab bar
  // of the tabbed place sits below the docks inside the same height, so it is added, or it
  // covers the panel's last row. Measured on a probe: the window's own tab bar exists only once
  // the layout has run.
  // One column for all three docks: it is as wide as the widest panel needs, so no panel is
  // clipped whatever the result text or the status bar hold.
  controls_dock_->setMinimumWidth(std::max({400, source_dock_->minimumSizeHint().width(),
                                            annotation_dock_->minimumSizeHint().width()}));
  QTabBar probe;
  probe.addTab(source_dock_->windowTitle());
  resizeDocks({source_dock_, controls_dock_}, {source_dock_->minimumSizeHint().height() + probe.sizeHint().height(), 10000},
              Qt::Vertical);
}

void MainWindow::fitPanelWidth() {
  // No horizontal scrolling: the panel's narrowest layout must fit, or spin boxes get clipped.
  const int bar = scroll_->verticalScrollBar() ? scroll_->verticalScrollBar()->sizeHint().width() : 16;
  scroll_->setMinimumWidth(panel_->minimumSizeHint().width() + bar + 2);
}

bool MainWindow::layoutFits(const QRect& window, const QRect& screen) {
  return screen.isValid() && window.isValid() && screen.contains(window.topLeft()) &&
         window.width() <= screen.width() && window.height() <= screen.height();
}

void MainWindow::restoreSettings() {
  settings_ = true;
  QSettings s;
  const QRect fresh = geometry();
  if (s.contains("window/geometry")) restoreGeometry(s.value("window/geometry").toByteArray());
  const QScreen* screen = this->screen() ? this->screen() : QGuiApplication::primaryScreen();
  const QRect available = screen ? screen->availableGeometry() : QRect();
  if (available.isValid() && !layoutFits(frameGeometry(), available)) {
    // Saved on a larger screen (or a different monitor set-up): start from the fresh layout.
    std::cerr << "rasor: the saved window layout does not fit the screen; using the default layout" << std::endl;
    setGeometry(fresh.intersected(available).isValid() ? fresh.intersected(available) : available);
  } else if (s.contains("window/state")) {
    // Layouts of an older dock arrangement are refused by the version and start fresh.
    restoreState(s.value("window/state").toByteArray(), kLayoutVersion);
  }
  arrangeDocks();
  last_dir_ = s.value("files/lastDir").toString();
  recent_ = s.value("files/recent").toStringList();
  rebuildRecentMenu();
}

void MainWindow::closeEvent(QCloseEvent* e) {
  if (!confirmUnsavedAnnotation(tr("quit"))) {
    e->ignore();
    return;
  }
  if (settings_) {
    QSettings s;
    s.setValue("window/geometry", saveGeometry());
    s.setValue("window/state", saveState(kLayoutVersion));
    s.setValue("files/lastDir", last_dir_);
    s.setValue("files/recent", recent_);
  }
  QMainWindow::closeEvent(e);
}

void MainWindow::addRecentFile(const QString& path) {
  const QString abs = QFileInfo(path).absoluteFilePath();
  recent_.removeAll(abs);
  recent_.prepend(abs);
  while (recent_.size() > kMaxRecent) recent_.removeLast();
  rebuildRecentMenu();
}

void MainWindow::rebuildRecentMenu() {
  if (!recent_menu_) return;
  recent_menu_->clear();
  for (int i = 0; i < recent_.size(); ++i) {
    const QString p = recent_[i];
    QAction* a = recent_menu_->addAction(QString("&%1 %2").arg(i + 1).arg(QFileInfo(p).fileName()),
                                         this, [this, p] { openPathAsync(p); });
    a->setObjectName(QString("actionRecent%1").arg(i + 1));
    a->setToolTip(p);
  }
  recent_menu_->setEnabled(!recent_.isEmpty());
}

// --- opening -----------------------------------------------------------------------------------

void MainWindow::openDialog() {
  const QString path = QFileDialog::getOpenFileName(
      this, tr("Open scan or scene"), last_dir_,
      tr("Scans and scenes (*.pcd *.ply *.json);;Point clouds (*.pcd *.ply);;Scenes (*.json);;All files (*)"));
  if (!path.isEmpty()) openPathAsync(path);
}

void MainWindow::openFolderDialog() {
  const QString path = QFileDialog::getExistingDirectory(this, tr("Open scene folder"), last_dir_);
  if (!path.isEmpty()) openPathAsync(path);
}

bool MainWindow::loadRecognitionModel(const QString& path) {
  std::shared_ptr<const VfhModel> model;
  try {
    model = std::make_shared<const VfhModel>(VfhModel::load(path.toStdString()));
  } catch (const std::exception& e) {
    reportError(tr("Recognition model"), QString::fromStdString(e.what()));
    return false;
  }
  controller_->worker()->setRecognitionModel(model);
  refine_panel_->setModelAvailable(true);
  controller_->worker()->setRefinement(refine_panel_->refinement());
  QStringList names;
  for (const auto& n : model->objects) names << QString::fromStdString(n);
  statusBar()->showMessage(tr("Recognition model %1: %2").arg(QFileInfo(path).fileName(), names.join(", ")), 10000);
  resegment();
  return true;
}

bool MainWindow::openResults(const QString& folder) {
  if (!results_) {
    results_ = new ResultsView(this);
    results_->setObjectName("resultsView");
    results_->setWindowFlag(Qt::Window);
    results_->resize(1000, 700);
    connect(results_, &ResultsView::experimentRequested, this, &MainWindow::showExperiment);
  }
  QString error;
  if (!results_->openFolder(folder, &error)) {
    reportError(tr("Sweep results"), error.isEmpty() ? tr("%1: not a sweep results folder").arg(folder) : error);
    return false;
  }
  results_->setWindowTitle(tr("Sweep results: %1").arg(folder));
  results_->show();
  results_->raise();
  return true;
}

void MainWindow::openResultsDialog() {
  const QString folder = QFileDialog::getExistingDirectory(this, tr("Open sweep results"), last_dir_);
  if (!folder.isEmpty()) openResults(folder);
}

void MainWindow::showExperiment(const QString& scan_path, const ParameterSet& set) {
  if (!openPath(scan_path)) return;
  const QString origin = results_ ? results_->windowTitle() : tr("sweep results");
  if (!adoptParameterSet(set, origin))
    reportError(tr("Sweep results"), tr("%1: unknown algorithm %2").arg(scan_path, QString::fromStdString(set.algorithm())));
}

bool MainWindow::adoptParameterSet(const ParameterSet& set, const QString& origin) {
  const QString alg = QString::fromStdString(set.algorithm());
  if (!SegmenterRegistry::instance().find(set.algorithm())) return false;
  if (panel_->algorithm() != alg) {
    // Switch without segmenting with the defaults first: the adopted set follows at once.
    const Segmenter& s = SegmenterRegistry::instance().get(set.algorithm());
    panel_->setSchema(alg, s.schema());
    set_picker_->setAlgorithm(alg, s.schema());
    fitPanelWidth();
    const QSignalBlocker block(algorithm_combo_);
    algorithm_combo_->setCurrentText(alg);
  }
  set_picker_->adopt(set, origin);  // emits setChosen: the panel shows it and re-segments
  return true;
}

bool MainWindow::openParameterSet(const QString& path) {
  ParameterSet set;
  try {
    set = loadParameterSetFile(path.toStdString());
  } catch (const std::exception& e) {
    reportError(tr("Open parameter set"), QString::fromUtf8(e.what()));
    return false;
  }
  if (set.name().empty()) set.setName(QFileInfo(path).completeBaseName().toStdString());
  if (!adoptParameterSet(set, QFileInfo(path).absoluteFilePath())) {
    reportError(tr("Open parameter set"),
                tr("%1: unknown algorithm \"%2\"").arg(path, QString::fromStdString(set.algorithm())));
    return false;
  }
  statusBar()->showMessage(tr("Parameter set %1 from %2").arg(QString::fromStdString(set.name()), path), 5000);
  return true;
}

void MainWindow::openParameterSetDialog() {
  const QString path = QFileDialog::getOpenFileName(this, tr("Open parameter set"), last_dir_,
                                                    tr("Parameter sets (*.json);;All files (*)"));
  if (!path.isEmpty()) openParameterSet(path);
}

bool MainWindow::confirmUnsavedAnnotation(const QString& action) {
  if (!annotation_->dirty()) return true;
  UnsavedChoice choice = UnsavedChoice::Discard;
  if (unsaved_question_) {
    choice = unsaved_question_(action);
  } else if (dialogs_) {
    QMessageBox box(QMessageBox::Question, tr("Unsaved annotation"),
                    tr("The annotation of %1 has unsaved edits. Save them before you %2?")
                        .arg(scene_.name.empty() ? tr("this scene") : QString::fromStdString(scene_.name), action),
                    QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, this);
    box.setObjectName("unsavedAnnotationBox");
    box.setDefaultButton(QMessageBox::Save);
    const int r = box.exec();
    choice = r == QMessageBox::Save ? UnsavedChoice::Save : r == QMessageBox::Discard ? UnsavedChoice::Discard
                                                                                      : UnsavedChoice::Cancel;
  }
  switch (choice) {
    case UnsavedChoice::Save:
      return saveAnnotation();
    case UnsavedChoice::Discard:
      annotation_->markSaved();  // asked once: a later question for the same edits would be noise
      return true;
    case UnsavedChoice::Cancel:
      break;
  }
  return false;
}

bool MainWindow::closeScene() {
  if (!confirmUnsavedAnnotation(tr("close the scene"))) return false;
  ++open_generation_;  // an open still reading is dropped as well
  source_->clear();
  controller_->cancel();
  controller_->close();
  scene_ = Scene();
  scene_folder_.clear();
  view_scan_.reset();
  display_labels_.clear();
  gt_objects_.clear();
  tracker_.reset();
  recognitions_.clear();
  recognition_score_.reset();
  recognition_summary_.clear();
  external_labels_.clear();
  stream_index_ = -1;
  stream_notice_.clear();
  view_->clear();
  annotation_->setScene({}, knownObjectNames(scene_));
  source_panel_->sourceChanged();
  updateGroundTruthAvailability();
  setWindowTitle("RASOR");
  applyDisplayMode();
  updateStatus();
  updateBusy();
  return true;
}

void MainWindow::loadModelDialog() {
  const QString path = QFileDialog::getOpenFileName(this, tr("Load recognition model"), last_dir_,
                                                    tr("VFH models (*.vfh);;All files (*)"));
  if (!path.isEmpty()) loadRecognitionModel(path);
}

void MainWindow::showRecognitions() {
  QList<QPair<QVector3D, QString>> labels;
  for (const Recognition& r : recognitions_)
    if (r.known)
      labels.append({QVector3D(r.centroid.x(), r.centroid.y(), r.centroid.z()), QString::fromStdString(r.name)});
  setTextLabels(labels);
  recognition_score_.reset();
  const auto& annotation = scene_.annotation;
  int known = 0;
  for (const Recognition& r : recognitions_) known += r.known ? 1 : 0;
  QString summary = tr("Recognised %1 of %2 objects").arg(known).arg(recognitions_.size());
  if (!annotation.empty()) {
    recognition_score_ = scoreRecognitions(annotation, recognitions_);
    summary += tr("; score S %1 of %2 (%3 annotated objects matched)")
                   .arg(recognition_score_->score, 0, 'f', 2)
                   .arg(recognition_score_->annotated)
                   .arg(recognition_score_->matched);
  }
  setRecognitionSummary(summary);
}

void MainWindow::saveViewDialog() {
  const QString path = QFileDialog::getSaveFileName(this, tr("Save view"), last_dir_, tr("PNG images (*.png)"));
  if (path.isEmpty()) return;
  if (!view_->saveImage(path)) reportError(tr("Save view"), tr("%1: cannot write the image").arg(path));
}

void MainWindow::saveWindowDialog() {
  const QString path = QFileDialog::getSaveFileName(this, tr("Save window"), last_dir_, tr("PNG images (*.png)"));
  if (path.isEmpty()) return;
  view_->grabImage();  // a fresh GL frame before the widgets are grabbed
  if (!grab().save(path, "PNG")) reportError(tr("Save window"), tr("%1: cannot write the image").arg(path));
}

MainWindow::Opened MainWindow::readForOpening(const QString& path) {
  Opened o;
  try {
    o.scene = openScene(path.toStdString());
    if (o.scene.scanCount() == 0) throw FormatError(path.toStdString(), "scans", "the scene contains no scans");
    o.scan = o.scene.scan(0);
  } catch (const std::exception& e) {
    o.error = QString::fromUtf8(e.what());
    // rasor::Error messages name the file already; other exceptions may not.
    if (!o.error.contains(path) && !o.error.contains(QFileInfo(path).fileName())) o.error = path + ": " + o.error;
  }
  return o;
}

bool MainWindow::openPath(const QString& path) {
  if (!confirmUnsavedAnnotation(tr("open %1").arg(QFileInfo(path).fileName()))) return false;
  ++open_generation_;  // an asynchronous open still reading must not replace this one
  QApplication::setOverrideCursor(Qt::WaitCursor);
  Opened o = readForOpening(path);
  QApplication::restoreOverrideCursor();
  return finishOpening(path, std::move(o));
}

void MainWindow::openPathAsync(const QString& path) {
  if (!confirmUnsavedAnnotation(tr("open %1").arg(QFileInfo(path).fileName()))) return;
  const int generation = ++open_generation_;
  ++opening_;
  busy_label_->setText(tr("Opening %1…").arg(QFileInfo(path).fileName()));
  busy_timer_->start();
  auto* watcher = new QFutureWatcher<Opened>(this);
  watcher->setObjectName("openWatcher");
  connect(watcher, &QFutureWatcher<Opened>::finished, this, [this, watcher, generation, path] {
    watcher->deleteLater();
    --opening_;
    updateBusy();
    if (generation != open_generation_) return;  // superseded by a later open
    finishOpening(path, watcher->result());
  });
  watcher->setFuture(QtConcurrent::run(&MainWindow::readForOpening, path));
}

bool MainWindow::finishOpening(const QString& path, Opened opened) {
  if (!opened.error.isEmpty()) {
    reportError(tr("Cannot open"), opened.error);
    return false;
  }
  Scene scene = std::move(opened.scene);
  Scan scan = std::move(opened.scan);
  const QFileInfo info(path);
  last_dir_ = info.absolutePath();
  addRecentFile(path);
  scene_ = std::move(scene);
  if (info.isDir())
    scene_folder_ = info.absoluteFilePath();
  else if (info.fileName() == "scene.json" && !scene_.description)
    scene_folder_ = info.absolutePath();
  else
    scene_folder_.clear();
  stream_notice_.clear();
  QString title = QString::fromStdString(scene_.name);
  if (title.isEmpty()) title = info.fileName();
  setScan(std::move(scan), title);

  // The scene's scans are the replay stream; the first one is on screen already.
  try {
    auto replay = std::make_unique<ReplaySource>(scene_);
    replay->cue(1);
    source_->setSource(std::move(replay));
  } catch (const std::exception&) {
    source_->clear();  // openScene succeeded, so this cannot happen for a scene with scans
  }
  controller_->resetStreamCounts();
  stream_index_ = 0;
  source_panel_->sourceChanged();
  source_panel_->showFrame(0, static_cast<int>(scene_.scanCount()));
  rate_timer_->start();

  QStringList names;
  for (const auto& n : scene_.annotation) names << QString::fromStdString(n);
  annotation_->setScene(names, knownObjectNames(scene_));
  return true;
}

void MainWindow::setScan(Scan scan, const QString& title) {
  auto shared = std::make_shared<Scan>(std::move(scan));
  gt_objects_ = shared->hasGroundTruth() ? shared->groundTruthObjects() : std::vector<std::uint32_t>();
  controller_->open(std::move(shared));
  view_seq_ = 0;
  display_labels_.clear();
  tracker_.reset();
  had_result_for_scan_ = false;
  setWindowTitle(title.isEmpty() ? QString("RASOR") : QString("RASOR – %1").arg(title));
  view_->setScan(*currentScan(), true);
  view_scan_ = currentScan();
  updateGroundTruthAvailability();
  applyDisplayMode();
  updateStatus();
  emit scanShown();
  resegment();
}

// --- streams -----------------------------------------------------------------------------------

void MainWindow::onStreamFrame(ScanPtr scan, int index, int count) {
  if (!scan) return;
  QElapsedTimer spent;
  spent.start();
  const bool had_gt = !gt_objects_.empty();
  controller_->openFrame(std::move(scan));
  const Scan& frame = *controller_->scan();
  gt_objects_ = frame.hasGroundTruth() ? frame.groundTruthObjects() : std::vector<std::uint32_t>();
  if (had_gt != !gt_objects_.empty()) updateGroundTruthAvailability();
  stream_index_ = index;
  source_panel_->showFrame(index, count);
  // In segment modes the view keeps the newest *segmented* frame, so colours never sit on the
  // wrong points; RGB and ground truth show every frame at once.
  applyDisplayMode();
  if (stream_segmentation_ && !panel_->algorithm().isEmpty() && panel_->ruleProblem().isEmpty()) {
    controller_->segmentFrame(panel_->algorithm(), panel_->parameters());
    updateBusy();
  }
  updateStatus();
  last_frame_ms_ = static_cast<double>(spent.nsecsElapsed()) / 1e6;
  emit frameShown(index);
}

void MainWindow::onSourceEvent(SourceEvent e, const QString& message) {
  switch (e) {
    case SourceEvent::DeviceLost:
      std::cerr << "rasor: " << message.toStdString() << std::endl;
      statusBar()->showMessage(message);
      stream_notice_ = tr("Device lost – showing the last frame");
      applyDisplayMode();
      break;
    case SourceEvent::EndOfStream:
      statusBar()->showMessage(tr("End of the stream"), 5000);
      [[fallthrough]];
    case SourceEvent::Paused:
      // A thinned playing frame is drawn in full once the stream stands still.
      if (view_scan_ && view_->thinned()) {
        view_scan_.reset();
        applyDisplayMode();
      }
      break;
    case SourceEvent::Playing:
      rate_timer_->start();
      if (!stream_notice_.isEmpty()) {
        stream_notice_.clear();
        applyDisplayMode();
      }
      break;
    default:
      break;
  }
}

bool MainWindow::startLive(const QString& uri) {
  // Checked first, so the common case (nothing plugged in) leaves the open stream untouched
  // and says so in one sentence.
  if (uri.isEmpty() && (live_device_check_ ? !live_device_check_() : OpenNI2Source::listDevices().empty())) {
    reportError(tr("Live"), tr("No OpenNI2 device connected (Kinect v1, Xtion): check the USB cable, power and "
                               "device permissions, then press ↻ in the Source panel"));
    source_panel_->refreshDevices();
    return false;
  }
  stream_notice_.clear();
  ReplaySource* replay = source_->replay();
  const bool was_playing = replay && replay->running();
  source_->setSource(live_factory_ ? live_factory_(uri) : std::make_unique<OpenNI2Source>(uri.toStdString()));
  source_panel_->sourceChanged();
  controller_->resetStreamCounts();
  if (!source_->start()) {
    // The device is there but would not start: go back to the scene's replay where it was.
    source_->clear();
    if (scene_.scanCount() > 0) {
      try {
        auto back = std::make_unique<ReplaySource>(scene_);
        back->cue(static_cast<std::size_t>(std::max(0, stream_index_ + 1)) % scene_.scanCount());
        source_->setSource(std::move(back));
        if (was_playing) source_->start();
      } catch (const std::exception&) {
        source_->clear();
      }
    }
    source_panel_->sourceChanged();
    if (stream_index_ >= 0 && source_->replay())
      source_panel_->showFrame(stream_index_, static_cast<int>(scene_.scanCount()));
    return false;
  }
  scene_folder_.clear();
  rate_timer_->start();
  source_panel_->sourceChanged();
  return true;
}

void MainWindow::setStreamSegmentation(bool on) {
  stream_segmentation_ = on;
  source_panel_->setSegmentStream(on);
  updateStatus();
}

void MainWindow::stopLive() {
  source_->stop();
  source_panel_->sourceChanged();
}

void MainWindow::recordRequested(const QString& folder) {
  if (folder.isEmpty()) {
    const int n = source_->stopRecording();
    if (n >= 0) statusBar()->showMessage(tr("Recorded %1 frames").arg(n), 10000);
  } else if (source_->startRecording(folder)) {
    statusBar()->showMessage(tr("Recording into %1").arg(folder));
  }
  source_panel_->sourceChanged();
}

int MainWindow::framesDropped() const {
  return controller_->framesDropped() + source_->framesDroppedInHandover();
}

double MainWindow::processingRate() const { return controller_->resultRate(); }

void MainWindow::updateRates() {
  // Measured over slightly different windows; a result can never outrun the frames it came from.
  const double in = source_->receiveRate();
  source_panel_->showRates(in, std::min(in, processingRate()), std::min(in, shown_.rate()), framesDropped());
}

// --- segmentation ------------------------------------------------------------------------------

bool MainWindow::openSelector(const QString& path) {
  std::shared_ptr<const AlgorithmSelector> selector;
  try {
    selector = std::make_shared<const AlgorithmSelector>(AlgorithmSelector::load(path.toStdString()));
  } catch (const std::exception& e) {
    reportError(tr("Selector"), QString::fromUtf8(e.what()));
    return false;
  }
  const QString entry = QString("selector: %1").arg(QFileInfo(path).completeBaseName());
  selectors_[entry] = std::move(selector);
  if (algorithm_combo_->findText(entry) < 0) {
    const QSignalBlocker block(algorithm_combo_);
    algorithm_combo_->addItem(entry);
    algorithm_combo_->setItemData(algorithm_combo_->count() - 1,
                                  tr("%1: chooses algorithm and parameter set per scan").arg(path), Qt::ToolTipRole);
  }
  return chooseSelector(entry);
}

bool MainWindow::chooseSelector(const QString& entry) {
  const auto it = selectors_.find(entry);
  if (it == selectors_.end()) return false;
  selector_entry_ = entry;
  controller_->worker()->setSelector(it->second);
  // The selector chooses the set; the panel stays on the last algorithm, read-only.
  panel_->setEnabled(false);
  set_picker_->setEnabled(false);
  if (algorithm_combo_->currentText() != entry) {
    const QSignalBlocker block(algorithm_combo_);
    algorithm_combo_->setCurrentText(entry);
  }
  updateResultTitle();
  resegment();
  return true;
}

std::optional<Refinement> MainWindow::refinement() const { return refine_panel_->refinement(); }

bool MainWindow::setRefinement(const QString& algorithm, int depth, int min_points) {
  if (!refine_panel_->isEnabled()) return false;  // no recognition model
  return refine_panel_->setRefinement(algorithm, depth, min_points);
}

bool MainWindow::setAlgorithm(const QString& name) {
  if (selectors_.count(name)) return chooseSelector(name);
  const Segmenter* s = SegmenterRegistry::instance().find(name.toStdString());
  if (!s) return false;
  if (!selector_entry_.isEmpty()) {
    selector_entry_.clear();
    controller_->worker()->setSelector(nullptr);
    panel_->setEnabled(true);
    set_picker_->setEnabled(true);
  }
  if (panel_->algorithm() != name) {
    panel_->setSchema(name, s->schema());
    set_picker_->setAlgorithm(name, s->schema());
    fitPanelWidth();
  }
  updateResultTitle();
  if (algorithm_combo_->currentText() != name) {
    const QSignalBlocker block(algorithm_combo_);
    algorithm_combo_->setCurrentText(name);
  }
  resegment();
  return true;
}

QString MainWindow::algorithm() const { return panel_->algorithm(); }

bool MainWindow::setParameterSet(const QString& name) { return set_picker_->choose(name); }

quint64 MainWindow::resegment() {
  // A broken cross-field rule is shown in the panel; its set would only fail in the worker.
  if (!currentScan() || panel_->algorithm().isEmpty() || !panel_->ruleProblem().isEmpty()) return 0;
  busy_label_->setText(tr("Segmenting…"));
  const quint64 id = controller_->segment(panel_->algorithm(), panel_->parameters());
  updateBusy();
  return id;
}

void MainWindow::onParametersChanged(const ParameterSet&) {
  set_picker_->compareWith(panel_->parameters());
  updateResultTitle();
  resegment();
}

QString MainWindow::defaultAlgorithm() {
  // The best measured algorithm (README, leave-one-category-out on mOSD learn and the generated
  // scenes): grouping, at least as good as auto on both (whose shipped chooser returns it).
  for (const char* n : {"grouping", "auto", "cbs", "lccp"})
    if (SegmenterRegistry::instance().find(n)) return n;
  const auto names = SegmenterRegistry::instance().names();
  return names.empty() ? QString() : QString::fromStdString(names.front());
}

void MainWindow::frameObjects() {
  const SegmentationResult* r = controller_->shown();
  const auto box = r ? objectBounds(*r->scan->cloud, r->segmentation.labels) : std::nullopt;
  if (box)
    view_->frameBox(box->lo, box->hi);
  else
    view_->resetCamera();
}

void MainWindow::updateResultTitle() {
  if (!result_box_) return;
  QString refined;
  if (const auto r = refine_panel_ ? refine_panel_->refinement() : std::nullopt; r && !r->stages.empty())
    refined = tr(", refined with %1").arg(QString::fromStdString(r->stages.front().algorithm()));
  if (const SegmentationResult* shown = controller_->shown(); !refined.isEmpty() && shown &&
                                                             (shown->refine_splits > 0 || shown->refine_joins > 0))
    refined += (shown->refine_splits == 1 ? tr(" (1 split") : tr(" (%1 splits").arg(shown->refine_splits)) +
               (shown->refine_joins == 1 ? tr(", 1 join)") : tr(", %1 joins)").arg(shown->refine_joins));
  if (!selector_entry_.isEmpty()) {
    const SegmentationResult* shown = controller_->shown();
    const QString chose = shown && !shown->params.algorithm().empty()
                              ? tr(" chose %1, set %2")
                                    .arg(QString::fromStdString(shown->params.algorithm()),
                                         shown->params.name().empty() ? tr("default")
                                                                      : QString::fromStdString(shown->params.name()))
                              : QString();
    result_box_->setTitle(tr("Result: %1%2%3").arg(selector_entry_, chose, refined));
    return;
  }
  QString set = QString::fromStdString(set_picker_->current().name());
  if (set.isEmpty()) set = tr("default");
  result_box_->setTitle(tr("Result: %1, set %2%3%4")
                            .arg(panel_->algorithm(), set, set_picker_->modified() ? tr(" (modified)") : QString(), refined));
}

void MainWindow::updateBusy() {
  if (controller_->busy() || opening()) {
    if (!busy_timer_->isActive() && busy_progress_->isHidden()) busy_timer_->start();
  } else {
    busy_timer_->stop();
    busy_progress_->hide();
    cancel_button_->hide();
    busy_label_->clear();
  }
}

void MainWindow::setBusyIndicatorDelay(int ms) { busy_timer_->setInterval(std::max(0, ms)); }

int MainWindow::busyIndicatorDelay() const { return busy_timer_->interval(); }

void MainWindow::cancelSegmentation() {
  if (opening()) ++open_generation_;  // the file is still read, but its result is dropped
  controller_->cancel();
  busy_timer_->stop();
  busy_progress_->hide();
  cancel_button_->hide();
  busy_label_->clear();
  statusBar()->showMessage(tr("Segmentation cancelled"), 5000);
}

void MainWindow::onResult(quint64 id, const SegmentationResult& result, bool stream) {
  if (!controller_->busy()) busy_label_->clear();
  const Segmentation& seg = result.segmentation;
  if (stream) ++stream_results_shown_;
  display_labels_ = tracker_.track(seg.labels);
  if (result.recognitions) {
    recognitions_ = *result.recognitions;
    showRecognitions();
  }
  const bool first_result = !had_result_for_scan_;
  had_result_for_scan_ = true;
  // Names what the selector chose, and what refinement split and joined.
  if (!selector_entry_.isEmpty() || result.refine_attempts > 0 || result.refine_joins > 0) updateResultTitle();
  applyDisplayMode();
  if (first_result && !stream) pivotOnObjects();
  updateStatus();
  emit segmentationShown(id);
}

void MainWindow::onFailed(quint64, const QString& message) {
  busy_label_->clear();
  // Not a message box: a slider dragged through a bad region would raise one per position.
  last_error_ = message;
  std::cerr << "rasor: segmentation failed: " << message.toStdString() << std::endl;
  statusBar()->showMessage(tr("Segmentation failed: %1").arg(message), 10000);
  emit errorReported(message);
}

int MainWindow::segmentCount() const {
  const SegmentationResult* r = controller_->shown();
  return r ? static_cast<int>(r->segmentation.objectCount()) : -1;
}

// --- display -----------------------------------------------------------------------------------

void MainWindow::setDisplayMode(DisplayMode mode) {
  mode_ = mode;
  if (mode_combo_->currentIndex() != static_cast<int>(mode)) {
    const QSignalBlocker block(mode_combo_);
    mode_combo_->setCurrentIndex(static_cast<int>(mode));
  }
  applyDisplayMode();
}

void MainWindow::applyDisplayMode() {
  if (!currentScan()) {
    view_->setOverlayText(stream_notice_);
    return;
  }
  const bool segment_mode = mode_ == DisplayMode::Segments || mode_ == DisplayMode::Diagnostics;
  const SegmentationResult* shown = controller_->shown();
  const ScanPtr seg_scan = shown ? shown->scan : nullptr;
  // Frames of one sensor grid share their pixel indices, so the newest frame is shown at the
  // sensor rate, coloured by the newest finished result; other clouds wait for their own result.
  const bool fits = shown && seg_scan->organized() && currentScan()->organized() &&
                    seg_scan->size() == currentScan()->size();
  const ScanPtr want = segment_mode && shown && !fits ? seg_scan : currentScan();
  if (want != view_scan_) {
    const bool playing = source_->source() && source_->source()->running();
    view_->setScan(*want, false, playing ? stream_display_points_ : 0);
    view_scan_ = want;
    view_seq_ = controller_->sequenceOf(want);
  }
  const bool have_result = shown && (seg_scan == view_scan_ || (fits && view_scan_ == currentScan()));
  // Colours are recomputed and uploaded only when the points, the result or the colouring
  // changed, not for every call (a stream frame's status update, a notice).
  const ColourKey key{view_->scanSerial(), shown, controller_->lastDeliveredId(), mode_, have_result, gt_objects_.empty()};
  const bool recolour = !(key == colour_key_);
  colour_key_ = key;
  std::vector<std::vector<QVector3D>> rings;
  QString overlay;
  switch (mode_) {
    case DisplayMode::Rgb:
      if (recolour) view_->showRgb();
      break;
    case DisplayMode::Segments:
      // Until the first result arrives the scan is shown in RGB.
      if (!recolour) break;
      if (have_result && display_labels_.size() == view_scan_->size())
        view_->showLabels(display_labels_);
      else
        view_->showRgb();
      break;
    case DisplayMode::GroundTruth:
      if (!gt_objects_.empty()) {
        if (recolour) view_->showLabels(gt_objects_);
      } else {
        if (recolour) view_->showRgb();
        overlay = tr("This scan has no ground-truth labels: showing RGB");
      }
      break;
    case DisplayMode::Diagnostics: {
      if (!have_result) {
        if (recolour) view_->showRgb();
        break;
      }
      // Every segment, support and background included, under the algorithm's planes and hulls.
      if (recolour)
        view_->showLabels(shown->segmentation.segment_labels.size() == view_scan_->size() ? shown->segmentation.segment_labels
                                                                                   : display_labels_);
      const Diagnostics& d = shown->segmentation.diagnostics;
      for (const PlaneDiagnostic& p : d.planes)
        for (const auto& ring : p.hull_rings) {
          std::vector<QVector3D> r;
          for (const auto& q : ring) r.emplace_back(q.x(), q.y(), q.z());
          rings.push_back(std::move(r));
        }
      QStringList lines;
      lines << tr("%1: %2 planes, %3 segments")
                   .arg(panel_->algorithm())
                   .arg(d.planes.size())
                   .arg(shown->segmentation.segments.size());
      for (const PlaneDiagnostic& p : d.planes)
        lines << tr("plane: %1 inliers, height %2 m").arg(p.inliers).arg(p.height, 0, 'f', 3);
      for (const auto& n : d.notes) lines << QString::fromStdString(n);
      if (d.planes.empty() && d.notes.empty()) lines << tr("(this algorithm reports no diagnostics)");
      overlay = lines.join('\n');
      break;
    }
  }
  view_->setPolylines(rings, QColor(255, 230, 40));
  if (!stream_notice_.isEmpty()) overlay = overlay.isEmpty() ? stream_notice_ : stream_notice_ + "\n" + overlay;
  view_->setOverlayText(overlay);
  updateTextLabels();
}

void MainWindow::setRecognitionSummary(const QString& text) {
  recognition_summary_ = text;
  updateStatus();
}

void MainWindow::setTextLabels(const QList<QPair<QVector3D, QString>>& labels) {
  external_labels_.clear();
  for (const auto& [pos, text] : labels) external_labels_.push_back({pos, text});
  updateTextLabels();
}

void MainWindow::updateTextLabels() {
  std::vector<PickLabel> picks;
  const auto& entries = annotation_->entries();
  for (std::size_t i = 0; i < entries.size(); ++i)
    if (entries[i].position) picks.push_back({*entries[i].position, entries[i].name, static_cast<int>(i + 1)});
  view_->setTextLabels(mergeLabels(picks, external_labels_));
}

void MainWindow::pivotOnObjects() {
  // At the objects' depth on the view axis, not at their centroid: the picture does not jump.
  const SegmentationResult* shown = controller_->shown();
  if (!shown) return;
  if (const auto box = objectBounds(*shown->scan->cloud, shown->segmentation.labels)) view_->pivotAtDepthOf(box->centroid);
}

bool MainWindow::pickPoint(int scan_index) {
  const SegmentationResult* shown = controller_->shown();
  const ScanPtr seg_scan = shown ? shown->scan : nullptr;
  if (!shown || !view_scan_ || view_scan_->size() != seg_scan->size()) return false;
  if (scan_index < 0 || static_cast<std::size_t>(scan_index) >= shown->segmentation.labels.size()) return false;
  const std::uint32_t label = shown->segmentation.labels[static_cast<std::size_t>(scan_index)];
  if (label == 0) {
    statusBar()->showMessage(tr("That point belongs to no object segment"), 4000);
    return false;
  }
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  const Cloud& cloud = *seg_scan->cloud;
  for (std::size_t i = 0; i < shown->segmentation.labels.size(); ++i)
    if (shown->segmentation.labels[i] == label && std::isfinite(cloud[i].z)) {
      sum += Eigen::Vector3d(cloud[i].x, cloud[i].y, cloud[i].z);
      ++n;
    }
  if (n == 0) return false;
  const Eigen::Vector3d c = sum / n;
  const QVector3D centroid(static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z()));
  if (!annotation_->picking()) {
    statusBar()->showMessage(tr("Segment %1: %2 points (switch on picking in the annotation panel to name it)")
                                 .arg(label).arg(n), 4000);
    return false;
  }
  return annotation_->segmentPicked(centroid);
}

bool MainWindow::saveAnnotation() {
  if (scene_folder_.isEmpty()) {
    const QString what = scene_.path.empty() ? tr("nothing is open") : QString::fromStdString(scene_.path);
    reportError(tr("Save annotation"),
                tr("%1: the annotation is saved into a scene folder's scene.json; open the scene folder "
                   "(not a single scan or a scene description) to annotate it").arg(what));
    return false;
  }
  Scene s = scene_;
  s.annotation.clear();
  for (const QString& n : annotation_->annotation()) s.annotation.push_back(n.toStdString());
  try {
    saveSceneJson(s, scene_folder_.toStdString());
  } catch (const std::exception& e) {
    reportError(tr("Save annotation"), QString::fromUtf8(e.what()));
    return false;
  }
  scene_.annotation = s.annotation;
  annotation_->markSaved();
  statusBar()->showMessage(tr("Annotation saved to %1").arg(QDir(scene_folder_).filePath("scene.json")), 5000);
  return true;
}

void MainWindow::saveParameterSetDialog() {
  bool ok = false;
  const QString name = QInputDialog::getText(this, tr("Save parameter set"), tr("Name of the new set:"),
                                             QLineEdit::Normal, QString::fromStdString(panel_->parameters().name()), &ok);
  if (ok) set_picker_->saveAs(name, panel_->parameters());
}

void MainWindow::updateGroundTruthAvailability() {
  if (auto* model = qobject_cast<QStandardItemModel*>(mode_combo_->model())) {
    if (QStandardItem* item = model->item(static_cast<int>(DisplayMode::GroundTruth))) {
      item->setEnabled(!gt_objects_.empty());
      item->setToolTip(gt_objects_.empty() ? tr("This scan has no ground-truth labels") : QString());
    }
  }
}

void MainWindow::updateStatus() {
  const SegmentationResult* shown = controller_->shown();
  if (!currentScan()) {
    points_label_->setText(tr("No scan"));
    segments_label_->clear();
    time_label_->clear();
    result_label_->setText(tr("No scan open"));
    return;
  }
  // Counted once per scan, not on every status update of a playing stream.
  const ScanPtr& scan = currentScan();
  if (status_valid_scan_.lock() != scan) {
    status_valid_scan_ = scan;
    status_valid_count_ = scan->validCount();
  }
  QString pts = tr("Points: %1 (valid %2)").arg(scan->size()).arg(status_valid_count_);
  if (scan->organized()) pts += QString(", %1×%2").arg(scan->cloud->width).arg(scan->cloud->height);
  points_label_->setText(pts);
  if (!shown) {
    segments_label_->setText(tr("Segments: –"));
    time_label_->setText(tr("Segmentation: –"));
    result_label_->setText(tr("Waiting for the first result…"));
    return;
  }
  segments_label_->setText(
      tr("Segments: %1 objects (%2 total)").arg(shown->segmentation.objectCount()).arg(shown->segmentation.segments.size()));
  time_label_->setText(tr("Segmentation: %1 ms").arg(shown->ms, 0, 'f', 0));
  QString html = tr("<b>%1 objects</b> (%2 segments) in %3 ms")
                     .arg(shown->segmentation.objectCount())
                     .arg(shown->segmentation.segments.size())
                     .arg(shown->ms, 0, 'f', 0);
  // Compact: a few lines, so the parameter rows above keep the height.
  if (!shown->segmentation.timings.empty()) {
    QStringList stages;
    for (const StageTiming& t : shown->segmentation.timings)
      stages << QString("%1 %2").arg(QString::fromStdString(t.stage).toHtmlEscaped()).arg(t.ms, 0, 'f', 0);
    html += "<br><small>" + tr("Stages (ms): %1").arg(stages.join(", ")) + "</small>";
  }
  html += "<br>";
  if (shown->metrics)
    html += tr("Ground truth: overlap F <b>%1</b>, %75 <b>%2</b> (%3 of %4 objects)")
                .arg(shown->metrics->overlap_f, 0, 'f', 3)
                .arg(shown->metrics->percent75, 0, 'f', 3)
                .arg(shown->metrics->detected75, 0, 'f', 0)
                .arg(shown->metrics->gt_objects, 0, 'f', 0);
  else
    html += tr("No ground truth for this scan.");
  if (!recognition_summary_.isEmpty()) html += "<br>" + recognition_summary_.toHtmlEscaped();
  result_label_->setText(html);
}

void MainWindow::reportError(const QString& title, const QString& message) {
  last_error_ = message;
  std::cerr << "rasor: " << message.toStdString() << std::endl;
  statusBar()->showMessage(message, 10000);
  emit errorReported(message);
  if (dialogs_) QMessageBox::critical(this, title, message);
}

}  // namespace rasor
