#include "widgets/source_controller.h"

#include <QDir>
#include <QMetaObject>

#include <algorithm>
#include <exception>
#include <iostream>

#include "core/sensors/recorder.h"
#include "core/sensors/replay_source.h"

namespace rasor {

SourceController::SourceController(QObject* parent) : QObject(parent) {
  registerMetaTypes();
  qRegisterMetaType<rasor::SourceEvent>("rasor::SourceEvent");
}

SourceController::~SourceController() {
  clear();
  if (recorder_) stopRecording();
}

ReplaySource* SourceController::replay() const { return dynamic_cast<ReplaySource*>(source_.get()); }

void SourceController::setSource(std::unique_ptr<FrameSource> source) {
  clear();
  source_ = std::move(source);
  received_ = 0;
  arrivals_.reset();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    dropped_ = 0;
    slot_.reset();
    // A notification the previous source posted and the GUI has not run yet is dropped by the
    // generation check below; had posted_ stayed set, the new source would never post again.
    posted_ = false;
  }
  if (!source_) return;
  generation_ = std::make_shared<int>(0);
  std::weak_ptr<int> alive = generation_;
  source_->setFrameHandler([this, alive](const Frame& f) {
    bool post = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (slot_) ++dropped_;
      slot_ = std::make_shared<Frame>(f);
      post = !posted_;
      posted_ = true;
    }
    if (post)
      QMetaObject::invokeMethod(this, [this, alive] {
        if (alive.lock()) takeFrame();
      }, Qt::QueuedConnection);
  });
  source_->setEventHandler([this, alive](SourceEvent e, const std::string& msg) {
    const QString text = QString::fromStdString(msg);
    QMetaObject::invokeMethod(this, [this, alive, e, text] {
      if (!alive.lock()) return;
      emit sourceEvent(e, text);
      if (e == SourceEvent::Error) emit errorOccurred(text);
    }, Qt::QueuedConnection);
  });
}

void SourceController::takeFrame() {
  std::shared_ptr<Frame> f;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    f = std::move(slot_);
    slot_.reset();
    posted_ = false;
  }
  if (!f || !f->scan) return;
  ++received_;
  arrivals_.note();
  if (recorder_) recorder_->add(f->scan);
  emit frameArrived(f->scan, static_cast<int>(f->index), static_cast<int>(f->count));
}

bool SourceController::start() {
  if (!source_) return false;
  try {
    source_->start();
    return true;
  } catch (const std::exception& e) {
    emit errorOccurred(QString::fromUtf8(e.what()));
    return false;
  }
}

void SourceController::stop() {
  if (source_) source_->stop();
}

void SourceController::clear() {
  if (source_) source_->stop();
  // Handlers capture `this`; no callback may run once the source is gone.
  generation_.reset();
  source_.reset();
}

bool SourceController::startRecording(const QString& folder) {
  if (recorder_) stopRecording();
  try {
    recorder_ = std::make_unique<SceneRecorder>(QDir::cleanPath(folder).toStdString());
    return true;
  } catch (const std::exception& e) {
    emit errorOccurred(QString::fromUtf8(e.what()));
    return false;
  }
}

int SourceController::stopRecording() {
  if (!recorder_) return 0;
  std::unique_ptr<SceneRecorder> rec = std::move(recorder_);
  try {
    const Scene s = rec->finish();
    return static_cast<int>(s.scan_files.size());
  } catch (const std::exception& e) {
    emit errorOccurred(QString::fromUtf8(e.what()));
    return -1;
  }
}

int SourceController::framesDroppedInHandover() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

double SourceController::receiveRate() const { return arrivals_.rate(); }

}  // namespace rasor
