// The window's request bookkeeping without the window: what reaches resultReady, in which
// order, and what is dropped, forgotten or counted.
#include <QSignalSpy>
#include <QtTest>

#include "common/synthetic_tabletop.h"
#include "core/segmentation/segmenter.h"
#include "widgets/segmentation_controller.h"

using namespace rasor;

namespace {

constexpr int kWaitMs = 60000;

ParameterSet euclideanWith(double tolerance) {
  const Segmenter& s = SegmenterRegistry::instance().get("euclidean");
  ParameterSet p = s.defaults();
  p.set(s.schema(), "cluster_tolerance", tolerance);
  return p;
}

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
  quint64 last = 0;
  for (double t : {0.10, 0.02, 0.10, 0.02}) last = c.segment(scan, "euclidean", euclideanWith(t));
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
  c.segment(scan, "euclidean", euclideanWith(0.02));
  c.forget();  // the scene was closed while its segmentation ran
  QTRY_COMPARE_WITH_TIMEOUT(ended.count(), 1, kWaitMs);
  QCOMPARE(ready.count(), 0);
  // A request after forget() is delivered as usual.
  const quint64 id = c.segment(scan, "euclidean", euclideanWith(0.02));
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
  c.segmentFrame(frames.front(), "euclidean", euclideanWith(0.02));
  QTRY_COMPARE_WITH_TIMEOUT(started.count(), 1, kWaitMs);  // the first frame is running
  for (std::size_t k = 1; k < frames.size(); ++k) c.segmentFrame(frames[k], "euclidean", euclideanWith(0.02));
  QTRY_COMPARE_WITH_TIMEOUT(ended.count(), 5, kWaitMs);
  // The first frame runs to the end and the newest one runs after it; the three in between
  // were replaced while waiting.
  QCOMPARE(ready.count(), 2);
  QCOMPARE(c.framesDropped(), 3);
  QVERIFY(ready.at(0).at(1).value<SegmentationResult>().scan == frames.front());
  QVERIFY(ready.at(1).at(1).value<SegmentationResult>().scan == frames.back());
  QVERIFY(ready.at(0).at(2).toBool());
  QVERIFY(ready.at(0).at(0).value<quint64>() < ready.at(1).at(0).value<quint64>());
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
  c.segment(scan, "no-such-algorithm", ParameterSet());
  QTRY_COMPARE_WITH_TIMEOUT(ended.count(), 1, kWaitMs);
  QCOMPARE(failed.count(), 1);
  QVERIFY2(failed.first().at(1).toString().contains("no-such-algorithm"), qPrintable(failed.first().at(1).toString()));
}

QTEST_MAIN(TstSegmentationController)
#include "tst_segmentation_controller.moc"
