// Render tests: the main window on a real X server (xvfb, xcb platform). They check that the
// GL view really draws the segment colours and reacts to the mouse, compare the frames with the
// committed baselines in tests/render/baselines, and write the PNGs used for the README.
#include <QApplication>
#include <QDir>
#include <QElapsedTimer>
#include <QFileInfo>
#include <QMouseEvent>
#include <QSignalSpy>
#include <QSurfaceFormat>
#include <QWheelEvent>
#include <QtTest>

#include <algorithm>
#include <map>

#include <vtkRenderer.h>

#include "core/common/build_info.h"
#include "core/recognition/default_model.h"
#include "widgets/annotation_panel.h"

#include "common/synthetic_tabletop.h"
#include "common/testdata.h"
#include "widgets/cloud_view.h"
#include "widgets/main_window.h"

using namespace rasor;

namespace {

constexpr int kWaitMs = 60000;

/// Pixels per palette label found in the image (exact colours: no lighting, no multisampling).
std::map<std::uint32_t, int> paletteHistogram(const QImage& img, std::uint32_t max_label) {
  std::map<QRgb, std::uint32_t> palette;
  for (std::uint32_t l = 1; l <= max_label; ++l) palette[CloudView::labelColor(l).rgb() | 0xff000000u] = l;
  std::map<std::uint32_t, int> hist;
  for (int y = 0; y < img.height(); ++y) {
    const auto* line = reinterpret_cast<const QRgb*>(img.constScanLine(y));
    for (int x = 0; x < img.width(); ++x) {
      auto it = palette.find(line[x] | 0xff000000u);
      if (it != palette.end()) ++hist[it->second];
    }
  }
  return hist;
}

/// Labels whose colour covers at least `min_pixels`.
int coloursDrawn(const std::map<std::uint32_t, int>& hist, int min_pixels) {
  int n = 0;
  for (const auto& [label, count] : hist) n += count >= min_pixels ? 1 : 0;
  return n;
}

/// Fraction of pixels that differ from the top-left (background) pixel.
double foregroundFraction(const QImage& img) {
  const QRgb bg = img.pixel(0, 0);
  qint64 n = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) n += img.pixel(x, y) != bg;
  return static_cast<double>(n) / (static_cast<double>(img.width()) * img.height());
}

int differingPixels(const QImage& a, const QImage& b) {
  if (a.size() != b.size()) return a.width() * a.height();
  int n = 0;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) n += a.pixel(x, y) != b.pixel(x, y);
  return n;
}

/// A pixel differs when one of its channels is more than this many units away from the baseline:
/// llvmpipe renders the same frame identically on one machine, but its rounding may move an edge
/// by a pixel between Mesa builds.
constexpr int kChannelTolerance = 24;
/// Share of differing pixels still accepted: a moved edge, not a missing label or a wrong colour.
constexpr double kDifferingShare = 0.002;

