#include "core/sensors/recorder.h"

#include <cstdio>
#include <exception>
#include <filesystem>

#include "core/common/error.h"

namespace fs = std::filesystem;

namespace rasor {

SceneRecorder::SceneRecorder(const std::string& folder, std::string name, std::size_t max_queue)
    : folder_(folder), max_queue_(std::max<std::size_t>(1, max_queue)) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec || !fs::is_directory(folder)) throw IoError(folder, "", "cannot create the recording folder: " + ec.message());
  if (fs::exists(fs::path(folder) / "scene.json"))
    throw IoError((fs::path(folder) / "scene.json").string(), "", "already exists; record into a new folder");
  scene_.path = folder;
  scene_.name = name.empty() ? fs::path(folder).filename().string() : std::move(name);
  scene_.group = "recorded";
  thread_ = std::thread([this] { run(); });
}

SceneRecorder::~SceneRecorder() {
  try {
    finish();
  } catch (const std::exception&) {
    // Destructors must not throw; error() keeps the reason for callers that care.
  }
}

bool SceneRecorder::add(std::shared_ptr<const Scan> scan) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (finished_ || !scan || queue_.size() >= max_queue_) {
      ++dropped_;
      return false;
    }
    queue_.push_back(std::move(scan));
  }
  cv_.notify_one();
  return true;
}

void SceneRecorder::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    cv_.wait(lock, [this] { return quit_ || !queue_.empty(); });
    if (queue_.empty() && quit_) return;
    auto scan = std::move(queue_.front());
    queue_.pop_front();
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06zu.pcd", next_++);
    lock.unlock();
    std::string error;
    try {
      std::vector<LabelField> fields;
      if (scan->hasGroundTruth()) fields.push_back({"label", &scan->gt_labels});
      saveLabelledPcd((fs::path(folder_) / name).string(), *scan->cloud, fields);
    } catch (const std::exception& e) {
      error = e.what();
    }
    lock.lock();
    if (error.empty()) {
      scene_.scan_files.push_back(name);
      ++written_;
    } else if (error_.empty()) {
      error_ = error;
    }
  }
}

Scene SceneRecorder::finish() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (finished_) {
      if (!error_.empty()) throw IoError("", "", error_);  // the message names the file already
      return scene_;
    }
    finished_ = true;
    quit_ = true;
  }
  cv_.notify_one();
  if (thread_.joinable()) thread_.join();
  std::lock_guard<std::mutex> lock(mutex_);
  if (!scene_.scan_files.empty()) saveSceneJson(scene_, folder_);
  if (!error_.empty()) throw IoError("", "", error_);  // the message names the file already
  return scene_;
}

std::size_t SceneRecorder::written() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return written_;
}

std::size_t SceneRecorder::dropped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

std::string SceneRecorder::error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

}  // namespace rasor
