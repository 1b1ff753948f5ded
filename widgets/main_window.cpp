#include "widgets/main_window.h"

#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGuiApplication>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QPushButton>
#include <QScrollArea>
#include <QStandardItemModel>
#include <QStatusBar>
#include <QVBoxLayout>

#include <exception>
#include <iostream>

#include "core/segmentation/segmenter.h"
#include "widgets/cloud_view.h"
#include "widgets/parameter_panel.h"

namespace rasor {

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  registerMetaTypes();
  worker_ = new SegmentationWorker(this);
  buildUi();
  connect(worker_, &SegmentationWorker::finished, this, &MainWindow::onFinished);
  connect(worker_, &SegmentationWorker::failed, this, &MainWindow::onFailed);
  connect(worker_, &SegmentationWorker::started, this, [this] { busy_label_->setText(tr("Segmenting…")); });

  const auto names = SegmenterRegistry::instance().names();
  if (!names.empty()) setAlgorithm(QString::fromStdString(names.front()));
  updateStatus();
}

MainWindow::~MainWindow() {
  // Results arriving during teardown must not touch half-destroyed widgets.
  disconnect(worker_, nullptr, this, nullptr);
  worker_->cancelAll();
}

void MainWindow::buildUi() {
  setWindowTitle("RASOR");
  resize(1280, 800);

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

  // --- controls dock ---
  auto* dock = new QDockWidget(tr("Segmentation"), this);
  dock->setObjectName("controlsDock");
  dock->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable);
  auto* controls = new QWidget(dock);
  auto* v = new QVBoxLayout(controls);
  auto* top = new QFormLayout;
  algorithm_combo_ = new QComboBox(controls);
  algorithm_combo_->setObjectName("algorithmCombo");
  for (const auto& n : SegmenterRegistry::instance().names()) {
    const Segmenter& s = SegmenterRegistry::instance().get(n);
    algorithm_combo_->addItem(QString::fromStdString(n));
    algorithm_combo_->setItemData(algorithm_combo_->count() - 1, QString::fromStdString(s.description()),
                                  Qt::ToolTipRole);
  }
  top->addRow(tr("Algorithm"), algorithm_combo_);
  mode_combo_ = new QComboBox(controls);
  mode_combo_->setObjectName("displayModeCombo");
  mode_combo_->addItems({tr("RGB"), tr("Segments"), tr("Ground truth")});
  mode_combo_->setCurrentIndex(static_cast<int>(mode_));
  top->addRow(tr("Colour by"), mode_combo_);
  point_size_ = new QDoubleSpinBox(controls);
  point_size_->setObjectName("pointSizeSpin");
  point_size_->setRange(1, 20);
  point_size_->setDecimals(0);
  point_size_->setSuffix(" px");
  point_size_->setValue(view_->pointSize());
  top->addRow(tr("Point size"), point_size_);
  v->addLayout(top);

  panel_ = new ParameterPanel;
  panel_->setObjectName("parameterPanel");
  auto* scroll = new QScrollArea(controls);
  scroll->setObjectName("parameterScroll");
  scroll->setWidgetResizable(true);
  scroll->setFrameShape(QFrame::NoFrame);
  scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  scroll->setWidget(panel_);
  v->addWidget(scroll, 1);
  auto* reset_params = new QPushButton(tr("Reset to defaults"), controls);
  reset_params->setObjectName("resetParametersButton");
  v->addWidget(reset_params);
  dock->setWidget(controls);
  dock->setMinimumWidth(400);
  addDockWidget(Qt::RightDockWidgetArea, dock);

  connect(algorithm_combo_, &QComboBox::currentTextChanged, this, [this](const QString& n) { setAlgorithm(n); });
  connect(mode_combo_, qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this](int i) { setDisplayMode(static_cast<DisplayMode>(i)); });
  connect(point_size_, qOverload<double>(&QDoubleSpinBox::valueChanged), view_, &CloudView::setPointSize);
  connect(panel_, &ParameterPanel::parametersChanged, this, &MainWindow::onParametersChanged);
  connect(reset_params, &QPushButton::clicked, panel_, &ParameterPanel::resetToDefaults);

  // --- menus ---
  QMenu* file = menuBar()->addMenu(tr("&File"));
  open_action_ = file->addAction(tr("&Open…"), this, &MainWindow::openDialog);
  open_action_->setObjectName("actionOpen");
  open_action_->setShortcut(QKeySequence::Open);
  open_action_->setStatusTip(tr("Open a PCD or PLY scan, a scene.json or a scene description"));
  QAction* open_folder = file->addAction(tr("Open &Folder…"), this, &MainWindow::openFolderDialog);
  open_folder->setObjectName("actionOpenFolder");
  open_folder->setStatusTip(tr("Open a scene folder (scene.json or a folder of PCD files)"));
  file->addSeparator();
  QAction* save_view = file->addAction(tr("Save &View as PNG…"), this, &MainWindow::saveViewDialog);
  save_view->setObjectName("actionSaveView");
  file->addSeparator();
  QAction* quit = file->addAction(tr("&Quit"), this, &QWidget::close);
  quit->setObjectName("actionQuit");
  quit->setShortcut(QKeySequence::Quit);

  QMenu* view = menuBar()->addMenu(tr("&View"));
  QAction* reset_view = view->addAction(tr("&Reset View"), view_, &CloudView::resetCamera);
  reset_view->setObjectName("actionResetView");
  reset_view->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_R));

  // --- status bar ---
  points_label_ = new QLabel(this);
  points_label_->setObjectName("pointsLabel");
  segments_label_ = new QLabel(this);
  segments_label_->setObjectName("segmentsLabel");
  time_label_ = new QLabel(this);
  time_label_->setObjectName("timeLabel");
  busy_label_ = new QLabel(this);
  busy_label_->setObjectName("busyLabel");
  statusBar()->addPermanentWidget(busy_label_);
  statusBar()->addPermanentWidget(points_label_);
  statusBar()->addPermanentWidget(segments_label_);
  statusBar()->addPermanentWidget(time_label_);
}

