#include "widgets/segmentation_controller.h"

#include <algorithm>

namespace rasor {

SegmentationController::SegmentationController(QObject* parent) : QObject(parent) {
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

void SegmentationController::open(ScanPtr scan) {
  scan_ = std::move(scan);
  scan_seq_ = 0;
  forget();
}

int SegmentationController::openFrame(ScanPtr frame) {
  constexpr std::size_t kRecentFrames = 16;  // more than can wait for the worker or the view
  scan_ = std::move(frame);
  scan_seq_ = ++stream_seq_;
  recent_seqs_.emplace_back(scan_, scan_seq_);
  while (recent_seqs_.size() > kRecentFrames) recent_seqs_.pop_front();
  return scan_seq_;
}

void SegmentationController::close() {
  scan_.reset();
  scan_seq_ = 0;
  forget();
}

int SegmentationController::sequenceOf(const ScanPtr& scan) const {
  if (!scan) return 0;
  if (scan == scan_) return scan_seq_;
  for (const auto& [frame, seq] : recent_seqs_)
    if (frame.lock() == scan) return seq;
  return 0;
}

quint64 SegmentationController::segment(const QString& algorithm, const ParameterSet& params) {
  if (!scan_) return 0;
  const quint64 id = worker_->request(scan_, algorithm, params);
  requests_[id] = false;
  return id;
}

quint64 SegmentationController::segmentFrame(const QString& algorithm, const ParameterSet& params) {
  if (!scan_) return 0;
  const quint64 id = worker_->request(scan_, algorithm, params, SegmentationWorker::Preempt::KeepRunning);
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
  delivered_.reset();
}

double SegmentationController::resultRate() const { return delivered_.rate(); }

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
    if (stream) delivered_.note();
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
