// Frame sources: PCD replay (order, step, seek, loop, rate, broken files), the OpenNI2 live
// source's error handling (no device here), stall detection, and recording to a scene folder.
#include <QTemporaryDir>
#include <QtTest>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <vector>

#include "core/common/error.h"
#include "core/io/scene.h"
#include "core/sensors/openni2_source.h"
#include "core/sensors/recorder.h"
#include "core/sensors/replay_source.h"

using namespace rasor;
namespace fs = std::filesystem;

namespace {

constexpr int kWaitMs = 20000;

/// An organized w x h scan whose first point's z encodes `tag`, so frames can be told apart.
Scan taggedScan(int tag, int w = 8, int h = 6) {
  Scan s;
  s.cloud->resize(static_cast<std::size_t>(w) * h);
  s.cloud->width = w;
  s.cloud->height = h;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      PointT& p = s.cloud->at(u, v);
      p.x = 0.01f * u;
      p.y = 0.01f * v;
      p.z = 1.0f + 0.001f * tag;
      p.r = p.g = p.b = 100;
      p.a = 255;
    }
  return s;
}

int tagOf(const Scan& s) { return static_cast<int>(std::lround(((*s.cloud)[0].z - 1.0f) * 1000.f)); }

/// Collects frames and events from a source's thread; waits on a condition variable.
struct Collector {
  std::mutex m;
  std::condition_variable cv;
  std::vector<Frame> frames;
  std::vector<std::pair<SourceEvent, std::string>> events;

  void attach(FrameSource& src) {
    src.setFrameHandler([this](const Frame& f) {
      std::lock_guard<std::mutex> l(m);
      frames.push_back(f);
      cv.notify_all();
    });
    src.setEventHandler([this](SourceEvent e, const std::string& msg) {
      std::lock_guard<std::mutex> l(m);
      events.emplace_back(e, msg);
      cv.notify_all();
    });
  }
  bool waitFrames(std::size_t n) {
    std::unique_lock<std::mutex> l(m);
    return cv.wait_for(l, std::chrono::milliseconds(kWaitMs), [&] { return frames.size() >= n; });
  }
  bool waitEvent(SourceEvent e) {
    std::unique_lock<std::mutex> l(m);
    return cv.wait_for(l, std::chrono::milliseconds(kWaitMs), [&] {
      for (const auto& ev : events)
        if (ev.first == e) return true;
      return false;
    });
  }
  std::vector<int> tags() {
    std::lock_guard<std::mutex> l(m);
    std::vector<int> t;
    for (const auto& f : frames) t.push_back(tagOf(*f.scan));
    return t;
  }
};

/// Writes frames tagged 0..n-1 under names that sort in tag order but not in creation order.
void writeFolder(const QString& dir, int n) {
  for (int i = n - 1; i >= 0; --i) {
    const Scan s = taggedScan(i);
    char name[32];
    std::snprintf(name, sizeof name, "f_%02d.pcd", i);
    saveLabelledPcd((fs::path(dir.toStdString()) / name).string(), *s.cloud, {});
  }
}

}  // namespace

class TstSensors : public QObject {
  Q_OBJECT

 private slots:
  void replayPlaysInNameOrderAndEnds();
  void replayStepSeekAndLoop();
  void replayRateIsKept();
  void replayReportsBrokenFile();
  void replayDecodesALoopedSceneOnce();
  void replayOfMissingFolderThrows();
  void stallDetector();
  void openni2WithoutDeviceFailsClearly();
  void recorderWritesAScene();
  void recorderRefusesExistingScene();
};

void TstSensors::replayPlaysInNameOrderAndEnds() {
  QTemporaryDir dir;
  writeFolder(dir.path(), 5);
  ReplaySource src(dir.path().toStdString());
  QCOMPARE(src.frameCount(), std::size_t(5));
  Collector c;
  c.attach(src);
  src.setRate(120);
  src.start();
  QVERIFY(c.waitEvent(SourceEvent::EndOfStream));
  QCOMPARE(c.tags(), (std::vector<int>{0, 1, 2, 3, 4}));
  QVERIFY(!src.running());
  {
    std::lock_guard<std::mutex> l(c.m);
    for (std::size_t i = 0; i < c.frames.size(); ++i) {
      QCOMPARE(c.frames[i].index, i);
      QCOMPARE(c.frames[i].count, std::size_t(5));
      QVERIFY(c.frames[i].scan->organized());
    }
  }
  // Play after the end starts over.
  src.play();
  QVERIFY(c.waitFrames(10));
  QCOMPARE(c.tags().at(5), 0);
  src.stop();
}

