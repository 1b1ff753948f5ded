#pragma once
/// Brings a core FrameSource (replay or live sensor) into the Qt event loop. Frames are handed
/// over latest-wins: the source thread only replaces one slot and posts at most one notification,
/// so a busy GUI thread never accumulates a queue of 10 MB frames; frames replaced before the GUI
/// took them are counted as dropped.
#include <QElapsedTimer>
#include <QObject>
#include <QString>

#include <deque>
#include <memory>
#include <mutex>

#include "core/sensors/frame_source.h"
#include "widgets/rate_meter.h"
#include "widgets/segmentation_worker.h"

namespace rasor {

class ReplaySource;
class SceneRecorder;

class SourceController : public QObject {
  Q_OBJECT

 public:
  explicit SourceController(QObject* parent = nullptr);
  /// Stops the source and finishes a recording.
  ~SourceController() override;

  /// Takes over `source` (stopping and replacing the previous one). Does not start it.
  void setSource(std::unique_ptr<FrameSource> source);
  /// The current source or nullptr.
  FrameSource* source() const { return source_.get(); }
  /// The current source when it is a replay, else nullptr.
  ReplaySource* replay() const;
  /// Starts the source; on failure emits errorOccurred with the source's message and returns false.
  bool start();
  /// Stops the source (and keeps it, so it can be started again).
  void stop();
  /// Stops and removes the source.
  void clear();

  /// Records every frame that arrives from now on into `folder` (a new scene folder). Returns
  /// false and emits errorOccurred when the folder cannot be used.
  bool startRecording(const QString& folder);
  /// Finishes the recording (writes scene.json); returns frames written, -1 when it failed (and
  /// errorOccurred was emitted).
  int stopRecording();
  bool recording() const { return recorder_ != nullptr; }

  /// Frames the GUI received / that were replaced before the GUI took them, since setSource.
  int framesReceived() const { return received_; }
  int framesDroppedInHandover() const;
  /// Frames per second received over the last two seconds (0 when none arrived in that time).
  double receiveRate() const;

 signals:
  /// A new frame for the GUI thread. `count` is 0 for live streams.
  void frameArrived(rasor::ScanPtr scan, int index, int count);
  /// The source reported an event (playing, paused, end of stream, device lost, error).
  void sourceEvent(rasor::SourceEvent event, const QString& message);
  /// Something failed: message names the source/file and the problem.
  void errorOccurred(const QString& message);

 private:
  void takeFrame();

  std::unique_ptr<FrameSource> source_;
  std::unique_ptr<SceneRecorder> recorder_;
  mutable std::mutex mutex_;
  std::shared_ptr<Frame> slot_;
  bool posted_ = false;
  int dropped_ = 0;
  int received_ = 0;
  RateMeter arrivals_;  ///< frames handed to the window, for receiveRate()
  /// Bumped by setSource; notifications for an older source are ignored.
  std::shared_ptr<int> generation_;
};

}  // namespace rasor

Q_DECLARE_METATYPE(rasor::SourceEvent)