/// Compares a rendered view with its committed baseline (tests/render/baselines/NAME.png). Under
/// `make screenshots` (RASOR_UPDATE_SCREENSHOTS) it rewrites the baseline instead; the suite
/// itself never touches the source tree. Returns an empty string on a match, else the reason,
/// with the paths of the actual image and of a difference image (differing pixels in red).
QString compareWithBaseline(const QImage& rendered, const QString& name) {
  const QString path = QString::fromStdString(rasor::sourceDir()) + "/tests/render/baselines/" + name + ".png";
  const QImage actual = rendered.convertToFormat(QImage::Format_RGB32);
  if (qEnvironmentVariableIsSet("RASOR_UPDATE_SCREENSHOTS")) {
    QDir().mkpath(QFileInfo(path).absolutePath());
    return actual.save(path, "PNG") ? QString() : "cannot write " + path;
  }
  const QImage ref = QImage(path).convertToFormat(QImage::Format_RGB32);
  if (ref.isNull()) return path + ": no baseline (make screenshots writes it)";
  const QString actual_path = QString::fromStdString(test::outputPath(name + "-actual.png"));
  if (actual.size() != ref.size()) {
    actual.save(actual_path);
    return QString("%1: rendered %2x%3, baseline %4x%5 (actual image: %6)")
        .arg(path)
        .arg(actual.width())
        .arg(actual.height())
        .arg(ref.width())
        .arg(ref.height())
        .arg(actual_path);
  }
  QImage diff(actual.size(), QImage::Format_RGB32);
  qint64 differing = 0;
  for (int y = 0; y < actual.height(); ++y) {
    const auto* a = reinterpret_cast<const QRgb*>(actual.constScanLine(y));
    const auto* b = reinterpret_cast<const QRgb*>(ref.constScanLine(y));
    auto* d = reinterpret_cast<QRgb*>(diff.scanLine(y));
    for (int x = 0; x < actual.width(); ++x) {
      const int delta = std::max({std::abs(qRed(a[x]) - qRed(b[x])), std::abs(qGreen(a[x]) - qGreen(b[x])),
                                  std::abs(qBlue(a[x]) - qBlue(b[x]))});
      const bool off = delta > kChannelTolerance;
      differing += off;
      const int grey = qGray(a[x]) / 3;  // the scene dimmed, so the red pixels stand out
      d[x] = off ? qRgb(255, 0, 0) : qRgb(grey, grey, grey);
    }
  }
  const qint64 pixels = static_cast<qint64>(actual.width()) * actual.height();
  if (differing <= static_cast<qint64>(kDifferingShare * static_cast<double>(pixels))) return QString();
  const QString diff_path = QString::fromStdString(test::outputPath(name + "-diff.png"));
  actual.save(actual_path);
  diff.save(diff_path);
  return QString("%1: %2 of %3 pixels differ by more than %4 per channel (at most %5 % may); difference image: %6, "
                 "actual image: %7 (make screenshots refreshes the baseline after an intended change)")
      .arg(path)
      .arg(differing)
      .arg(pixels)
      .arg(kChannelTolerance)
      .arg(100.0 * kDifferingShare)
      .arg(diff_path)
      .arg(actual_path);
}

#define RASOR_COMPARE_BASELINE(image, name)                          \
  do {                                                               \
    const QString why_ = compareWithBaseline((image), (name));       \
    QVERIFY2(why_.isEmpty(), qPrintable(why_));                      \
  } while (0)

void sendMouse(QWidget* w, QEvent::Type type, QPoint pos, Qt::MouseButton button, Qt::MouseButtons buttons) {
  QMouseEvent e(type, QPointF(pos), w->mapToGlobal(QPointF(pos)), button, buttons, Qt::NoModifier);
  QCoreApplication::sendEvent(w, &e);
}

}  // namespace

class TstRender : public QObject {
  Q_OBJECT

 private slots:
  void init();
  void cleanup() { window_.reset(); }

  void segmentColoursAreDrawn();
  void mouseMovesTheCamera();
  void realScanSegmentsAndDrawTime();
  void defaultSceneScreenshot();
  void drawTimeFor300kPoints();
  void viewIdlesWithoutChanges();
  void displayModeScreenshots();
  void clickPicksASegment();

 private:
  /// Opens (path non-empty) or sets the synthetic scan and waits for the first segmentation.
  void showAndSegment(const QString& path);

  std::unique_ptr<MainWindow> window_;
};

void TstRender::init() {
  window_ = std::make_unique<MainWindow>();
  window_->setErrorDialogsEnabled(false);
  window_->setAlgorithm("euclidean");  // the known answers below are the baseline's
  window_->resize(1200, 760);
  window_->show();
  QVERIFY(QTest::qWaitForWindowExposed(window_.get()));
  QTRY_VERIFY_WITH_TIMEOUT(window_->cloudView()->renderReady(), 10000);
}