// --- opening -----------------------------------------------------------------------------------

void MainWindow::openDialog() {
  const QString path = QFileDialog::getOpenFileName(
      this, tr("Open scan or scene"), last_dir_,
      tr("Scans and scenes (*.pcd *.ply *.json);;Point clouds (*.pcd *.ply);;Scenes (*.json);;All files (*)"));
  if (!path.isEmpty()) openPath(path);
}

void MainWindow::openFolderDialog() {
  const QString path = QFileDialog::getExistingDirectory(this, tr("Open scene folder"), last_dir_);
  if (!path.isEmpty()) openPath(path);
}

void MainWindow::saveViewDialog() {
  const QString path = QFileDialog::getSaveFileName(this, tr("Save view"), last_dir_, tr("PNG images (*.png)"));
  if (path.isEmpty()) return;
  if (!view_->saveImage(path)) reportError(tr("Save view"), tr("%1: cannot write the image").arg(path));
}

bool MainWindow::openPath(const QString& path) {
  QApplication::setOverrideCursor(Qt::WaitCursor);
  Scene scene;
  Scan scan;
  QString error;
  try {
    scene = openScene(path.toStdString());
    if (scene.scanCount() == 0) throw FormatError(path.toStdString(), "scans", "the scene contains no scans");
    scan = scene.scan(0);
  } catch (const std::exception& e) {
    error = QString::fromUtf8(e.what());
  }
  QApplication::restoreOverrideCursor();
  if (!error.isEmpty()) {
    // rasor::Error messages name the file already; other exceptions may not.
    if (!error.contains(path) && !error.contains(QFileInfo(path).fileName())) error = path + ": " + error;
    reportError(tr("Cannot open"), error);
    return false;
  }
  last_dir_ = QFileInfo(path).absolutePath();
  scene_ = std::move(scene);
  QString title = QString::fromStdString(scene_.name);
  if (title.isEmpty()) title = QFileInfo(path).fileName();
  setScan(std::move(scan), title);
  return true;
}

