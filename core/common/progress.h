#pragma once
/// Progress reporting and cooperative cancellation for long work. The GUI and the CLI adapt it;
/// algorithms call `check()` between stages so a cancelled request stops quickly.
#include <atomic>
#include <string>

#include "core/common/error.h"

namespace rasor {

class ProgressSink {
 public:
  virtual ~ProgressSink() = default;
  /// @param fraction 0..1 of the whole job; @param stage short human-readable stage name
  virtual void report(double fraction, const std::string& stage) {}
  /// True when the caller wants the work abandoned.
  virtual bool cancelled() const { return false; }
  /// Throws CancelledError when cancelled; call between stages.
  void check() const {
    if (cancelled()) throw CancelledError();
  }
};

/// A sink whose cancel flag another thread may set.
class CancelFlagSink : public ProgressSink {
 public:
  explicit CancelFlagSink(const std::atomic<bool>* flag) : flag_(flag) {}
  bool cancelled() const override { return flag_ && flag_->load(std::memory_order_relaxed); }

 private:
  const std::atomic<bool>* flag_;
};

/// Checks an optional sink; algorithms receive `ProgressSink*` that may be null.
inline void checkCancel(const ProgressSink* sink) {
  if (sink) sink->check();
}

}  // namespace rasor
