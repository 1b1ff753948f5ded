#pragma once
/// Frame sources: anything that delivers a stream of scans (a replayed recording, a live RGB-D
/// sensor). Qt-free; frames and events arrive through callbacks on the source's own thread, so a
/// GUI must hand them over to its event loop itself.
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "core/io/scan.h"

namespace rasor {

/// One delivered frame.
struct Frame {
  std::shared_ptr<const Scan> scan;
  /// Position in the stream: file index for replays, running count (from 0) for live sensors.
  std::size_t index = 0;
  /// Frames in the stream (replays), 0 for live sensors.
  std::size_t count = 0;
  /// Seconds since the source started delivering.
  double time_s = 0;
};

/// Non-frame happenings a source reports.
enum class SourceEvent {
  Playing,      ///< delivery (re)started
  Paused,       ///< delivery paused (replay) or stopped
  EndOfStream,  ///< the last frame of a replay was delivered and looping is off
  DeviceLost,   ///< a live sensor stopped delivering; the last frame stays the newest
  Error,        ///< a frame could not be produced (message names the file or device)
};

/// Name of an event for logs ("playing", "paused", ...).
const char* toString(SourceEvent e);

class FrameSource {
 public:
  using FrameHandler = std::function<void(const Frame&)>;
  using EventHandler = std::function<void(SourceEvent, const std::string& message)>;

  virtual ~FrameSource() = default;

  /// Human-readable origin ("replay of <folder>", "OpenNI2 <uri>").
  virtual std::string description() const = 0;
  /// Begins delivering frames. Throws SensorError (e.g. no device) naming the source.
  virtual void start() = 0;
  /// Stops delivering and joins the source's threads; no callback runs after it returns.
  virtual void stop() = 0;
  /// True between a successful start() and stop() / end of stream / device loss.
  virtual bool running() const = 0;
  /// Frames in the stream; 0 when unknown (live sensors).
  virtual std::size_t frameCount() const { return 0; }

  /// Handlers run on the source's thread; set them before start(). They must return quickly.
  void setFrameHandler(FrameHandler h);
  void setEventHandler(EventHandler h);

 protected:
  void deliver(const Frame& f);
  void report(SourceEvent e, const std::string& message);

 private:
  std::mutex handler_mutex_;
  FrameHandler frame_handler_;
  EventHandler event_handler_;
};

/// Detects a stalled stream: a live sensor that was delivering and then stops (unplugged,
/// driver failure). Pure bookkeeping on caller-provided times, so it is testable without a device.
class StallDetector {
 public:
  /// @param timeout_s silence (s) after which the stream counts as lost
  explicit StallDetector(double timeout_s = 2.0) : timeout_s_(timeout_s) {}
  /// Starts watching at time `now_s` (the first frame may take up to the timeout as well).
  void reset(double now_s);
  /// A frame arrived at `now_s`; re-arms the detector after a reported stall.
  void frame(double now_s);
  /// True exactly once per stall: when `now_s` is more than the timeout after the last frame
  /// (or the reset).
  bool stalled(double now_s);
  double timeout() const { return timeout_s_; }

 private:
  double timeout_s_;
  double last_s_ = 0;
  bool reported_ = false;
};

}  // namespace rasor
