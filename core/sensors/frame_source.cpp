#include "core/sensors/frame_source.h"

namespace rasor {

const char* toString(SourceEvent e) {
  switch (e) {
    case SourceEvent::Playing: return "playing";
    case SourceEvent::Paused: return "paused";
    case SourceEvent::EndOfStream: return "end of stream";
    case SourceEvent::DeviceLost: return "device lost";
    case SourceEvent::Error: return "error";
  }
  return "?";
}

void FrameSource::setFrameHandler(FrameHandler h) {
  std::lock_guard<std::mutex> lock(handler_mutex_);
  frame_handler_ = std::move(h);
}

void FrameSource::setEventHandler(EventHandler h) {
  std::lock_guard<std::mutex> lock(handler_mutex_);
  event_handler_ = std::move(h);
}

void FrameSource::deliver(const Frame& f) {
  FrameHandler h;
  {
    std::lock_guard<std::mutex> lock(handler_mutex_);
    h = frame_handler_;
  }
  if (h) h(f);
}

void FrameSource::report(SourceEvent e, const std::string& message) {
  EventHandler h;
  {
    std::lock_guard<std::mutex> lock(handler_mutex_);
    h = event_handler_;
  }
  if (h) h(e, message);
}

void StallDetector::reset(double now_s) {
  last_s_ = now_s;
  reported_ = false;
}

void StallDetector::frame(double now_s) {
  last_s_ = now_s;
  reported_ = false;
}

bool StallDetector::stalled(double now_s) {
  if (reported_ || now_s - last_s_ <= timeout_s_) return false;
  reported_ = true;
  return true;
}

}  // namespace rasor