void TstSensors::replayStepSeekAndLoop() {
  QTemporaryDir dir;
  writeFolder(dir.path(), 4);
  ReplaySource src(dir.path().toStdString());
  Collector c;
  c.attach(src);
  src.step();
  QVERIFY(c.waitFrames(1));
  src.step();
  QVERIFY(c.waitFrames(2));
  src.seek(3);
  QVERIFY(c.waitFrames(3));
  QCOMPARE(src.position(), std::size_t(4));
  src.setLoop(true);
  src.step();  // wraps to 0 when looping
  QVERIFY(c.waitFrames(4));
  src.seek(99);  // clamped to the last frame
  QVERIFY(c.waitFrames(5));
  QCOMPARE(c.tags(), (std::vector<int>{0, 1, 3, 0, 3}));
  QVERIFY(!src.running());  // steps and seeks never start playback

  // Looping playback runs past the end without an end-of-stream event.
  src.setRate(120);
  src.play();
  QVERIFY(c.waitFrames(14));
  src.pause();
  QVERIFY(c.waitEvent(SourceEvent::Paused));
  QVERIFY(!src.running());
  const auto t = c.tags();
  for (std::size_t i = 5; i + 1 < t.size(); ++i) QCOMPARE(t[i + 1], (t[i] + 1) % 4);
  for (const auto& e : c.events) QVERIFY(e.first != SourceEvent::EndOfStream);
}

void TstSensors::replayRateIsKept() {
  QTemporaryDir dir;
  writeFolder(dir.path(), 3);
  ReplaySource src(dir.path().toStdString());
  QCOMPARE(src.rate(), 30.0);  // the default
  Collector c;
  c.attach(src);
  src.setRate(20);
  src.setLoop(true);
  const auto t0 = std::chrono::steady_clock::now();
  src.start();
  QVERIFY(c.waitFrames(11));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  src.stop();
  // 10 periods of 50 ms after the first frame; tiny files load in well under a period.
  QVERIFY2(s > 0.45 && s < 1.5, qPrintable(QString("11 frames at 20 Hz took %1 s").arg(s)));
  std::lock_guard<std::mutex> l(c.m);
  for (std::size_t i = 1; i < c.frames.size(); ++i) QVERIFY(c.frames[i].time_s > c.frames[i - 1].time_s);
}

void TstSensors::replayReportsBrokenFile() {
  QTemporaryDir dir;
  writeFolder(dir.path(), 2);
  {
    std::ofstream out((fs::path(dir.path().toStdString()) / "f_05.pcd").string());
    out << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
           "WIDTH 10\nHEIGHT 1\nPOINTS 10\nDATA ascii\n0 0 1\n";
  }
  ReplaySource src(dir.path().toStdString());
  QCOMPARE(src.frameCount(), std::size_t(3));
  Collector c;
  c.attach(src);
  src.setRate(120);
  src.start();
  QVERIFY(c.waitEvent(SourceEvent::Error));
  QCOMPARE(c.tags(), (std::vector<int>{0, 1}));
  std::lock_guard<std::mutex> l(c.m);
  bool named = false;
  for (const auto& e : c.events) named |= e.first == SourceEvent::Error && e.second.find("f_05.pcd") != std::string::npos;
  QVERIFY(named);
  QVERIFY(!src.running());  // playback stops on a broken file
}

void TstSensors::replayDecodesALoopedSceneOnce() {
  // The second loop comes from the decoded frames: it plays on with the files gone.
  QTemporaryDir dir;
  writeFolder(dir.path(), 3);
  ReplaySource src(dir.path().toStdString());
  Collector c;
  c.attach(src);
  src.setRate(120);
  src.setLoop(true);
  src.start();
  QVERIFY(c.waitFrames(3));
  for (const auto& e : fs::directory_iterator(dir.path().toStdString())) fs::remove(e.path());
  QVERIFY(c.waitFrames(10));
  src.stop();
  std::lock_guard<std::mutex> l(c.m);
  for (const auto& e : c.events) QVERIFY2(e.first != SourceEvent::Error, e.second.c_str());
  for (std::size_t i = 0; i < c.frames.size(); ++i) QCOMPARE(tagOf(*c.frames[i].scan), static_cast<int>(i % 3));
}

