#pragma once
/// Live RGB-D frames from an OpenNI2 device (Kinect v1, Xtion) through PCL's OpenNI2Grabber.
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/sensors/frame_source.h"

namespace pcl {
class Grabber;
}

namespace rasor {

/// A connected OpenNI2 device.
struct SensorDeviceInfo {
  std::string uri;     ///< what OpenNI2Source takes to open this device
  std::string name;    ///< product name
  std::string vendor;
};

class OpenNI2Source : public FrameSource {
 public:
  /// @param device a device URI from listDevices(), "#N" for the N-th device (from 1), or "" for
  ///        the first one
  /// @param lost_timeout_s silence (s) after which a running device is reported lost
  explicit OpenNI2Source(std::string device = "", double lost_timeout_s = 2.0);
  ~OpenNI2Source() override;

  /// Connected devices; empty when there is none or the OpenNI2 runtime is unusable (never throws).
  static std::vector<SensorDeviceInfo> listDevices();

  std::string description() const override;
  /// Opens the device and starts the depth + colour streams (registered, synchronised). Throws
  /// SensorError naming the device when none is connected or it cannot be opened.
  void start() override;
  void stop() override;
  bool running() const override { return running_; }
  /// Frames delivered since start().
  std::size_t framesDelivered() const { return delivered_; }

 private:
  void watch();

  std::string device_;
  double lost_timeout_s_;
  std::unique_ptr<pcl::Grabber> grabber_;
  std::atomic<bool> running_{false};
  std::atomic<std::size_t> delivered_{0};
  std::thread watchdog_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool quit_ = false;
  StallDetector stall_;
  double t0_ = 0;
};

}  // namespace rasor
