#pragma once
/// Runs segmentations off the GUI thread. Requests never queue up: the newest one replaces any
/// pending one and cancels the running one (latest wins), which is what a slider dragged across
/// its range or a stream faster than the algorithm needs.
#include <QMetaType>
#include <QObject>
#include <QString>

#include <atomic>
#include <memory>
#include <mutex>
#include <optional>

#include "core/io/scan.h"
#include "core/params/schema.h"
#include "core/recognition/model.h"
#include "core/recognition/recognizer.h"
#include "core/scoring/metrics.h"
#include "core/segmentation/segmentation.h"
#include "core/selection/recursive.h"

class QThread;

namespace rasor {

class AlgorithmSelector;

using ScanPtr = std::shared_ptr<const Scan>;

/// Everything one finished request produced, delivered in one signal so that receivers never
/// stitch partial results of the same request back together.
struct SegmentationResult {
  ScanPtr scan;               ///< the scan that was segmented (a stream frame or the open scan)
  Segmentation segmentation;  ///< one label per point of `scan`
  double ms = 0;              ///< wall time of the segmentation alone (ms)
  /// Ground-truth metrics, computed off the GUI thread; empty when the scan has no ground truth.
  std::optional<SegmentationMetrics> metrics;
  /// Object candidates recognised with the model set at the start of the run, left to right;
  /// empty when no model was set.
  std::optional<std::vector<Recognition>> recognitions;
  /// The parameter set that produced the result (with a selector: the one it chose; with a
  /// refinement: the first stage's), naming its algorithm.
  ParameterSet params;
  /// Candidates segmented again and splits kept by a refinement; both 0 without one.
  int refine_attempts = 0;
  int refine_splits = 0;
  int refine_joins = 0;
};

/// Recursive refinement of candidates the model does not recognise (rasor-cli segment --refine):
/// each refinement depth d = 1, 2, ... segments with stages[min(d, size) - 1], which names its
/// algorithm; `options` bounds depth and candidate size.
struct Refinement {
  std::vector<ParameterSet> stages;
  RecursionOptions options;
};

class SegmentationWorker : public QObject {
  Q_OBJECT

 public:
  /// Nice value of the worker thread (Linux): segmentation yields the CPU to the display.
  static constexpr int kWorkerNice = 5;
  explicit SegmentationWorker(QObject* parent = nullptr);
  /// Cancels the running request and joins the worker thread.
  ~SegmentationWorker() override;

  /// What a new request does to the one already running.
  enum class Preempt {
    /// Cancel it: for parameter edits, where the running result is already outdated.
    CancelRunning,
    /// Let it finish: for streams, where cancelling on every frame would never let a result
    /// through when segmentation is slower than the stream. Pending frames are still replaced
    /// (dropped), so the next run always takes the newest frame.
    KeepRunning,
  };

  /// Queues a segmentation of `scan` with `algorithm` (registry name) and `params`; replaces a
  /// request that has not started and (by default) cancels the running one. Thread-safe. Returns
  /// the id that finished/failed will carry; ids increase by one per request, starting at 1.
  quint64 request(ScanPtr scan, const QString& algorithm, const ParameterSet& params,
                  Preempt preempt = Preempt::CancelRunning);
  /// Drops the pending request and cancels the running one; both end as superseded.
  void cancelAll();

  /// Recognition model applied to every result from now on (nullptr: none). Thread-safe; the
  /// running job keeps the model it started with.
  void setRecognitionModel(std::shared_ptr<const VfhModel> model);
  std::shared_ptr<const VfhModel> recognitionModel() const;
  /// Refinement applied from the next run on (nullopt: none). It needs a recognition model;
  /// without one the first stage's result is delivered as it is. Thread-safe.
  void setRefinement(std::optional<Refinement> refinement);
  std::optional<Refinement> refinement() const;
  /// Selector that chooses algorithm and parameter set per scan from the next run on, in place
  /// of the request's (nullptr: none). Thread-safe; the running job keeps what it started with.
  void setSelector(std::shared_ptr<const AlgorithmSelector> selector);
  std::shared_ptr<const AlgorithmSelector> selector() const;

  /// Id of the newest request (0 before the first).
  quint64 latestRequestId() const { return latest_.load(); }
  /// True while a request is pending or running.
  bool busy() const;

 signals:
  /// A run began (worker thread; delivered queued to GUI receivers).
  void started(quint64 request_id);
  /// The newest request completed (or a KeepRunning request, even if newer ones wait), with
  /// its metrics and recognitions. Results of superseded requests are never emitted.
  void finished(quint64 request_id, const rasor::SegmentationResult& result);
  /// The newest request failed; `message` names the algorithm/source and the problem.
  void failed(quint64 request_id, const QString& message);
  /// A request was replaced before it ran, cancelled while running, or its result discarded
  /// because a newer request arrived. Every request ends in exactly one of finished, failed or
  /// superseded.
  void superseded(quint64 request_id);

 private:
  struct Job {
    quint64 id = 0;
    ScanPtr scan;
    QString algorithm;
    ParameterSet params;
    bool keep = false;  ///< Preempt::KeepRunning: deliver the result even if newer requests wait
  };
  /// Worker-thread loop body: runs jobs until none is pending.
  void drain();

  QThread* thread_ = nullptr;
  QObject* runner_ = nullptr;  ///< lives in thread_; receives the queued drain calls
  mutable std::mutex mutex_;
  std::optional<Job> pending_;
  bool running_ = false;
  std::atomic<bool> cancel_{false};
  std::atomic<quint64> latest_{0};
  std::shared_ptr<const VfhModel> model_;  ///< guarded by mutex_
  std::optional<Refinement> refinement_;    ///< guarded by mutex_
  std::shared_ptr<const AlgorithmSelector> selector_;  ///< guarded by mutex_
  /// Requests up to this id were cancelled by cancelAll(); their results are dropped.
  quint64 discard_upto_ = 0;
};

/// Registers RASOR's types for queued signal connections (idempotent).
void registerMetaTypes();

}  // namespace rasor

Q_DECLARE_METATYPE(rasor::Segmentation)
Q_DECLARE_METATYPE(rasor::SegmentationResult)
Q_DECLARE_METATYPE(rasor::ParameterSet)
Q_DECLARE_METATYPE(rasor::ScanPtr)
Q_DECLARE_METATYPE(rasor::SegmentationMetrics)
Q_DECLARE_METATYPE(std::vector<rasor::Recognition>)
