#include "core/sensors/openni2_source.h"

#include <pcl/io/openni2/openni2_device_manager.h>
#include <pcl/io/openni2_grabber.h>

#include <chrono>
#include <cstdio>
#include <exception>

#include "core/common/error.h"

namespace rasor {

namespace {

double nowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string deviceLabel(const std::string& device) { return device.empty() ? "first OpenNI2 device" : device; }

}  // namespace

OpenNI2Source::OpenNI2Source(std::string device, double lost_timeout_s)
    : device_(std::move(device)), lost_timeout_s_(lost_timeout_s), stall_(lost_timeout_s) {}

OpenNI2Source::~OpenNI2Source() { stop(); }

std::vector<SensorDeviceInfo> OpenNI2Source::listDevices() {
  std::vector<SensorDeviceInfo> out;
  try {
    auto manager = pcl::io::openni2::OpenNI2DeviceManager::getInstance();
    auto infos = manager->getConnectedDeviceInfos();
    if (infos)
      for (const auto& i : *infos) out.push_back({i.uri_, i.name_, i.vendor_});
  } catch (const std::exception&) {
    // No runtime, no drivers or no permissions all mean the same to a user: no device to pick.
  }
  return out;
}

std::string OpenNI2Source::description() const { return "OpenNI2 " + deviceLabel(device_); }

void OpenNI2Source::start() {
  if (running_) return;
  const std::string source = "OpenNI2 " + deviceLabel(device_);
  if (listDevices().empty())
    throw SensorError(source, "", "no OpenNI2 device connected (check the USB cable, power and device permissions)");
  try {
    auto grabber = std::make_unique<pcl::io::OpenNI2Grabber>(device_);
    std::function<void(const pcl::PointCloud<pcl::PointXYZRGBA>::ConstPtr&)> cb =
        [this](const pcl::PointCloud<pcl::PointXYZRGBA>::ConstPtr& cloud) {
          auto scan = std::make_shared<Scan>();
          *scan->cloud = *cloud;
          scan->source = description();
          Frame f;
          f.index = delivered_++;
          f.time_s = nowSeconds() - t0_;
          f.scan = std::move(scan);
          {
            std::lock_guard<std::mutex> lock(mutex_);
            stall_.frame(nowSeconds());
          }
          deliver(f);
        };
    grabber->registerCallback(cb);
    t0_ = nowSeconds();
    delivered_ = 0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stall_.reset(t0_);
      quit_ = false;
    }
    grabber->start();
    grabber_ = std::move(grabber);
  } catch (const std::exception& e) {
    grabber_.reset();
    throw SensorError(source, "", std::string("cannot start the device: ") + e.what());
  }
  running_ = true;
  watchdog_ = std::thread([this] { watch(); });
  report(SourceEvent::Playing, description());
}

void OpenNI2Source::watch() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!quit_) {
    cv_.wait_for(lock, std::chrono::milliseconds(200));
    if (quit_) break;
    const bool grabbing = grabber_ && grabber_->isRunning();
    if (stall_.stalled(nowSeconds()) || !grabbing) {
      lock.unlock();
      char msg[160];
      std::snprintf(msg, sizeof msg, ": no frame for %.1f s; the device may have been unplugged. The last frame stays shown.",
                    lost_timeout_s_);
      report(SourceEvent::DeviceLost, description() + msg);
      lock.lock();
      if (!grabbing) break;
    }
  }
}

void OpenNI2Source::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
  }
  cv_.notify_all();
  if (watchdog_.joinable()) watchdog_.join();
  if (grabber_) {
    try {
      grabber_->stop();
    } catch (const std::exception&) {
      // A device that vanished cannot be stopped cleanly; dropping the grabber releases it.
    }
    grabber_.reset();
  }
  if (running_.exchange(false)) report(SourceEvent::Paused, description());
}

}  // namespace rasor
