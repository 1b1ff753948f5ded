#pragma once
/// Replays a recorded scene (a scene folder, a folder of PCD/PLY files in name order, or a single
/// scan) as a stream at a chosen rate, with play / pause / step / seek / loop.
#include <condition_variable>
#include <cstddef>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "core/io/scene.h"
#include "core/sensors/frame_source.h"

namespace rasor {

class ReplaySource : public FrameSource {
 public:
  /// Opens `path` with openScene (errors name the path). Nothing is loaded or delivered until
  /// start(), play(), step() or seek().
  explicit ReplaySource(const std::string& path);
  /// Replays an already opened scene.
  explicit ReplaySource(Scene scene);
  ~ReplaySource() override;

  std::string description() const override;
  /// Starts playing from the current position (see seek).
  void start() override { play(); }
  void stop() override;
  /// True while frames are being played (not paused, not at the end).
  bool running() const override;
  std::size_t frameCount() const override { return scene_.scanCount(); }
  const Scene& scene() const { return scene_; }

  /// Plays from the current position at rate(); restarts from 0 at the end when not looping.
  void play();
  /// Stops after the frame in flight; the position stays.
  void pause();
  /// Pauses and delivers the frame after the last delivered one (wraps when looping).
  void step();
  /// Pauses unless playing and delivers frame `index` (clamped) as soon as it is loaded; playing
  /// then continues from there. Later seeks replace earlier ones not yet served.
  void seek(std::size_t index);
  /// Makes `index` (clamped) the next frame play() or step() delivers, without delivering it
  /// (e.g. after the first frame was loaded and shown by other means).
  void cue(std::size_t index);
  /// Frames per second (clamped to 0.1..120; default 30).
  void setRate(double hz);
  double rate() const;
  /// At the end, start over instead of pausing (default off).
  void setLoop(bool on);
  bool loop() const;
  /// Index of the next frame play() or step() delivers.
  std::size_t position() const;

  /// Decoded frames a replay keeps in memory (bytes of points and labels), so that a looped
  /// scene is read and decoded once.
  static constexpr std::size_t kDecodedCacheBytes = std::size_t(256) << 20;

 private:
  void ensureThread();
  void run();

  Scene scene_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::thread thread_;
  bool quit_ = false;
  bool playing_ = false;
  bool loop_ = false;
  int steps_ = 0;
  std::optional<std::size_t> seek_;
  std::size_t next_ = 0;
  double rate_ = 30.0;
};

}  // namespace rasor
