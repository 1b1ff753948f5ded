#include "widgets/segmentation_worker.h"

#include <QThread>

#include <exception>

#ifdef __linux__
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

#include "core/common/error.h"
#include "core/common/progress.h"
#include "core/common/timer.h"
#include "core/segmentation/segmenter.h"
#include "core/selection/selector.h"

namespace rasor {

void registerMetaTypes() {
  static const bool done = [] {
    qRegisterMetaType<rasor::Segmentation>("rasor::Segmentation");
    qRegisterMetaType<rasor::SegmentationResult>("rasor::SegmentationResult");
    qRegisterMetaType<rasor::ParameterSet>("rasor::ParameterSet");
    qRegisterMetaType<rasor::ScanPtr>("rasor::ScanPtr");
    qRegisterMetaType<rasor::SegmentationMetrics>("rasor::SegmentationMetrics");
    qRegisterMetaType<std::vector<rasor::Recognition>>("std::vector<rasor::Recognition>");
    return true;
  }();
  (void)done;
}

SegmentationWorker::SegmentationWorker(QObject* parent) : QObject(parent) {
  registerMetaTypes();
  thread_ = new QThread(this);
  thread_->setObjectName("rasor-segmentation");
  runner_ = new QObject;  // no parent: it must live in thread_
  runner_->moveToThread(thread_);
  thread_->start();
#ifdef __linux__
  // The display must keep up whatever the segmentation costs: on a loaded machine the worker
  // (and the OpenMP team it starts, which inherits this) yields the CPU to the GUI thread and
  // the GL driver's threads. Qt's thread priorities do nothing under Linux's default policy;
  // a per-thread nice value does.
  QMetaObject::invokeMethod(runner_, [] { setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), kWorkerNice); },
                            Qt::QueuedConnection);
#endif
}

SegmentationWorker::~SegmentationWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_.reset();
    cancel_ = true;
  }
  thread_->quit();
  thread_->wait();
  delete runner_;
}

quint64 SegmentationWorker::request(ScanPtr scan, const QString& algorithm, const ParameterSet& params,
                                    Preempt preempt) {
  quint64 id = 0;
  quint64 replaced = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    id = ++latest_;
    if (pending_) replaced = pending_->id;
    pending_ = Job{id, std::move(scan), algorithm, params, preempt == Preempt::KeepRunning};
    // The running job is outdated now; it stops at its next cancellation check.
    if (running_ && preempt == Preempt::CancelRunning) cancel_ = true;
  }
  // Every request ends in exactly one of finished, failed or superseded.
  if (replaced) emit superseded(replaced);
  QMetaObject::invokeMethod(runner_, [this] { drain(); }, Qt::QueuedConnection);
  return id;
}

void SegmentationWorker::cancelAll() {
  quint64 dropped = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (pending_) dropped = pending_->id;
    pending_.reset();
    discard_upto_ = latest_.load();
    if (running_) cancel_ = true;
  }
  if (dropped) emit superseded(dropped);
}

bool SegmentationWorker::busy() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_ || pending_.has_value();
}

void SegmentationWorker::setRecognitionModel(std::shared_ptr<const VfhModel> model) {
  std::lock_guard<std::mutex> lock(mutex_);
  model_ = std::move(model);
}

std::shared_ptr<const VfhModel> SegmentationWorker::recognitionModel() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return model_;
}

void SegmentationWorker::setRefinement(std::optional<Refinement> refinement) {
  std::lock_guard<std::mutex> lock(mutex_);
  refinement_ = std::move(refinement);
}

std::optional<Refinement> SegmentationWorker::refinement() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return refinement_;
}

void SegmentationWorker::setSelector(std::shared_ptr<const AlgorithmSelector> selector) {
  std::lock_guard<std::mutex> lock(mutex_);
  selector_ = std::move(selector);
}

std::shared_ptr<const AlgorithmSelector> SegmentationWorker::selector() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return selector_;
}

void SegmentationWorker::drain() {
  for (;;) {
    Job job;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!pending_) {
        running_ = false;
        return;
      }
      job = std::move(*pending_);
      pending_.reset();
      running_ = true;
      cancel_ = false;
    }
    std::shared_ptr<const VfhModel> model;
    std::optional<Refinement> refinement;
    std::shared_ptr<const AlgorithmSelector> selector;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      model = model_;
      refinement = refinement_;
      selector = selector_;
    }
    emit started(job.id);

    CancelFlagSink sink(&cancel_);
    SegmentationResult out;
    out.scan = job.scan;
    Segmentation& result = out.segmentation;
    QString error;
    bool cancelled = false;
    bool recognised = false;  // a refinement recognises as it goes
    Stopwatch sw;
    try {
      if (!job.scan) throw AlgorithmError("", job.algorithm.toStdString(), "no scan to segment");
      out.params = job.params;
      if (selector) {
        out.params = selector->choose(*job.scan);
        job.algorithm = QString::fromStdString(out.params.algorithm());
      }
      if (refinement && model && !refinement->stages.empty()) {
        std::vector<ParameterSet> stages{out.params};
        stages.insert(stages.end(), refinement->stages.begin(), refinement->stages.end());
        RecursiveSegmentation rs = segmentRecursively(*job.scan, stages, *model, refinement->options, &sink);
        result = std::move(rs.segmentation);
        out.recognitions = std::move(rs.recognitions);
        out.refine_attempts = rs.attempts;
        out.refine_splits = rs.splits;
        out.refine_joins = rs.joins;
        recognised = true;
      } else {
        const Segmenter& segmenter = SegmenterRegistry::instance().get(job.algorithm.toStdString());
        result = segmenter.segment(*job.scan, out.params, &sink);
      }
    } catch (const CancelledError&) {
      cancelled = true;
    } catch (const std::exception& e) {
      error = QString::fromStdString(e.what());
      if (job.scan && !job.scan->source.empty())
        error = QString::fromStdString(job.scan->source) + ": " + job.algorithm + ": " + error;
      else
        error = job.algorithm + ": " + error;
    }
    out.ms = sw.ms();
    std::optional<SegmentationMetrics>& metrics = out.metrics;
    if (!cancelled && error.isEmpty() && job.scan->hasGroundTruth() && result.labels.size() == job.scan->size()) {
      try {
        metrics = evaluateSegmentation(job.scan->groundTruthObjects(), result.labels, job.scan->cloud->width,
                                       job.scan->cloud->height);
      } catch (const std::exception&) {
        // Metrics are an extra; a result without them is still worth showing.
      }
    }
    std::optional<std::vector<Recognition>>& recognitions = out.recognitions;
    if (!cancelled && error.isEmpty() && model && !recognised && result.labels.size() == job.scan->size()) {
      try {
        recognitions = recognizeSegmentation(*job.scan, result, *model);
      } catch (const std::exception& e) {
        error = QString::fromStdString((job.scan->source.empty() ? std::string() : job.scan->source + ": ") +
                                       "recognition: " + e.what());
      }
    }

    bool current = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      // A stream frame's result is worth showing even when newer frames wait; a parameter
      // edit's result is not once another edit arrived.
      current = job.id > discard_upto_ && (job.keep || (!pending_ && job.id == latest_.load()));
      // Idle before the result goes out, so receivers see busy() == false.
      if (!pending_) running_ = false;
    }
    if (cancelled || !current)
      emit superseded(job.id);
    else if (!error.isEmpty())
      emit failed(job.id, error);
    else
      emit finished(job.id, out);
  }
}

}  // namespace rasor