void TstRender::showAndSegment(const QString& path) {
  QSignalSpy shown(window_.get(), &MainWindow::segmentationShown);
  if (path.isEmpty())
    window_->setScan(test::syntheticTabletop(), "synthetic tabletop");
  else
    QVERIFY2(window_->openPath(path), qPrintable(window_->lastError()));
  QVERIFY(shown.wait(kWaitMs));
  QVERIFY(window_->currentSegmentation());
  // Let the status bar re-layout for its new texts before anything grabs the window.
  QCoreApplication::sendPostedEvents();
}

void TstRender::segmentColoursAreDrawn() {
  showAndSegment(QString());
  QCOMPARE(window_->segmentCount(), 3);
  CloudView* view = window_->cloudView();
  const QImage img = view->grabImage();
  QVERIFY(!img.isNull());
  QVERIFY(img.width() > 400 && img.height() > 300);
  QVERIFY(img.save(QString::fromStdString(test::outputPath("render_segments.png"))));
  QVERIFY(window_->grab().save(QString::fromStdString(test::outputPath("render_segments_window.png"))));
  RASOR_COMPARE_BASELINE(img, "synthetic-segments");

  QVERIFY2(foregroundFraction(img) > 0.05, "the frame is (nearly) blank");
  const auto hist = paletteHistogram(img, 16);
  // The three boxes, each in its own palette colour, and no colour of a label that does not exist.
  QCOMPARE(coloursDrawn(hist, 300), 3);
  for (std::uint32_t l = 1; l <= 3; ++l) QVERIFY2(hist.count(l), qPrintable(QString("label %1 not drawn").arg(l)));
  for (std::uint32_t l = 4; l <= 16; ++l) QVERIFY(!hist.count(l) || hist.at(l) < 20);

  // RGB mode: the palette colours vanish, the scene stays.
  window_->setDisplayMode(MainWindow::DisplayMode::Rgb);
  const QImage rgb = view->grabImage();
  QVERIFY(rgb.save(QString::fromStdString(test::outputPath("render_rgb.png"))));
  RASOR_COMPARE_BASELINE(rgb, "synthetic-rgb");
  QCOMPARE(coloursDrawn(paletteHistogram(rgb, 16), 300), 0);
  QVERIFY(foregroundFraction(rgb) > 0.05);

  // Ground truth: objects 1..3 again in palette colours.
  window_->setDisplayMode(MainWindow::DisplayMode::GroundTruth);
  const QImage gt = view->grabImage();
  QVERIFY(gt.save(QString::fromStdString(test::outputPath("render_ground_truth.png"))));
  RASOR_COMPARE_BASELINE(gt, "synthetic-ground-truth");
  QCOMPARE(coloursDrawn(paletteHistogram(gt, 16), 300), 3);
}

void TstRender::mouseMovesTheCamera() {
  showAndSegment(QString());
  CloudView* view = window_->cloudView();
  const QImage start = view->grabImage();
  QVERIFY(!start.isNull());

  // Left drag rotates (trackball camera).
  const QPoint c = view->rect().center();
  sendMouse(view, QEvent::MouseButtonPress, c, Qt::LeftButton, Qt::LeftButton);
  for (int i = 1; i <= 10; ++i)
    sendMouse(view, QEvent::MouseMove, c + QPoint(12 * i, 4 * i), Qt::NoButton, Qt::LeftButton);
  sendMouse(view, QEvent::MouseButtonRelease, c + QPoint(120, 40), Qt::LeftButton, Qt::NoButton);
  const QImage rotated = view->grabImage();
  QVERIFY2(differingPixels(start, rotated) > start.width() * start.height() / 100, "drag did not rotate");
  RASOR_COMPARE_BASELINE(rotated, "synthetic-rotated");

  // Reset view returns to exactly the initial frame.
  view->resetCamera();
  const QImage reset = view->grabImage();
  QCOMPARE(differingPixels(start, reset), 0);

  // Wheel forward zooms in: the boxes cover more pixels.
  QWheelEvent wheel(QPointF(c), view->mapToGlobal(QPointF(c)), QPoint(), QPoint(0, 120 * 4), Qt::NoButton,
                    Qt::NoModifier, Qt::NoScrollPhase, false);
  QCoreApplication::sendEvent(view, &wheel);
  const QImage zoomed = view->grabImage();
  int before = 0, after = 0;
  for (const auto& [l, n] : paletteHistogram(start, 3)) before += n;
  for (const auto& [l, n] : paletteHistogram(zoomed, 3)) after += n;
  QVERIFY2(after > before * 1.2, qPrintable(QString("object pixels %1 -> %2").arg(before).arg(after)));

  // Point size: bigger points cover more pixels.
  view->resetCamera();
  view->setPointSize(1);
  const QImage small = view->grabImage();
  view->setPointSize(4);
  const QImage big = view->grabImage();
  QVERIFY(foregroundFraction(big) > foregroundFraction(small));
}

