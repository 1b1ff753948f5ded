#include "widgets/segmentation_controller.h"

#include <algorithm>

namespace rasor {

namespace {
constexpr qint64 kRateWindowMs = 2000;
}  // namespace

SegmentationController::SegmentationController(QObject* parent) : QObject(parent) {
  clock_.start();
  worker_ = new SegmentationWorker(this);
  worker_->setObjectName("segmentationWorker");
  connect(worker_, &SegmentationWorker::started, this, [this] { emit started(); });
  connect(worker_, &SegmentationWorker::finished, this, &SegmentationController::onFinished);
  connect(worker_, &SegmentationWorker::failed, this, &SegmentationController::onFailed);
  connect(worker_, &SegmentationWorker::superseded, this, &SegmentationController::onSuperseded);
}

SegmentationController::~SegmentationController() {
  // Results arriving during teardown must not reach a half-destroyed receiver.
  disconnect(worker_, nullptr, this, nullptr);
  worker_->cancelAll();
}

quint64 SegmentationController::segment(ScanPtr scan, const QString& algorithm, const ParameterSet& params) {
  const quint64 id = worker_->request(std::move(scan), algorithm, params);
  requests_[id] = false;
  return id;
}

quint64 SegmentationController::segmentFrame(ScanPtr frame, const QString& algorithm, const ParameterSet& params) {
  const quint64 id = worker_->request(std::move(frame), algorithm, params, SegmentationWorker::Preempt::KeepRunning);
  requests_[id] = true;
  return id;
}

void SegmentationController::forget() {
  requests_.clear();
  shown_.reset();
}

void SegmentationController::cancel() {
  worker_->cancelAll();
  requests_.clear();
}

void SegmentationController::resetStreamCounts() {
  dropped_ = 0;
  delivered_at_.clear();
}

double SegmentationController::resultRate() const {
  const qint64 now = clock_.elapsed();
  int n = 0;
  qint64 first = now;
  for (qint64 t : delivered_at_)
    if (now - t <= kRateWindowMs) {
      ++n;
      first = std::min(first, t);
    }
  if (n < 2) return 0;
  return static_cast<double>(n - 1) / (static_cast<double>(now - first) / 1000.0);
}

void SegmentationController::onFinished(quint64 id, const SegmentationResult& result) {
  auto it = requests_.find(id);
  if (it == requests_.end()) {  // forgotten: from a scan that is no longer open
    emit requestEnded();
    return;
  }
  const bool stream = it->second;
  requests_.erase(requests_.begin(), std::next(it));  // older requests can only end superseded
  // An edit's result is outdated once anything newer was requested; a stream frame's result is
  // shown anyway (newer frames wait for the worker), unless a newer one was shown already.
  const bool current = id > last_delivered_ && (stream || id == worker_->latestRequestId()) && result.scan &&
                       result.segmentation.labels.size() == result.scan->size();
  if (current) {
    last_delivered_ = id;
    if (stream) {
      const qint64 now = clock_.elapsed();
      delivered_at_.push_back(now);
      while (!delivered_at_.empty() && now - delivered_at_.front() > kRateWindowMs) delivered_at_.pop_front();
    }
    shown_ = result;
    emit resultReady(id, result, stream);
  }
  emit requestEnded();
}

void SegmentationController::onFailed(quint64 id, const QString& message) {
  const bool known = requests_.erase(id) > 0;
  if (known && id == worker_->latestRequestId()) emit failed(id, message);
  emit requestEnded();
}

void SegmentationController::onSuperseded(quint64 id) {
  auto it = requests_.find(id);
  if (it != requests_.end()) {
    if (it->second) ++dropped_;
    requests_.erase(it);
  }
  emit requestEnded();
}

}  // namespace rasor
