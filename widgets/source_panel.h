#pragma once
/// Stream controls: open a scene / scan / folder for replay, pick and start a live OpenNI2
/// device, record, play / pause / step / loop, a frame slider, the replay rate, and the achieved
/// receive / processing rates. Drives a SourceController; shows no frames itself.
#include <QString>
#include <QStringList>
#include <QWidget>

#include <functional>
#include <vector>

#include "core/sensors/openni2_source.h"

class QCheckBox;
class QFileSystemWatcher;
class QTimer;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QPushButton;
class QSlider;
class QToolButton;

namespace rasor {

class SourceController;

class SourcePanel : public QWidget {
  Q_OBJECT

 public:
  SourcePanel(SourceController* controller, QWidget* parent = nullptr);

  /// Re-reads the replay source (frame count, rate, loop) after the controller's source changed.
  void sourceChanged();
  /// Shows the frame that is now on screen (moves the slider without seeking).
  void showFrame(int index, int count);
  /// Updates the rate line: frames received, segmented and drawn per second, frames dropped.
  void showRates(double received_hz, double processed_hz, double shown_hz, int dropped);
  /// Sets the "Segment frames" box without emitting segmentStreamToggled.
  void setSegmentStream(bool on);
  /// Refills the device list from OpenNI2 (blocks briefly while the runtime enumerates USB).
  void refreshDevices();

  /// True when the list holds at least one device (Start live is enabled only then).
  bool hasDevice() const;
  /// Replaces the OpenNI2 enumeration (tests; nullptr restores it).
  void setDeviceLister(std::function<std::vector<SensorDeviceInfo>()> lister) { device_lister_ = std::move(lister); }
  /// Directories whose changes mean a USB device came or went (default: /dev/bus/usb and its bus
  /// folders); a change refreshes the device list shortly after. Tests pass their own folder.
  void setDeviceWatchPaths(const QStringList& dirs);
  QStringList deviceWatchPaths() const;
  /// Replaces the folder dialog of Record (tests; returns "" to cancel; nullptr restores it).
  void setRecordFolderChooser(std::function<QString()> chooser) { record_folder_chooser_ = std::move(chooser); }

  /// Device URIs in the list ("" entries mean no device).
  QComboBox* deviceCombo() const { return device_combo_; }
  QSlider* frameSlider() const { return slider_; }

 signals:
  void openRequested();
  void openFolderRequested();
  /// The user asked for the live device with this URI ("" = first device).
  void liveRequested(const QString& uri);
  void liveStopRequested();
  /// The user toggled recording; `folder` is empty when stopping.
  void recordRequested(const QString& folder);
  /// The user switched the segmentation of streamed frames on or off (off = display only).
  void segmentStreamToggled(bool on);

 protected:
  void showEvent(QShowEvent* e) override;

 private:
  void updateButtons();
  std::function<std::vector<SensorDeviceInfo>()> device_lister_;
  std::function<QString()> record_folder_chooser_;

  SourceController* controller_;
  QPushButton* open_ = nullptr;
  QPushButton* open_folder_ = nullptr;
  QComboBox* device_combo_ = nullptr;
  QToolButton* refresh_ = nullptr;
  QPushButton* live_ = nullptr;
  QPushButton* record_ = nullptr;
  QPushButton* play_ = nullptr;
  QPushButton* step_ = nullptr;
  QCheckBox* loop_ = nullptr;
  QSlider* slider_ = nullptr;
  QLabel* frame_label_ = nullptr;
  QDoubleSpinBox* rate_ = nullptr;
  QLabel* rates_label_ = nullptr;
  QCheckBox* segment_ = nullptr;
  bool updating_ = false;
  QFileSystemWatcher* usb_watcher_ = nullptr;
  QTimer* hotplug_timer_ = nullptr;
};

}  // namespace rasor