void TstSensors::replayOfMissingFolderThrows() {
  try {
    ReplaySource src("/nonexistent/rasor/stream");
    QFAIL("no exception");
  } catch (const Error& e) {
    QVERIFY(std::string(e.what()).find("/nonexistent/rasor/stream") != std::string::npos);
  }
}

void TstSensors::stallDetector() {
  StallDetector d(2.0);
  d.reset(100.0);
  QVERIFY(!d.stalled(101.5));
  d.frame(101.9);
  QVERIFY(!d.stalled(103.8));
  QVERIFY(d.stalled(104.0));
  QVERIFY(!d.stalled(110.0));  // reported once per stall
  d.frame(110.1);              // the stream came back
  QVERIFY(!d.stalled(111.0));
  QVERIFY(d.stalled(112.2));
}

void TstSensors::openni2WithoutDeviceFailsClearly() {
  if (!OpenNI2Source::listDevices().empty()) QSKIP("an OpenNI2 device is connected");
  OpenNI2Source src;
  Collector c;
  c.attach(src);
  try {
    src.start();
    QFAIL("start() without a device must throw");
  } catch (const SensorError& e) {
    const std::string m = e.what();
    QVERIFY2(m.find("OpenNI2") != std::string::npos && m.find("no OpenNI2 device") != std::string::npos, m.c_str());
  }
  QVERIFY(!src.running());
  src.stop();  // harmless after a failed start
  QVERIFY(c.frames.empty());
  OpenNI2Source named("#3");
  try {
    named.start();
    QFAIL("no exception");
  } catch (const SensorError& e) {
    QVERIFY(std::string(e.what()).find("#3") != std::string::npos);
  }
}

void TstSensors::recorderWritesAScene() {
  QTemporaryDir dir;
  const std::string folder = (fs::path(dir.path().toStdString()) / "rec" / "take1").string();
  SceneRecorder rec(folder, "take one");
  for (int i = 0; i < 4; ++i) QVERIFY(rec.add(std::make_shared<const Scan>(taggedScan(i))));
  const Scene written = rec.finish();
  QCOMPARE(rec.written(), std::size_t(4));
  QCOMPARE(rec.dropped(), std::size_t(0));
  QVERIFY(!rec.add(std::make_shared<const Scan>(taggedScan(9))));  // finished
  QCOMPARE(written.scan_files.size(), std::size_t(4));
  for (const auto& e : fs::directory_iterator(folder))
    QVERIFY2(e.path().extension() != ".part", "a temporary file was left behind");

  const Scene back = openScene(folder);
  QCOMPARE(back.name, std::string("take one"));
  QCOMPARE(back.scanCount(), std::size_t(4));
  for (std::size_t i = 0; i < 4; ++i) {
    const Scan s = back.scan(i);
    QCOMPARE(tagOf(s), static_cast<int>(i));
    QVERIFY(s.organized());
    QCOMPARE(s.cloud->width, 8u);
  }
  // The recording replays like any scene.
  ReplaySource replay(folder);
  QCOMPARE(replay.frameCount(), std::size_t(4));
}

void TstSensors::recorderRefusesExistingScene() {
  QTemporaryDir dir;
  {
    SceneRecorder rec(dir.path().toStdString());
    rec.add(std::make_shared<const Scan>(taggedScan(1)));
  }  // the destructor finishes the recording
  QVERIFY(fs::exists(fs::path(dir.path().toStdString()) / "scene.json"));
  try {
    SceneRecorder again(dir.path().toStdString());
    QFAIL("no exception");
  } catch (const IoError& e) {
    QVERIFY(std::string(e.what()).find("scene.json") != std::string::npos);
  }
}

QTEST_APPLESS_MAIN(TstSensors)
#include "tst_sensors.moc"