void TstRender::realScanSegmentsAndDrawTime() {
  RASOR_REQUIRE_DATA("mosd/learn/learn0.pcd");
  showAndSegment(QString::fromStdString(test::dataFile("mosd/learn/learn0.pcd")));
  CloudView* view = window_->cloudView();
  QCOMPARE(view->drawnPoints(), window_->currentScan()->validCount());
  qInfo("learn0: %zu valid points drawn, %d objects", view->drawnPoints(), window_->segmentCount());
  const QImage img = view->grabImage();
  QVERIFY(img.save(QString::fromStdString(test::outputPath("render_learn0_segments.png"))));
  QVERIFY(window_->grab().save(QString::fromStdString(test::outputPath("render_learn0_window.png"))));
  RASOR_COMPARE_BASELINE(img, "learn0-segments");
  QVERIFY(foregroundFraction(img) > 0.2);
  const int objects = window_->segmentCount();
  QVERIFY(objects >= 2);
  QVERIFY2(coloursDrawn(paletteHistogram(img, static_cast<std::uint32_t>(objects)), 100) >= 2,
           "segment colours missing in the learn0 frame");

  // Draw time of the whole cloud, including GPU work (glFinish) but not the read-back.
  view->setFinishEachFrame(true);
  double total = 0, best = 1e9;
  const int frames = 8;
  for (int i = 0; i < frames; ++i) {
    view->grabImage();
    total += view->lastRenderMs();
    best = std::min(best, view->lastRenderMs());
  }
  view->setFinishEachFrame(false);
  qInfo("draw time for %zu points at %dx%d: mean %.1f ms, best %.1f ms", view->drawnPoints(), img.width(),
        img.height(), total / frames, best);
  // Generous bound: interactive rotation must stay usable even on a software rasteriser.
  QVERIFY2(total / frames < 1000, "drawing the scan takes over a second");
}

void TstRender::defaultSceneScreenshot() {
  const QString scene = QString::fromStdString(rasor::sourceDir()) + "/scenes/tabletop/default.json";
  if (!QFileInfo::exists(scene)) QSKIP("scenes/tabletop/default.json does not exist yet");
  showAndSegment(scene);
  const QImage img = window_->cloudView()->grabImage();
  QVERIFY(window_->grab().save(QString::fromStdString(test::outputPath("screenshot.png"))));
  RASOR_COMPARE_BASELINE(img, "default-scene-euclidean");
  QVERIFY(foregroundFraction(img) > 0.2);
  QVERIFY2(window_->segmentCount() >= 3, qPrintable(QString("segments: %1").arg(window_->segmentCount())));
  QVERIFY(coloursDrawn(paletteHistogram(img, static_cast<std::uint32_t>(window_->segmentCount())), 200) >= 3);
  // The README's main picture, refreshed only on request (`make screenshots`): the window as
  // `make run` opens it, a shipped algorithm with the default model naming what it recognises
  // (this window only: every test function gets a fresh one).
  if (qEnvironmentVariableIsSet("RASOR_UPDATE_SCREENSHOTS")) {
    QVERIFY(window_->loadRecognitionModel(QString::fromStdString(defaultModelPath())));
    QSignalSpy shown(window_.get(), &MainWindow::segmentationShown);
    QVERIFY(window_->setAlgorithm(MainWindow::defaultAlgorithm()));
    QVERIFY(shown.wait(kWaitMs));
    QCoreApplication::sendPostedEvents();
    window_->cloudView()->grabImage();  // a GL frame with the labels before the window is grabbed
    QVERIFY(window_->grab().save(QString::fromStdString(rasor::sourceDir()) + "/resources/screenshots/main-window.png"));
  }
}

