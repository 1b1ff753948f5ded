#include "widgets/source_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QDir>
#include <QFileDialog>
#include <QFileSystemWatcher>
#include <QTimer>
#include <QFormLayout>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSlider>
#include <QStyle>
#include <QToolButton>
#include <QVBoxLayout>

#include "core/sensors/openni2_source.h"
#include "core/sensors/replay_source.h"
#include "widgets/source_controller.h"

namespace rasor {

SourcePanel::SourcePanel(SourceController* controller, QWidget* parent) : QWidget(parent), controller_(controller) {
  auto* v = new QVBoxLayout(this);
  v->setContentsMargins(6, 4, 6, 4);
  v->setSpacing(4);

  auto* open_row = new QHBoxLayout;
  open_ = new QPushButton(tr("Open scan or scene…"), this);
  open_->setObjectName("sourceOpenButton");
  open_folder_ = new QPushButton(tr("Open folder…"), this);
  open_folder_->setObjectName("sourceOpenFolderButton");
  open_row->addWidget(open_);
  open_row->addWidget(open_folder_);
  v->addLayout(open_row);

  auto* live_row = new QHBoxLayout;
  device_combo_ = new QComboBox(this);
  device_combo_->setObjectName("deviceCombo");
  device_combo_->setToolTip(tr("OpenNI2 devices (Kinect v1, Xtion)"));
  device_combo_->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
  device_combo_->addItem(tr("No OpenNI2 device found"), QString());
  refresh_ = new QToolButton(this);
  refresh_->setObjectName("refreshDevicesButton");
  refresh_->setText(tr("↻"));
  refresh_->setToolTip(tr("Look for connected OpenNI2 devices"));
  live_ = new QPushButton(tr("Start live"), this);
  live_->setObjectName("liveButton");
  record_ = new QPushButton(tr("Record…"), this);
  record_->setObjectName("recordButton");
  record_->setCheckable(true);
  record_->setToolTip(tr("Record the incoming frames into a new scene folder (one PCD per frame)"));
  live_row->addWidget(device_combo_, 1);
  live_row->addWidget(refresh_);
  live_row->addWidget(live_);
  live_row->addWidget(record_);
  v->addLayout(live_row);

  auto* play_row = new QHBoxLayout;
  play_ = new QPushButton(this);
  play_->setObjectName("playButton");
  play_->setCheckable(true);
  play_->setText(tr("Play"));
  step_ = new QPushButton(tr("Step"), this);
  step_->setObjectName("stepButton");
  step_->setToolTip(tr("Pause and show the next frame"));
  loop_ = new QCheckBox(tr("Loop"), this);
  loop_->setObjectName("loopCheck");
  rate_ = new QDoubleSpinBox(this);
  rate_->setObjectName("rateSpin");
  rate_->setRange(0.1, 120);
  rate_->setDecimals(1);
  rate_->setValue(30);
  rate_->setSuffix(" Hz");
  rate_->setToolTip(tr("Replay rate in frames per second"));
  // One row for the transport and the frame slider: the dock stays short, the parameters tall.
  slider_ = new QSlider(Qt::Horizontal, this);
  slider_->setObjectName("frameSlider");
  slider_->setRange(0, 0);
  slider_->setMinimumWidth(60);
  frame_label_ = new QLabel(tr("–"), this);
  frame_label_->setObjectName("frameLabel");
  frame_label_->setMinimumWidth(frame_label_->fontMetrics().horizontalAdvance("live #00000"));
  play_row->addWidget(play_);
  play_row->addWidget(step_);
  play_row->addWidget(loop_);
  play_row->addWidget(slider_, 1);
  play_row->addWidget(frame_label_);
  play_row->addWidget(rate_);
  v->addLayout(play_row);

  // The rates share their row with the display-only switch: the dock gets no taller.
  auto* rates_row = new QHBoxLayout;
  rates_label_ = new QLabel(this);
  rates_label_->setObjectName("ratesLabel");
  segment_ = new QCheckBox(tr("Segment frames"), this);
  segment_->setObjectName("segmentStreamCheck");
  segment_->setChecked(true);
  segment_->setToolTip(tr("Segment every streamed frame; off: only show the frames (display only, at the sensor rate)"));
  rates_row->addWidget(rates_label_, 1);
  rates_row->addWidget(segment_);
  v->addLayout(rates_row);
  // The label holds its idle text from the start and keeps that width whatever the figures say:
  // a label that grew with its text widened the dock, and so shrank the 3-D view, whenever the
  // first rate tick (500 ms) came before a screenshot.
  showRates(0, 0, 0, 0);
  rates_label_->setMinimumWidth(rates_label_->sizeHint().width());
  rates_label_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  v->addStretch(1);

  connect(segment_, &QCheckBox::toggled, this, &SourcePanel::segmentStreamToggled);

  // Hot-plug: udev adds a node under /dev/bus/usb/BUS/ for every USB device. A change there
  // refreshes the list after a short delay (the node appears before the driver is ready, and
  // one plug-in changes several folders).
  usb_watcher_ = new QFileSystemWatcher(this);
  hotplug_timer_ = new QTimer(this);
  hotplug_timer_->setSingleShot(true);
  hotplug_timer_->setInterval(700);
  connect(usb_watcher_, &QFileSystemWatcher::directoryChanged, hotplug_timer_, qOverload<>(&QTimer::start));
  connect(hotplug_timer_, &QTimer::timeout, this, [this] {
    // A new bus folder (a hub or controller came up) is watched from now on.
    const QStringList roots = usb_watcher_->directories();
    for (const QString& root : roots)
      for (const QString& sub : QDir(root).entryList(QDir::Dirs | QDir::NoDotAndDotDot))
        if (!usb_watcher_->directories().contains(QDir(root).filePath(sub))) usb_watcher_->addPath(QDir(root).filePath(sub));
    // While a device streams the list stays as it is: its own loss is reported by the stream.
    if (!(controller_->source() && !controller_->replay() && controller_->source()->running())) refreshDevices();
  });
  setDeviceWatchPaths({QStringLiteral("/dev/bus/usb")});
  connect(open_, &QPushButton::clicked, this, &SourcePanel::openRequested);
  connect(open_folder_, &QPushButton::clicked, this, &SourcePanel::openFolderRequested);
  connect(refresh_, &QToolButton::clicked, this, &SourcePanel::refreshDevices);
  connect(live_, &QPushButton::clicked, this, [this] {
    if (controller_->source() && !controller_->replay() && controller_->source()->running())
      emit liveStopRequested();
    else
      emit liveRequested(device_combo_->currentData().toString());
    updateButtons();
  });
  connect(record_, &QPushButton::toggled, this, [this](bool on) {
    if (updating_) return;
    if (!on) {
      emit recordRequested(QString());
      return;
    }
    // A new folder is the normal case, so the dialog takes a name that does not exist yet.
    const QString dir = record_folder_chooser_ ? record_folder_chooser_()
                                               : QFileDialog::getSaveFileName(this, tr("Record into a new scene folder"),
                                                                              QString(), QString(), nullptr,
                                                                              QFileDialog::ShowDirsOnly |
                                                                                  QFileDialog::DontConfirmOverwrite);
    if (dir.isEmpty()) {
      const QSignalBlocker b(record_);
      record_->setChecked(false);
      return;
    }
    emit recordRequested(dir);
  });
  connect(play_, &QPushButton::toggled, this, [this](bool on) {
    if (updating_) return;
    if (ReplaySource* r = controller_->replay()) {
      if (on)
        r->play();
      else
        r->pause();
    }
    updateButtons();
  });
  connect(step_, &QPushButton::clicked, this, [this] {
    if (ReplaySource* r = controller_->replay()) r->step();
    updateButtons();
  });
  connect(loop_, &QCheckBox::toggled, this, [this](bool on) {
    if (ReplaySource* r = controller_->replay()) r->setLoop(on);
  });
  connect(rate_, qOverload<double>(&QDoubleSpinBox::valueChanged), this, [this](double hz) {
    if (ReplaySource* r = controller_->replay()) r->setRate(hz);
  });
  connect(slider_, &QSlider::valueChanged, this, [this](int i) {
    if (updating_) return;
    if (ReplaySource* r = controller_->replay()) r->seek(static_cast<std::size_t>(i));
  });
  connect(controller_, &SourceController::sourceEvent, this, [this](SourceEvent, const QString&) { updateButtons(); });
  sourceChanged();
}

void SourcePanel::refreshDevices() {
  const QString current = device_combo_->currentData().toString();
  device_combo_->clear();
  const auto devices = device_lister_ ? device_lister_() : OpenNI2Source::listDevices();
  if (devices.empty()) device_combo_->addItem(tr("No OpenNI2 device found"), QString());
  for (const auto& d : devices)
    device_combo_->addItem(QString::fromStdString(d.vendor + " " + d.name), QString::fromStdString(d.uri));
  const int i = device_combo_->findData(current);
  if (i >= 0) device_combo_->setCurrentIndex(i);
  updateButtons();
}

void SourcePanel::setDeviceWatchPaths(const QStringList& dirs) {
  if (!usb_watcher_->directories().isEmpty()) usb_watcher_->removePaths(usb_watcher_->directories());
  for (const QString& d : dirs) {
    if (!QDir(d).exists()) continue;
    usb_watcher_->addPath(d);
    for (const QString& sub : QDir(d).entryList(QDir::Dirs | QDir::NoDotAndDotDot)) usb_watcher_->addPath(QDir(d).filePath(sub));
  }
}

QStringList SourcePanel::deviceWatchPaths() const { return usb_watcher_->directories(); }

bool SourcePanel::hasDevice() const {
  for (int i = 0; i < device_combo_->count(); ++i)
    if (!device_combo_->itemData(i).toString().isEmpty()) return true;
  return false;
}

void SourcePanel::showEvent(QShowEvent* e) {
  QWidget::showEvent(e);
  // The dock opened (or its tab was raised): a device plugged in meanwhile shows up.
  refreshDevices();
}

void SourcePanel::sourceChanged() {
  updating_ = true;
  ReplaySource* r = controller_->replay();
  const int n = r ? static_cast<int>(r->frameCount()) : 0;
  slider_->setRange(0, std::max(0, n - 1));
  slider_->setValue(0);
  if (r) {
    r->setRate(rate_->value());
    r->setLoop(loop_->isChecked());
  }
  frame_label_->setText(n > 0 ? QString("1 / %1").arg(n) : tr("–"));
  updating_ = false;
  updateButtons();
}

void SourcePanel::showFrame(int index, int count) {
  updating_ = true;
  if (count > 0) {
    if (slider_->maximum() != count - 1) slider_->setRange(0, count - 1);
    if (!slider_->isSliderDown()) slider_->setValue(index);
    frame_label_->setText(QString("%1 / %2").arg(index + 1).arg(count));
  } else {
    frame_label_->setText(tr("live #%1").arg(index + 1));
  }
  updating_ = false;
}

void SourcePanel::setSegmentStream(bool on) {
  const QSignalBlocker b(segment_);
  segment_->setChecked(on);
}

void SourcePanel::showRates(double received_hz, double processed_hz, double shown_hz, int dropped) {
  rates_label_->setText(tr("Frames: %1 Hz in, %2 segmented, %3 shown, %4 dropped")
                            .arg(received_hz, 0, 'f', 1)
                            .arg(processed_hz, 0, 'f', 1)
                            .arg(shown_hz, 0, 'f', 1)
                            .arg(dropped));
}

void SourcePanel::updateButtons() {
  ReplaySource* r = controller_->replay();
  const bool live = controller_->source() && !r;
  const bool live_running = live && controller_->source()->running();
  updating_ = true;
  play_->setEnabled(r != nullptr);
  step_->setEnabled(r != nullptr);
  loop_->setEnabled(r != nullptr);
  rate_->setEnabled(r != nullptr);
  slider_->setEnabled(r != nullptr && r->frameCount() > 1);
  const bool playing = r && r->running();
  play_->setChecked(playing);
  play_->setText(playing ? tr("Pause") : tr("Play"));
  live_->setText(live_running ? tr("Stop live") : tr("Start live"));
  live_->setEnabled(live_running || hasDevice());
  live_->setToolTip(live_->isEnabled() ? tr("Stream from the chosen OpenNI2 device")
                                       : tr("No OpenNI2 device connected: plug one in, then press ↻"));
  record_->setChecked(controller_->recording());
  record_->setText(controller_->recording() ? tr("Stop recording") : tr("Record…"));
  updating_ = false;
}

}  // namespace rasor
