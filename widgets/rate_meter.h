#pragma once
/// Events per second over a sliding window: frames received, results delivered, frames drawn.
/// One definition, so the three rates the Source panel shows side by side are measured alike.
#include <QElapsedTimer>

#include <deque>

namespace rasor {

class RateMeter {
 public:
  /// `window_ms`: how far back events count, in milliseconds.
  explicit RateMeter(qint64 window_ms = 2000) : window_ms_(window_ms) { clock_.start(); }

  /// Records one event now.
  void note() {
    const qint64 now = clock_.elapsed();
    at_.push_back(now);
    while (!at_.empty() && now - at_.front() > window_ms_) at_.pop_front();
  }

  /// Events per second over the window, measured up to now so that a stream that stopped
  /// decays to 0 instead of keeping its last rate; 0 with fewer than two events in the window.
  double rate() const {
    const qint64 now = clock_.elapsed();
    int n = 0;
    qint64 first = now;
    for (qint64 t : at_)
      if (now - t <= window_ms_) {
        ++n;
        if (t < first) first = t;
      }
    if (n < 2) return 0;
    return static_cast<double>(n - 1) / (static_cast<double>(now - first) / 1000.0);
  }

  /// Forgets every event (a new source).
  void reset() { at_.clear(); }

 private:
  qint64 window_ms_;
  std::deque<qint64> at_;
  QElapsedTimer clock_;
};

}  // namespace rasor
