#include "core/sensors/replay_source.h"

#include <algorithm>
#include <chrono>
#include <exception>
#include <vector>

#include "core/common/error.h"

namespace rasor {

namespace {
using Clock = std::chrono::steady_clock;
}

ReplaySource::ReplaySource(const std::string& path) : ReplaySource(openScene(path)) {}

ReplaySource::ReplaySource(Scene scene) : scene_(std::move(scene)) {
  if (scene_.scanCount() == 0) throw SensorError(scene_.path, "scans", "the scene has no scans to replay");
}

ReplaySource::~ReplaySource() { stop(); }

std::string ReplaySource::description() const { return "replay of " + scene_.path; }

void ReplaySource::ensureThread() {
  // Called with mutex_ held.
  if (!thread_.joinable()) {
    quit_ = false;
    thread_ = std::thread([this] { run(); });
  }
}

void ReplaySource::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
    playing_ = false;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

bool ReplaySource::running() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return playing_;
}

void ReplaySource::play() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!loop_ && next_ >= scene_.scanCount()) next_ = 0;
    playing_ = true;
    ensureThread();
  }
  cv_.notify_all();
  report(SourceEvent::Playing, description());
}

void ReplaySource::pause() {
  bool was = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    was = playing_;
    playing_ = false;
  }
  cv_.notify_all();
  if (was) report(SourceEvent::Paused, description());
}

void ReplaySource::step() {
  pause();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++steps_;
    ensureThread();
  }
  cv_.notify_all();
}

void ReplaySource::seek(std::size_t index) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    seek_ = std::min(index, scene_.scanCount() - 1);
    ensureThread();
  }
  cv_.notify_all();
}

void ReplaySource::cue(std::size_t index) {
  std::lock_guard<std::mutex> lock(mutex_);
  next_ = std::min(index, scene_.scanCount());
}

void ReplaySource::setRate(double hz) {
  std::lock_guard<std::mutex> lock(mutex_);
  rate_ = std::clamp(hz, 0.1, 120.0);
  cv_.notify_all();
}

double ReplaySource::rate() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return rate_;
}

void ReplaySource::setLoop(bool on) {
  std::lock_guard<std::mutex> lock(mutex_);
  loop_ = on;
}

bool ReplaySource::loop() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return loop_;
}

std::size_t ReplaySource::position() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return next_;
}

void ReplaySource::run() {
  const std::size_t n = scene_.scanCount();
  const Clock::time_point t0 = Clock::now();
  Clock::time_point due = t0;
  // One frame loaded ahead while waiting for its due time, so the rate is not cut by loading.
  std::optional<std::pair<std::size_t, std::shared_ptr<const Scan>>> ahead;
  // Decoded frames are kept (up to kDecodedCacheBytes), so a looped scene is decoded once, as a
  // sensor delivers frames without decoding: a compressed 640x480 PCD costs about 40 ms of CPU
  // that the display and the segmentation would otherwise lose on every loop.
  std::vector<std::shared_ptr<const Scan>> decoded(n);
  std::size_t decoded_bytes = 0;
  auto fetch = [&](std::size_t i) -> std::shared_ptr<const Scan> {
    if (decoded[i]) return decoded[i];
    auto scan = std::make_shared<const Scan>(scene_.scan(i));
    const std::size_t bytes = scan->size() * (sizeof(PointT) + sizeof(std::uint32_t));
    if (decoded_bytes + bytes <= kDecodedCacheBytes) {
      decoded[i] = scan;
      decoded_bytes += bytes;
    }
    return scan;
  };
  auto load = [&](std::size_t i) -> std::shared_ptr<const Scan> {
    if (ahead && ahead->first == i) return ahead->second;
    return fetch(i);
  };

  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    // Wait for work: a seek, a step, or the due time of the next frame while playing.
    for (;;) {
      if (quit_) return;
      if (seek_ || steps_ > 0) break;
      if (playing_) {
        if (Clock::now() >= due) break;
        if (!ahead || ahead->first != next_ % n) {
          const std::size_t i = next_ % n;
          lock.unlock();
          try {
            ahead.emplace(i, fetch(i));
          } catch (const std::exception&) {
            ahead.reset();  // reported when the frame is due
          }
          lock.lock();
          continue;
        }
        cv_.wait_until(lock, due);
      } else {
        cv_.wait(lock);
      }
    }

    std::size_t index = 0;
    const bool playing_frame = !seek_ && steps_ == 0;
    if (seek_) {
      index = *seek_;
      seek_.reset();
    } else {
      if (steps_ > 0) --steps_;
      if (next_ >= n) {
        if (!loop_ && playing_frame) {
          playing_ = false;
          lock.unlock();
          report(SourceEvent::EndOfStream, description());
          lock.lock();
          continue;
        }
        next_ = 0;
      }
      index = next_;
    }
    const double period = 1.0 / rate_;
    lock.unlock();

    Frame f;
    f.index = index;
    f.count = n;
    std::string error;
    try {
      f.scan = load(index);
    } catch (const std::exception& e) {
      error = e.what();
    }
    ahead.reset();
    f.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
    // The position moves before the frame goes out, so a receiver sees position() after it.
    lock.lock();
    next_ = index + 1;
    if (next_ >= n && loop_) next_ = 0;
    if (error.empty()) {
      lock.unlock();
      deliver(f);
      lock.lock();
    }
    if (!error.empty()) {
      // A broken file stops playback rather than flooding the user with one error per frame.
      playing_ = false;
      lock.unlock();
      report(SourceEvent::Error, error);
      lock.lock();
      continue;
    }
    // Frame i is due one period after frame i-1; when loading or the consumer made us late,
    // the schedule restarts from now instead of bursting to catch up.
    const Clock::time_point now = Clock::now();
    due += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period));
    if (due < now || !playing_frame) due = now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period));
    if (playing_frame && next_ >= n && !loop_) {
      playing_ = false;
      lock.unlock();
      report(SourceEvent::EndOfStream, description());
      lock.lock();
    }
  }
}

}  // namespace rasor
