#pragma once
/// Records a stream into a scene folder: one PCD per frame (frame_NNNNNN.pcd, binary compressed,
/// organization kept) plus scene.json listing them, like the thesis' dump tool. Files are written
/// on the recorder's own thread, each atomically (temporary file + rename), so neither the sensor
/// thread nor a GUI waits for the disk and a crash never leaves a half-written file.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "core/io/scene.h"

namespace rasor {

class SceneRecorder {
 public:
  /// Creates `folder` (and parents). Throws IoError when it cannot be created, or when it already
  /// holds a scene.json (a recording never overwrites a scene).
  /// @param max_queue frames waiting for the disk before new ones are dropped (and counted)
  explicit SceneRecorder(const std::string& folder, std::string name = "", std::size_t max_queue = 30);
  /// finish()es.
  ~SceneRecorder();

  /// Queues a frame for writing; returns false (and counts it as dropped) when the queue is full
  /// or the recorder finished. Thread-safe; never blocks on I/O.
  bool add(std::shared_ptr<const Scan> scan);
  /// Writes the queued frames and the final scene.json, then stops the writer thread. Returns the
  /// recorded scene. Throws IoError naming the file when a write failed (the first failure).
  Scene finish();

  const std::string& folder() const { return folder_; }
  std::size_t written() const;
  std::size_t dropped() const;
  /// First write error ("" when none).
  std::string error() const;

 private:
  void run();

  std::string folder_;
  Scene scene_;
  std::size_t max_queue_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::shared_ptr<const Scan>> queue_;
  std::thread thread_;
  bool quit_ = false;
  bool finished_ = false;
  std::size_t written_ = 0, dropped_ = 0, next_ = 0;
  std::string error_;
};

}  // namespace rasor