void TstRender::drawTimeFor300kPoints() {
  // A full 640x480 frame without holes: a wavy wall 1-1.6 m in front of the sensor.
  Scan scan;
  scan.cloud->width = 640;
  scan.cloud->height = 480;
  scan.cloud->resize(640 * 480);
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      PointT& p = (*scan.cloud)[static_cast<std::size_t>(v) * 640 + u];
      p.z = 1.3f + 0.3f * std::sin(u * 0.02f) * std::cos(v * 0.015f);
      p.x = (u - 319.5f) * p.z / 525.f;
      p.y = (v - 239.5f) * p.z / 525.f;
      p.r = static_cast<std::uint8_t>(u * 255 / 639);
      p.g = static_cast<std::uint8_t>(v * 255 / 479);
      p.b = 128;
      p.a = 255;
    }
  CloudView* view = window_->cloudView();
  view->setScan(scan);
  QCOMPARE(view->drawnPoints(), std::size_t(640 * 480));
  view->setFinishEachFrame(true);
  view->grabImage();  // first frame uploads the buffers
  const double upload = view->lastRenderMs();
  double total = 0, best = 1e9;
  const int frames = 8;
  for (int i = 0; i < frames; ++i) {
    view->grabImage();
    total += view->lastRenderMs();
    best = std::min(best, view->lastRenderMs());
  }
  // Colour-only update (labels) must not rebuild the geometry: time it against the first frame.
  std::vector<std::uint32_t> labels(scan.size());
  for (std::size_t i = 0; i < labels.size(); ++i) labels[i] = static_cast<std::uint32_t>(1 + (i % 640) / 80);
  QElapsedTimer t;
  t.start();
  QVERIFY(view->showLabels(labels));
  const QImage img = view->grabImage();
  const double relabel = static_cast<double>(t.nsecsElapsed()) / 1e6;
  view->setFinishEachFrame(false);
  QVERIFY(img.save(QString::fromStdString(test::outputPath("render_300k.png"))));
  QCOMPARE(coloursDrawn(paletteHistogram(img, 8), 1000), 8);
  qInfo("307200 points at %dx%d: first frame %.1f ms, redraw mean %.1f ms, best %.1f ms, relabel+frame %.1f ms",
        img.width(), img.height(), upload, total / frames, best, relabel);
  QVERIFY2(total / frames < 1000, "drawing 300k points takes over a second");
}

void TstRender::viewIdlesWithoutChanges() {
  showAndSegment(QString());
  CloudView* view = window_->cloudView();
  QTRY_VERIFY_WITH_TIMEOUT(view->framesRendered() > 0, 10000);
  // Nothing changes, so no frames may follow (a frame must not schedule the next one). This is
  // the absence of an event, so it needs a fixed observation window.
  QTest::qWait(300);
  const int frames = view->framesRendered();
  QTest::qWait(500);
  QCOMPARE(view->framesRendered(), frames);
  // A change schedules exactly the frames it needs.
  view->setPointSize(3);
  QTRY_VERIFY_WITH_TIMEOUT(view->framesRendered() > frames, 10000);
}



