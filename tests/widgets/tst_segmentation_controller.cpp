// The window's request bookkeeping without the window: what reaches resultReady, in which
// order, and what is dropped, forgotten or counted.
#include <QSignalSpy>
#include <QtTest>

#include "common/euclidean_set.h"
#include "common/synthetic_tabletop.h"
#include "core/segmentation/segmenter.h"
#include "widgets/segmentation_controller.h"

using namespace rasor;
using rasor::test::euclideanWith;

namespace {

constexpr int kWaitMs = 60000;

}  // namespace

class TstSegmentationController : public QObject {
  Q_OBJECT

 private slots:
  void editsDeliverOnlyTheNewestResult();
  void forgottenRequestsNeverArrive();
  void streamFramesFinishAndWaitingFramesAreCounted();
  void onlyTheNewestFailureIsReported();
};

void TstSegmentationController::editsDeliverOnlyTheNewestResult() {
  SegmentationController c;
  QSignalSpy ready(&c, &SegmentationController::resultReady);
  QSignalSpy ended(&c, &SegmentationController::requestEnded);
  // Dense enough that every run outlasts issuing all requests.
  auto scan = std::make_shared<const Scan>(test::syntheticTabletop(0.002f));
  QCOMPARE(c.segment("euclidean", euclideanWith(0.02)), quint64(0));  // nothing open yet
  c.open(scan);
  QVERIFY(c.scan() == scan);
  QCOMPARE(c.sequenceOf(scan), 0);  // an opened scan is no stream frame
  quint64 last = 0;
  for (double t : {0.10, 0.02, 0.10, 0.02}) last = c.segment("euclidean", euclideanWith(t));
  QTRY_COMPARE_WITH_TIMEOUT(ended.count(), 4, kWaitMs);  // every request ends exactly once
  QVERIFY(!c.busy());
  QCOMPARE(ready.count(), 1);  // an edit's result is outdated once a newer edit exists
  QCOMPARE(ready.first().at(0).value<quint64>(), last);
  const auto result = ready.first().at(1).value<SegmentationResult>();
  QVERIFY(result.scan == scan);
  QCOMPARE(result.segmentation.labels.size(), scan->size());
  QCOMPARE(result.segmentation.objectCount(), std::size_t(3));  // 0.02 separates the boxes
  QCOMPARE(ready.first().at(2).toBool(), false);
  QCOMPARE(c.lastDeliveredId(), last);
  QCOMPARE(c.framesDropped(), 0);  // edits are not frames
}

void TstSegmentationController::forgottenRequestsNeverArrive() {
  SegmentationController c;
  QSignalSpy ready(&c, &SegmentationController::resultReady);
  QSignalSpy ended(&c, &SegmentationController::requestEnded);
  auto scan = std::make_shared<const Scan>(test::syntheticTabletop(0.004f));
  c.open(scan);
  c.segment("euclidean", euclideanWith(0.02));
  c.close();  // the scene was closed while its segmentation ran
  QVERIFY(!c.scan());
  QCOMPARE(c.segment("euclidean", euclideanWith(0.02)), quint64(0));
  QTRY_COMPARE_WITH_TIMEOUT(ended.count(), 1, kWaitMs);
  QCOMPARE(ready.count(), 0);
  QVERIFY(!c.shown());
  // A request after the next open is delivered as usual.
  c.open(scan);
  const quint64 id = c.segment("euclidean", euclideanWith(0.02));
  QTRY_COMPARE_WITH_TIMEOUT(ready.count(), 1, kWaitMs);
  QCOMPARE(ready.first().at(0).value<quint64>(), id);
}

void TstSegmentationController::streamFramesFinishAndWaitingFramesAreCounted() {
  SegmentationController c;
  QSignalSpy ready(&c, &SegmentationController::resultReady);
  QSignalSpy ended(&c, &SegmentationController::requestEnded);
  QSignalSpy started(&c, &SegmentationController::started);
  std::vector<std::shared_ptr<const Scan>> frames;
  for (int k = 0; k < 5; ++k) frames.push_back(std::make_shared<const Scan>(test::syntheticTabletop(0.002f)));
  QCOMPARE(c.openFrame(frames.front()), 1);
  c.segmentFrame("euclidean", euclideanWith(0.02));
  QTRY_COMPARE_WITH_TIMEOUT(started.count(), 1, kWaitMs);  // the first frame is running
  for (std::size_t k = 1; k < frames.size(); ++k) {
    QCOMPARE(c.openFrame(frames[k]), static_cast<int>(k) + 1);
    c.segmentFrame("euclidean", euclideanWith(0.02));
  }
  // Frames before the open one keep their numbers, so their results are known as frames.
  QCOMPARE(c.sequenceOf(frames.front()), 1);
  QCOMPARE(c.sequenceOf(frames.back()), 5);
  QTRY_COMPARE_WITH_TIMEOUT(ended.count(), 5, kWaitMs);
  // The first frame was running, so it runs to the end; the newest one always runs. Frames in
  // between are either shown (when the worker was free) or replaced while waiting and counted:
  // every frame is one or the other. (How many are replaced depends on the machine's load.)
  QVERIFY2(ready.count() >= 2, qPrintable(QString::number(ready.count())));
  QCOMPARE(ready.count() + c.framesDropped(), 5);
  QVERIFY(ready.first().at(1).value<SegmentationResult>().scan == frames.front());
  QVERIFY(ready.last().at(1).value<SegmentationResult>().scan == frames.back());
  quint64 previous = 0;
  for (const auto& args : ready) {
    QVERIFY(args.at(2).toBool());  // delivered as stream results
    QVERIFY(args.at(0).value<quint64>() > previous);  // in request order
    previous = args.at(0).value<quint64>();
  }
  QVERIFY(c.resultRate() > 0);  // two stream results within the rate window
  c.resetStreamCounts();
  QCOMPARE(c.framesDropped(), 0);
  QCOMPARE(c.resultRate(), 0.0);
}

void TstSegmentationController::onlyTheNewestFailureIsReported() {
  SegmentationController c;
  QSignalSpy failed(&c, &SegmentationController::failed);
  QSignalSpy ended(&c, &SegmentationController::requestEnded);
  auto scan = std::make_shared<const Scan>(test::syntheticTabletop(0.004f));
  c.open(scan);
  c.segment("no-such-algorithm", ParameterSet());
  QTRY_COMPARE_WITH_TIMEOUT(ended.count(), 1, kWaitMs);
  QCOMPARE(failed.count(), 1);
  QVERIFY2(failed.first().at(1).toString().contains("no-such-algorithm"), qPrintable(failed.first().at(1).toString()));
}

QTEST_MAIN(TstSegmentationController)
#include "tst_segmentation_controller.moc"