void MainWindow::setScan(Scan scan, const QString& title) {
  auto shared = std::make_shared<Scan>(std::move(scan));
  gt_objects_ = shared->hasGroundTruth() ? shared->groundTruthObjects() : std::vector<std::uint32_t>();
  scan_ = std::move(shared);
  segmentation_.reset();
  last_ms_ = 0;
  setWindowTitle(title.isEmpty() ? QString("RASOR") : QString("RASOR – %1").arg(title));
  view_->setScan(*scan_, true);
  updateGroundTruthAvailability();
  applyDisplayMode();
  updateStatus();
  emit scanShown();
  resegment();
}

// --- segmentation ------------------------------------------------------------------------------

bool MainWindow::setAlgorithm(const QString& name) {
  const Segmenter* s = SegmenterRegistry::instance().find(name.toStdString());
  if (!s) return false;
  if (panel_->algorithm() != name) panel_->setSchema(name, s->schema());
  if (algorithm_combo_->currentText() != name) {
    const QSignalBlocker block(algorithm_combo_);
    algorithm_combo_->setCurrentText(name);
  }
  resegment();
  return true;
}

QString MainWindow::algorithm() const { return panel_->algorithm(); }

quint64 MainWindow::resegment() {
  if (!scan_ || panel_->algorithm().isEmpty()) return 0;
  busy_label_->setText(tr("Segmenting…"));
  return worker_->request(scan_, panel_->algorithm(), panel_->parameters());
}

void MainWindow::onParametersChanged(const ParameterSet&) { resegment(); }

void MainWindow::onFinished(quint64 id, const Segmentation& seg, double ms) {
  if (id != worker_->latestRequestId()) return;  // a newer request is on its way
  busy_label_->clear();
  if (!scan_ || seg.labels.size() != scan_->size()) return;
  segmentation_ = seg;
  last_ms_ = ms;
  applyDisplayMode();
  updateStatus();
  emit segmentationShown(id);
}

void MainWindow::onFailed(quint64 id, const QString& message) {
  if (id != worker_->latestRequestId()) return;
  busy_label_->clear();
  // Not a message box: a slider dragged through a bad region would raise one per position.
  last_error_ = message;
  std::cerr << "rasor: segmentation failed: " << message.toStdString() << std::endl;
  statusBar()->showMessage(tr("Segmentation failed: %1").arg(message), 10000);
  emit errorReported(message);
}

int MainWindow::segmentCount() const {
  return segmentation_ ? static_cast<int>(segmentation_->objectCount()) : -1;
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
  if (!scan_) return;
  switch (mode_) {
    case DisplayMode::Rgb:
      view_->showRgb();
      break;
    case DisplayMode::Segments:
      // Until the first result arrives the scan is shown in RGB.
      if (segmentation_)
        view_->showLabels(segmentation_->labels);
      else
        view_->showRgb();
      break;
    case DisplayMode::GroundTruth:
      if (!gt_objects_.empty())
        view_->showLabels(gt_objects_);
      else
        view_->showRgb();
      break;
  }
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
  if (!scan_) {
    points_label_->setText(tr("No scan"));
    segments_label_->clear();
    time_label_->clear();
    return;
  }
  QString pts = tr("Points: %1 (valid %2)").arg(scan_->size()).arg(scan_->validCount());
  if (scan_->organized()) pts += QString(", %1×%2").arg(scan_->cloud->width).arg(scan_->cloud->height);
  points_label_->setText(pts);
  if (segmentation_) {
    segments_label_->setText(tr("Segments: %1 objects (%2 total)")
                                 .arg(segmentation_->objectCount())
                                 .arg(segmentation_->segments.size()));
    time_label_->setText(tr("Segmentation: %1 ms").arg(last_ms_, 0, 'f', 0));
  } else {
    segments_label_->setText(tr("Segments: –"));
    time_label_->setText(tr("Segmentation: –"));
  }
}

void MainWindow::reportError(const QString& title, const QString& message) {
  last_error_ = message;
  std::cerr << "rasor: " << message.toStdString() << std::endl;
  statusBar()->showMessage(message, 10000);
  emit errorReported(message);
  if (dialogs_) QMessageBox::critical(this, title, message);
}

}  // namespace rasor