namespace {

/// Pixels whose colour is close to `c` (per channel within `tol`).
int pixelsNear(const QImage& img, QColor c, int tol) {
  int n = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      const QColor p = img.pixelColor(x, y);
      n += std::abs(p.red() - c.red()) <= tol && std::abs(p.green() - c.green()) <= tol &&
           std::abs(p.blue() - c.blue()) <= tol;
    }
  return n;
}

/// Centroid of the points with `label` in the segmentation (sensor frame).
QVector3D segmentCentroid(const Scan& scan, const std::vector<std::uint32_t>& labels, std::uint32_t label) {
  double x = 0, y = 0, z = 0;
  int n = 0;
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i] == label && std::isfinite((*scan.cloud)[i].z)) {
      x += (*scan.cloud)[i].x;
      y += (*scan.cloud)[i].y;
      z += (*scan.cloud)[i].z;
      ++n;
    }
  return n ? QVector3D(static_cast<float>(x / n), static_cast<float>(y / n), static_cast<float>(z / n)) : QVector3D();
}

/// Widget position (logical pixels) at which the view draws a 3-D point.
QPoint project(CloudView* view, const QVector3D& p) {
  vtkRenderer* r = view->renderer();
  r->SetWorldPoint(p.x(), p.y(), p.z(), 1.0);
  r->WorldToDisplay();
  const double* d = r->GetDisplayPoint();
  const qreal dpr = view->devicePixelRatioF();
  return QPoint(static_cast<int>(std::lround(d[0] / dpr)), static_cast<int>(std::lround(view->height() - 1 - d[1] / dpr)));
}

}  // namespace

void TstRender::displayModeScreenshots() {
  // The README's GUI pictures: the bundled tabletop scene segmented by Scene Interpretation, in
  // every display mode, with recognised-style names drawn at the segment centroids.
  const QString scene = QString::fromStdString(rasor::sourceDir()) + "/scenes/tabletop/default.json";
  if (!QFileInfo::exists(scene)) QSKIP("scenes/tabletop/default.json does not exist yet");
  QVERIFY(window_->setAlgorithm("sci"));
  showAndSegment(scene);
  const ScanPtr scan = window_->segmentedScan();
  const Segmentation& seg = *window_->currentSegmentation();
  QVERIFY(window_->segmentCount() >= 3);
  QList<QPair<QVector3D, QString>> labels;
  const QStringList names = {"first", "second", "third", "fourth", "fifth", "sixth"};
  for (std::uint32_t l = 1; l <= std::min<std::uint32_t>(static_cast<std::uint32_t>(seg.objectCount()), 6); ++l)
    labels.append({segmentCentroid(*scan, seg.labels, l), QString("object %1").arg(names[static_cast<int>(l) - 1])});
  window_->setTextLabels(labels);

  // The committed copies are refreshed only on request (`make screenshots`), so running the
  // suite never modifies the source tree.
  const bool update = qEnvironmentVariableIsSet("RASOR_UPDATE_SCREENSHOTS");
  const QString shots = QString::fromStdString(rasor::sourceDir()) + "/resources/screenshots";
  if (update) QDir().mkpath(shots);
  const std::pair<MainWindow::DisplayMode, const char*> modes[] = {
      {MainWindow::DisplayMode::Rgb, "rgb"},
      {MainWindow::DisplayMode::Segments, "segments"},
      {MainWindow::DisplayMode::GroundTruth, "ground-truth"},
      {MainWindow::DisplayMode::Diagnostics, "diagnostics"}};
  std::vector<QImage> views;
  for (const auto& [mode, name] : modes) {
    window_->setDisplayMode(mode);
    QCoreApplication::sendPostedEvents();
    const QImage view = window_->cloudView()->grabImage();
    QVERIFY(!view.isNull());
    const QImage win = window_->grab().toImage();
    QVERIFY(win.save(QString::fromStdString(test::outputPath(QString("gui_%1.png").arg(name)))));
    // Small copies for the README (committed): half size keeps them readable and light.
    // Half size keeps the committed files near 100 kB and the text still readable (Qt's 8-bit
    // conversion, tried for smaller files, uses a fixed palette that ruins the colours).
    const QImage small = win.scaledToWidth(std::min(win.width(), 640), Qt::SmoothTransformation);
    if (update) QVERIFY(small.save(shots + QString("/gui-%1.png").arg(name), "PNG"));
    QVERIFY2(foregroundFraction(view) > 0.2, name);
    RASOR_COMPARE_BASELINE(view, QString("default-scene-sci-%1").arg(name));
    // The names are drawn in white on dark boxes in every mode.
    QVERIFY2(pixelsNear(view, Qt::white, 10) > 200, qPrintable(QString("%1: no label text").arg(name)));
    views.push_back(view);
  }
  // Each mode looks different (except segments and ground truth, which coincide when the
  // segmentation is right); the diagnostics mode draws the support plane's hull in yellow.
  for (std::size_t a = 0; a < views.size(); ++a)
    for (std::size_t b = a + 1; b < views.size(); ++b)
      if (!(a == 1 && b == 2)) QVERIFY2(differingPixels(views[a], views[b]) > views[a].width() * views[a].height() / 50,
               qPrintable(QString("modes %1 and %2 look the same").arg(a).arg(b)));
  QVERIFY(!seg.diagnostics.planes.empty());
  QVERIFY2(pixelsNear(views[3], QColor(255, 230, 40), 30) > 100, "no hull outline in the diagnostics view");
  QVERIFY(pixelsNear(views[1], QColor(255, 230, 40), 30) < pixelsNear(views[3], QColor(255, 230, 40), 30));
}

