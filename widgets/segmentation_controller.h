#pragma once
/// The window's segmentation state machine: it owns the open scan (a file, a scene's scan or
/// the newest stream frame), the worker and the bookkeeping of every request (whether it is a
/// stream frame, which result is current), and hands the window only results worth showing. The
/// window never matches request ids or keeps a scan of its own.
#include <QElapsedTimer>
#include <QObject>
#include <QString>

#include <deque>
#include <map>
#include <optional>

#include "widgets/rate_meter.h"
#include "widgets/segmentation_worker.h"

namespace rasor {

class SegmentationController : public QObject {
  Q_OBJECT

 public:
  explicit SegmentationController(QObject* parent = nullptr);
  ~SegmentationController() override;

  /// The worker, for its recognition model and for tests that drive it directly.
  SegmentationWorker* worker() const { return worker_; }

  /// Makes `scan` the open scan (a file or a scene was opened): forgets every request and the
  /// shown result, which belong to the scan before. Not a stream frame (sequence number 0).
  void open(ScanPtr scan);
  /// Makes a stream frame the open scan and returns its stream sequence number (1, 2, ...).
  /// Requests and the shown result stay: an older frame's result is still worth showing.
  int openFrame(ScanPtr frame);
  /// Closes the open scan and forgets every request and the shown result.
  void close();
  /// The open scan; null before the first open and after close().
  const ScanPtr& scan() const { return scan_; }
  /// Stream frames opened so far (openFrame calls since construction).
  int framesOpened() const { return stream_seq_; }
  /// Stream sequence number of `scan` when it is the open scan or one of the 16 frames before
  /// it; 0 for a scan that is no stream frame or too old to matter.
  int sequenceOf(const ScanPtr& scan) const;

  /// Segments the open scan with `algorithm` / `params` (a parameter edit or an open): cancels
  /// the running request, whose result is outdated. Returns the request id, 0 without a scan.
  quint64 segment(const QString& algorithm, const ParameterSet& params);
  /// Segments the open scan as a stream frame: the running frame may finish (its result is
  /// shown, so a stream faster than the algorithm still gets results through); a frame still
  /// waiting is dropped. Returns the request id, 0 without a scan.
  quint64 segmentFrame(const QString& algorithm, const ParameterSet& params);
  /// Forgets every outstanding request and the shown result: results of earlier requests are
  /// never delivered. The running segmentation is not cancelled; the open scan stays.
  void forget();
  /// Cancels the running and the waiting request, and forgets both; the shown result stays.
  void cancel();

  /// True while a request is waiting or running.
  bool busy() const { return worker_->busy(); }
  /// Stream frames superseded before their result could be shown, since resetStreamCounts().
  int framesDropped() const { return dropped_; }
  /// Stream results delivered per second over the last two seconds (0 with fewer than two).
  double resultRate() const;
  /// Starts counting dropped frames and the result rate anew (a new source).
  void resetStreamCounts();
  /// Id of the result delivered last (0 before the first).
  quint64 lastDeliveredId() const { return last_delivered_; }
  /// The result delivered last, which the window shows; null before the first and after
  /// forget().
  const SegmentationResult* shown() const { return shown_ ? &*shown_ : nullptr; }

 signals:
  /// A segmentation began on the worker thread.
  void started();
  /// A result to show: the newest edit's, or a stream frame's that is newer than the one shown
  /// last. `stream` tells which; `result.scan` is the scan (or frame) it labels point by point.
  void resultReady(quint64 request_id, const rasor::SegmentationResult& result, bool stream);
  /// The newest request failed; `message` names the scan, the algorithm and the problem.
  void failed(quint64 request_id, const QString& message);
  /// A request ended in any way (result, failure, superseded): busy() may have changed.
  void requestEnded();

 private:
  void onFinished(quint64 id, const SegmentationResult& result);
  void onFailed(quint64 id, const QString& message);
  void onSuperseded(quint64 id);

  SegmentationWorker* worker_ = nullptr;
  ScanPtr scan_;
  /// Stream frames opened so far; the open scan's number; recent frames' numbers, so that a
  /// result for an older frame (still in the view) is known as a stream frame too.
  int stream_seq_ = 0;
  int scan_seq_ = 0;
  std::deque<std::pair<std::weak_ptr<const Scan>, int>> recent_seqs_;
  /// Outstanding requests: id -> whether it is a stream frame. Cleared by forget().
  std::map<quint64, bool> requests_;
  quint64 last_delivered_ = 0;
  std::optional<SegmentationResult> shown_;
  int dropped_ = 0;
  RateMeter delivered_;  ///< stream results, for resultRate()
};

}  // namespace rasor