void TstRender::clickPicksASegment() {
  showAndSegment(QString());
  CloudView* view = window_->cloudView();
  view->grabImage();  // a frame, so the camera and viewport are set up for picking
  const ScanPtr scan = window_->segmentedScan();
  const Segmentation& seg = *window_->currentSegmentation();
  AnnotationPanel* ann = window_->annotationPanel();
  ann->setPicking(true);
  QSignalSpy picked(view, &CloudView::pointPicked);
  // Click each box at its centroid's projection, right to left: the picks come in that order.
  for (std::uint32_t l : {3u, 1u}) {
    const QVector3D c = segmentCentroid(*scan, seg.labels, l);
    // The centroid of a box lies inside it; its front face is hit a little nearer the sensor.
    const QPoint pos = project(view, c);
    QVERIFY(view->rect().contains(pos));
    ann->setCurrentName(QString("box %1").arg(l));
    sendMouse(view, QEvent::MouseButtonPress, pos, Qt::LeftButton, Qt::LeftButton);
    sendMouse(view, QEvent::MouseButtonRelease, pos, Qt::LeftButton, Qt::NoButton);
    QCOMPARE(picked.count(), l == 3u ? 1 : 2);
    const int index = picked.last().at(0).toInt();
    QCOMPARE(seg.labels[static_cast<std::size_t>(index)], l);
  }
  QCOMPARE(ann->annotation(), (QStringList{"box 3", "box 1"}));
  // A drag rotates instead of picking.
  const QPoint c = view->rect().center();
  sendMouse(view, QEvent::MouseButtonPress, c, Qt::LeftButton, Qt::LeftButton);
  sendMouse(view, QEvent::MouseMove, c + QPoint(40, 0), Qt::NoButton, Qt::LeftButton);
  sendMouse(view, QEvent::MouseButtonRelease, c + QPoint(40, 0), Qt::LeftButton, Qt::NoButton);
  QCOMPARE(picked.count(), 2);
}

int main(int argc, char** argv) {
  // VTK needs a core-profile context; the default format must be set before the application.
  QSurfaceFormat::setDefaultFormat(CloudView::defaultFormat());
  QApplication app(argc, argv);
  TstRender tc;
  QTEST_SET_MAIN_SOURCE_PATH
  return QTest::qExec(&tc, argc, argv);
}

#include "tst_render.moc"
