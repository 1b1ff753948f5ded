#include "widgets/cloud_view.h"

#include <QGuiApplication>
#include <QKeyEvent>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOffscreenSurface>
#include <QOpenGLExtraFunctions>
#include <QOpenGLFunctions>
#include <QScreen>
#include <QWheelEvent>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/common/math.h"

#include <vtkActor.h>
#include <vtkCoordinate.h>
#include <vtkPointPicker.h>
#include <vtkPolyLine.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCommand.h>
#include <vtkFloatArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkIdTypeArray.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkOpenGLFramebufferObject.h>
#include <vtkOpenGLState.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>

namespace rasor {

namespace {

/// Half the field of view of a Kinect v1 (fx = fy = 525, 640x480), as tangents.
constexpr double kKinectTanHalfV = 240.0 / 525.0;
constexpr double kKinectTanHalfH = 320.0 / 525.0;

/// Vertical view angle (deg) that shows the Kinect's whole frustum in a view of this aspect.
double kinectViewAngle(double aspect) {
  const double t = aspect > 0 ? std::max(kKinectTanHalfV, kKinectTanHalfH / aspect) : kKinectTanHalfV;
  return 2.0 * std::atan(t) * 180.0 / kPi;
}

std::uint8_t dimGrey(const std::uint8_t* rgb) {
  // Unlabelled points keep their shading as a dim grey so that the saturated segment colours
  // stand out but the scene stays readable.
  const double lum = 0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2];
  return static_cast<std::uint8_t>(25.0 + 0.35 * lum);
}

}  // namespace

CloudView::CloudView(QWidget* parent) : QOpenGLWidget(parent) {
  setFocusPolicy(Qt::StrongFocus);
  setUpdateBehavior(QOpenGLWidget::NoPartialUpdate);
  setMinimumSize(160, 120);

  window_ = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
  // The context belongs to Qt; VTK must neither create nor destroy it, and it may only render
  // once initializeGL has made the context available.
  window_->SetOwnContext(false);
  window_->SetReadyForRendering(false);
  // VTK renders into its own framebuffer; paintGL copies it into the widget's framebuffer.
  window_->SetFrameBlitModeToNoBlit();
  // VTK's default 8x MSAA makes frames about five times slower under llvmpipe (measured) and
  // gains nothing for points.
  window_->SetMultiSamples(0);

  renderer_ = vtkSmartPointer<vtkRenderer>::New();
  renderer_->SetBackground(0.08, 0.08, 0.10);
  window_->AddRenderer(renderer_);

  window_observer_ = vtkSmartPointer<vtkCallbackCommand>::New();
  window_observer_->SetCallback(&CloudView::onRenderWindowEvent);
  window_observer_->SetClientData(this);
  window_->AddObserver(vtkCommand::WindowMakeCurrentEvent, window_observer_);
  window_->AddObserver(vtkCommand::WindowIsCurrentEvent, window_observer_);
  window_->AddObserver(vtkCommand::WindowFrameEvent, window_observer_);

  interactor_ = vtkSmartPointer<vtkGenericRenderWindowInteractor>::New();
  interactor_->SetRenderWindow(window_);
  auto style = vtkSmartPointer<vtkInteractorStyleTrackballCamera>::New();
  interactor_->SetInteractorStyle(style);
  // Interactor styles call Render() on every mouse move; rendering only in paintGL lets Qt
  // coalesce those requests into one frame per display refresh.
  interactor_->EnableRenderOff();
  render_observer_ = vtkSmartPointer<vtkCallbackCommand>::New();
  render_observer_->SetCallback(&CloudView::onRenderWindowEvent);
  render_observer_->SetClientData(this);
  interactor_->AddObserver(vtkCommand::RenderEvent, render_observer_);
  interactor_->Initialize();

  poly_ = vtkSmartPointer<vtkPolyData>::New();
  colors_ = vtkSmartPointer<vtkUnsignedCharArray>::New();
  colors_->SetName("colors");
  colors_->SetNumberOfComponents(3);
  mapper_ = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper_->SetInputData(poly_);
  mapper_->SetColorModeToDirectScalars();
  mapper_->SetScalarModeToUsePointData();
  mapper_->ScalarVisibilityOn();
  actor_ = vtkSmartPointer<vtkActor>::New();
  actor_->SetMapper(mapper_);
  // Colours are measured sensor colours or palette colours: no shading.
  actor_->GetProperty()->LightingOff();
  actor_->GetProperty()->SetPointSize(point_size_);
  actor_->VisibilityOff();
  renderer_->AddActor(actor_);

  lines_actor_ = vtkSmartPointer<vtkActor>::New();
  auto lines_mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  lines_mapper->SetInputData(vtkSmartPointer<vtkPolyData>::New());
  lines_actor_->SetMapper(lines_mapper);
  lines_actor_->GetProperty()->LightingOff();
  lines_actor_->GetProperty()->SetLineWidth(2.0f);
  lines_actor_->VisibilityOff();
  overlay_renderer_ = vtkSmartPointer<vtkRenderer>::New();
  overlay_renderer_->SetLayer(1);
  overlay_renderer_->SetActiveCamera(renderer_->GetActiveCamera());
  overlay_renderer_->InteractiveOff();
  window_->SetNumberOfLayers(2);
  window_->AddRenderer(overlay_renderer_);
  overlay_renderer_->AddActor(lines_actor_);

  overlay_actor_ = vtkSmartPointer<vtkTextActor>::New();
  overlay_actor_->GetTextProperty()->SetFontSize(15);
  overlay_actor_->GetTextProperty()->SetColor(1, 1, 1);
  overlay_actor_->GetTextProperty()->SetVerticalJustificationToTop();
  overlay_actor_->GetTextProperty()->ShadowOn();
  overlay_actor_->SetTextScaleModeToNone();
  overlay_actor_->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  overlay_actor_->SetPosition(0.01, 0.98);
  overlay_actor_->VisibilityOff();
  renderer_->AddActor2D(overlay_actor_);
  resetCamera();
}

CloudView::~CloudView() {
  QObject::disconnect(context_release_);
  makeCurrent();
  releaseGl();
  doneCurrent();
  window_->RemoveObserver(window_observer_);
  interactor_->RemoveObserver(render_observer_);
}

vtkRenderer* CloudView::renderer() const { return renderer_; }
vtkGenericOpenGLRenderWindow* CloudView::renderWindow() const { return window_; }
vtkGenericRenderWindowInteractor* CloudView::interactor() const { return interactor_; }

void CloudView::onRenderWindowEvent(vtkObject* caller, unsigned long event, void* client, void* call) {
  auto* self = static_cast<CloudView*>(client);
  switch (event) {
    case vtkCommand::WindowMakeCurrentEvent: {
      // QOpenGLWidget::makeCurrent() would also rebind the widget's framebuffer behind the
      // back of VTK's state cache, and VTK would then attach its buffers to Qt's framebuffer.
      QOpenGLContext* ctx = self->context();
      if (ctx && QOpenGLContext::currentContext() != ctx) ctx->makeCurrent(ctx->surface());
      break;
    }
    case vtkCommand::WindowIsCurrentEvent: {
      auto* ctx = QOpenGLContext::currentContext();
      *static_cast<bool*>(call) = ctx && ctx == self->context();
      break;
    }
    case vtkCommand::WindowFrameEvent:
    case vtkCommand::RenderEvent:
      // Frames are produced in paintGL; anything else that wants a frame just schedules one.
      // The frame event of paintGL's own render must not, or the view would repaint forever.
      if (!self->in_paint_) self->update();
      break;
    default:
      break;
  }
}

void CloudView::initializeGL() {
  // Qt leaves its own GL state behind; VTK's state cache must start from the real state.
  window_->GetState()->Reset();
  window_->SetReadyForRendering(true);
  window_->OpenGLInitContext();
  window_->GetState()->vtkglDepthFunc(GL_LEQUAL);
  ready_ = true;
  QObject::disconnect(context_release_);
  context_release_ = connect(context(), &QOpenGLContext::aboutToBeDestroyed, this, [this] {
    makeCurrent();
    releaseGl();
    doneCurrent();
  }, Qt::DirectConnection);
  resizeGL(width(), height());
}

void CloudView::releaseGl() {
  if (!ready_) return;
  window_->Finalize();
  window_->SetReadyForRendering(false);
  ready_ = false;
}

void CloudView::resizeGL(int, int) {
  const qreal dpr = devicePixelRatioF();
  const int w = std::max(1, static_cast<int>(std::lround(width() * dpr)));
  const int h = std::max(1, static_cast<int>(std::lround(height() * dpr)));
  interactor_->UpdateSize(w, h);  // also resizes the render window
  if (const QScreen* s = screen()) {
    const QSize ss = s->size() * dpr;
    window_->SetScreenSize(ss.width(), ss.height());
  }
  window_->SetDPI(static_cast<int>(std::lround(72 * dpr)));
  // Until the user moves the camera, keep the whole sensor frustum in view at any aspect.
  if (camera_at_reset_) renderer_->GetActiveCamera()->SetViewAngle(kinectViewAngle(static_cast<double>(w) / h));
}

void CloudView::paintGL() {
  if (!ready_) return;
  const auto t0 = std::chrono::steady_clock::now();
  in_paint_ = true;
  vtkOpenGLState* state = window_->GetState();
  state->Reset();
  state->Push();
  state->vtkglDepthFunc(GL_LEQUAL);
  window_->Render();

  // Rendering may have made another context current (e.g. progress callbacks); the blit needs ours.
  makeCurrent();
  QOpenGLExtraFunctions* f = context()->extraFunctions();
  const qreal dpr = devicePixelRatioF();
  const int w = static_cast<int>(std::lround(width() * dpr));
  const int h = static_cast<int>(std::lround(height() * dpr));
  f->glBindFramebuffer(GL_DRAW_FRAMEBUFFER, defaultFramebufferObject());
  const GLenum buffers[1] = {GL_COLOR_ATTACHMENT0};
  f->glDrawBuffers(1, buffers);
  const bool scissor = f->glIsEnabled(GL_SCISSOR_TEST);
  if (scissor) {
    state->vtkglDisable(GL_SCISSOR_TEST);
    f->glDisable(GL_SCISSOR_TEST);
  }
  if (vtkOpenGLFramebufferObject* fbo = window_->GetRenderFramebuffer()) {
    const int* src = fbo->GetLastSize();
    window_->BlitDisplayFramebuffer(0, 0, 0, src[0], src[1], 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  // An alpha below 1 would let the desktop shine through with some compositors (Mesa).
  GLboolean mask[4];
  f->glGetBooleanv(GL_COLOR_WRITEMASK, mask);
  GLfloat clear[4];
  f->glGetFloatv(GL_COLOR_CLEAR_VALUE, clear);
  f->glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_TRUE);
  f->glClearColor(0.f, 0.f, 0.f, 1.f);
  f->glClear(GL_COLOR_BUFFER_BIT);
  f->glColorMask(mask[0], mask[1], mask[2], mask[3]);
  f->glClearColor(clear[0], clear[1], clear[2], clear[3]);
  if (scissor) {
    state->vtkglEnable(GL_SCISSOR_TEST);
    f->glEnable(GL_SCISSOR_TEST);
  }
  state->Pop();
  in_paint_ = false;
  if (finish_each_frame_) f->glFinish();
  last_render_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ++frames_;
  emit frameRendered(last_render_ms_);
}

// --- content -----------------------------------------------------------------------------------

void CloudView::setScan(const Scan& scan, bool reset_camera, std::size_t max_points) {
  const auto t0 = std::chrono::steady_clock::now();
  const Cloud& cloud = *scan.cloud;
  std::size_t stride = 1;
  if (max_points > 0 && cloud.size() > max_points) {
    // Finite points estimated from every 7th point: a full count would read the whole frame
    // on the GUI thread only to choose k.
    std::size_t sampled = 0;
    for (std::size_t i = 0; i < cloud.size(); i += 7) sampled += std::isfinite(cloud[i].z) ? 1 : 0;
    const std::size_t valid = sampled * 7;
    while (valid / (stride * stride) > max_points) ++stride;
  }
  stride_ = stride;
  const bool grid = stride > 1 && cloud.height > 1;
  input_index_.clear();
  input_index_.reserve(cloud.size() / (stride * stride) + 1);
  std::size_t in_front = 0;
  const auto take = [&](std::size_t i) {
    const PointT& p = cloud[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return;
    input_index_.push_back(static_cast<int>(i));
    in_front += p.z > 0 ? 1 : 0;
  };
  // Thinned frames visit only the sampled pixels: the GUI thread reads 1/k² of the frame.
  if (grid) {
    for (std::size_t r = 0; r < cloud.height; r += stride)
      for (std::size_t c = 0; c < cloud.width; c += stride) take(r * cloud.width + c);
  } else {
    const std::size_t step = stride * stride;
    for (std::size_t i = 0; i < cloud.size(); i += step) take(i);
  }
  const vtkIdType n = static_cast<vtkIdType>(input_index_.size());

  auto coords = vtkSmartPointer<vtkFloatArray>::New();
  coords->SetNumberOfComponents(3);
  coords->SetNumberOfTuples(n);
  float* xyz = coords->GetPointer(0);
  rgb_.resize(static_cast<std::size_t>(n) * 3);
  for (vtkIdType k = 0; k < n; ++k) {
    const PointT& p = cloud[static_cast<std::size_t>(input_index_[k])];
    xyz[3 * k] = p.x;
    xyz[3 * k + 1] = p.y;
    xyz[3 * k + 2] = p.z;
    rgb_[3 * k] = p.r;
    rgb_[3 * k + 1] = p.g;
    rgb_[3 * k + 2] = p.b;
  }
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetData(coords);

  // One vertex cell per point, built directly as offset/connectivity arrays; a stream frame
  // with as many points reuses them, so only coordinates and colours are uploaded again.
  if (!verts_ || verts_->GetNumberOfCells() != n) {
    auto offsets = vtkSmartPointer<vtkIdTypeArray>::New();
    offsets->SetNumberOfTuples(n + 1);
    auto connectivity = vtkSmartPointer<vtkIdTypeArray>::New();
    connectivity->SetNumberOfTuples(n);
    vtkIdType* off = offsets->GetPointer(0);
    vtkIdType* con = connectivity->GetPointer(0);
    for (vtkIdType k = 0; k < n; ++k) {
      off[k] = k;
      con[k] = k;
    }
    off[n] = n;
    verts_ = vtkSmartPointer<vtkCellArray>::New();
    verts_->SetData(offsets, connectivity);
  }
  vtkCellArray* verts = verts_;

  colors_->SetNumberOfTuples(n);
  poly_->Initialize();
  poly_->SetPoints(points);
  poly_->SetVerts(verts);
  poly_->GetPointData()->SetScalars(colors_);

  scan_size_ = cloud.size();
  // A sensor-frame scan lies in front of the origin; other clouds (models, PLY meshes) get framed.
  sensor_frame_ = n > 0 && in_front >= static_cast<std::size_t>(0.9 * static_cast<double>(n));
  const bool first = !has_scan_;
  has_scan_ = true;
  actor_->SetVisibility(n > 0);
  applyRgb();
  if (reset_camera || first) resetCamera();
  ++uploads_;
  ++scan_serial_;
  update();
  last_upload_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void CloudView::clear() {
  ++scan_serial_;
  stride_ = 1;
  poly_->Initialize();
  input_index_.clear();
  rgb_.clear();
  scan_size_ = 0;
  has_scan_ = false;
  showing_labels_ = false;
  actor_->VisibilityOff();
  update();
}

void CloudView::applyRgb() {
  const vtkIdType n = static_cast<vtkIdType>(input_index_.size());
  if (colors_->GetNumberOfTuples() != n) colors_->SetNumberOfTuples(n);
  if (n > 0) std::copy(rgb_.begin(), rgb_.end(), colors_->GetPointer(0));
  showing_labels_ = false;
  colorsChanged();
}

void CloudView::showRgb() { applyRgb(); }

bool CloudView::showLabels(const std::vector<std::uint32_t>& labels) {
  if (labels.size() != scan_size_) {
    applyRgb();
    return false;
  }
  const vtkIdType n = static_cast<vtkIdType>(input_index_.size());
  std::uint8_t* out = n > 0 ? colors_->GetPointer(0) : nullptr;
  // Palette lookups are cached per label: scans have few labels but many points.
  std::vector<QRgb> cache;
  for (vtkIdType k = 0; k < n; ++k) {
    const std::uint32_t label = labels[static_cast<std::size_t>(input_index_[k])];
    std::uint8_t* c = out + 3 * k;
    if (label == 0) {
      c[0] = c[1] = c[2] = dimGrey(&rgb_[3 * k]);
      continue;
    }
    if (label >= cache.size()) {
      const std::size_t old = cache.size();
      cache.resize(std::max<std::size_t>(label + 1, cache.size() * 2), 0);
      for (std::size_t l = std::max<std::size_t>(old, 1); l < cache.size(); ++l)
        cache[l] = labelColor(static_cast<std::uint32_t>(l)).rgb();
    }
    const QRgb rgb = cache[label];
    c[0] = static_cast<std::uint8_t>(qRed(rgb));
    c[1] = static_cast<std::uint8_t>(qGreen(rgb));
    c[2] = static_cast<std::uint8_t>(qBlue(rgb));
  }
  showing_labels_ = true;
  colorsChanged();
  return true;
}

void CloudView::colorsChanged() {
  ++uploads_;
  // Only the colour array's time stamp moves, so VTK re-uploads colours and keeps the index buffer.
  colors_->Modified();
  update();
}

bool CloudView::openGlAvailable() {
  static const bool available = [] {
    QOpenGLContext probe;
    probe.setFormat(QSurfaceFormat::defaultFormat());
    return probe.create();
  }();
  return available;
}

bool CloudView::softwareRenderer() {
  static const bool software = [] {
    if (!openGlAvailable()) return false;
    QOpenGLContext ctx;
    ctx.setFormat(QSurfaceFormat::defaultFormat());
    QOffscreenSurface surface;
    surface.setFormat(ctx.format());
    surface.create();
    if (!ctx.create() || !ctx.makeCurrent(&surface)) return false;
    const auto* r = reinterpret_cast<const char*>(ctx.functions()->glGetString(GL_RENDERER));
    const QString name = QString::fromLatin1(r ? r : "").toLower();
    ctx.doneCurrent();
    return name.contains("llvmpipe") || name.contains("softpipe") || name.contains("swrast") || name.contains("software");
  }();
  return software;
}

QSurfaceFormat CloudView::defaultFormat() {
  QSurfaceFormat fmt;
  fmt.setRenderableType(QSurfaceFormat::OpenGL);
  fmt.setVersion(3, 2);
  fmt.setProfile(QSurfaceFormat::CoreProfile);
  fmt.setSwapBehavior(QSurfaceFormat::DoubleBuffer);
  fmt.setRedBufferSize(8);
  fmt.setGreenBufferSize(8);
  fmt.setBlueBufferSize(8);
  fmt.setAlphaBufferSize(8);
  fmt.setDepthBufferSize(24);
  fmt.setStencilBufferSize(0);
  // VTK renders into its own framebuffer; samples in Qt's context would only cost time.
  fmt.setSamples(0);
  return fmt;
}

QColor CloudView::labelColor(std::uint32_t label) {
  if (label == 0) return QColor(90, 90, 90);
  // Golden-ratio hue steps keep consecutive labels far apart on the colour wheel; saturation and
  // value alternate slowly so that labels sharing a hue after many steps still differ.
  const double hue = std::fmod(0.02 + 0.6180339887498949 * static_cast<double>(label - 1), 1.0);
  const double sat = ((label - 1) / 5) % 2 ? 0.78 : 1.0;
  const double val = ((label - 1) / 3) % 2 ? 0.82 : 1.0;
  return QColor::fromHsvF(static_cast<float>(hue), static_cast<float>(sat), static_cast<float>(val));
}

void CloudView::setPointSize(double pixels) {
  point_size_ = std::clamp(pixels, 1.0, 20.0);
  actor_->GetProperty()->SetPointSize(static_cast<float>(point_size_));
  update();
}

void CloudView::setBackground(double r, double g, double b) {
  renderer_->SetBackground(r, g, b);
  update();
}

void CloudView::resetCamera() {
  vtkCamera* cam = renderer_->GetActiveCamera();
  cam->SetViewAngle(kinectViewAngle(height() > 0 ? static_cast<double>(width()) / height() : 4.0 / 3.0));
  camera_at_reset_ = true;
  cam->SetPosition(0, 0, 0);
  cam->SetFocalPoint(0, 0, 1);
  cam->SetViewUp(0, -1, 0);
  if (has_scan_ && !sensor_frame_ && !input_index_.empty()) {
    // Keeps the viewing direction and backs the camera off until the whole cloud is visible.
    renderer_->ResetCamera();
  } else if (has_scan_ && !input_index_.empty()) {
    // Rotation should pivot about the scene, not the sensor: put the focal point straight
    // ahead at the middle of the cloud's depth range.
    double b[6];
    poly_->GetBounds(b);
    const double zc = std::max(0.1, 0.5 * (b[4] + b[5]));
    cam->SetFocalPoint(0, 0, zc);
  }
  renderer_->ResetCameraClippingRange();
  update();
}

// --- overlays ----------------------------------------------------------------------------------

void CloudView::setTextLabels(const std::vector<TextLabel>& labels) {
  const auto same = [](const TextLabel& a, const TextLabel& b) { return a.position == b.position && a.text == b.text; };
  if (labels.size() == shown_labels_.size() && std::equal(labels.begin(), labels.end(), shown_labels_.begin(), same))
    return;
  shown_labels_ = labels;
  ++uploads_;
  for (auto& a : text_actors_) renderer_->RemoveActor2D(a);
  text_actors_.clear();
  for (const TextLabel& l : labels) {
    // A 2-D actor anchored at a world position: drawn after the 3-D scene, so a label at a
    // segment's centroid (inside the cloud) is never hidden by the segment's own points.
    auto a = vtkSmartPointer<vtkTextActor>::New();
    a->SetInput(l.text.toUtf8().constData());
    a->GetPositionCoordinate()->SetCoordinateSystemToWorld();
    a->GetPositionCoordinate()->SetValue(l.position.x(), l.position.y(), l.position.z());
    vtkTextProperty* tp = a->GetTextProperty();
    tp->SetFontSize(17);
    tp->BoldOn();
    tp->SetColor(1, 1, 1);
    tp->SetJustificationToCentered();
    tp->SetVerticalJustificationToCentered();
    // White on a translucent dark box stays readable over bright and dark points alike.
    tp->SetBackgroundColor(0, 0, 0);
    tp->SetBackgroundOpacity(0.6);
    tp->FrameOff();
    renderer_->AddActor2D(a);
    text_actors_.push_back(a);
  }
  update();
}

QStringList CloudView::textLabels() const {
  QStringList out;
  for (const auto& a : text_actors_) out << QString::fromUtf8(a->GetInput());
  return out;
}

void CloudView::setPolylines(const std::vector<std::vector<QVector3D>>& rings, const QColor& color) {
  if (rings_set_ && rings == shown_rings_ && (rings.empty() || color == shown_ring_color_)) return;
  rings_set_ = true;
  shown_rings_ = rings;
  shown_ring_color_ = color;
  ++uploads_;
  auto points = vtkSmartPointer<vtkPoints>::New();
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  polyline_count_ = 0;
  for (const auto& ring : rings) {
    if (ring.size() < 2) continue;
    const vtkIdType first = points->GetNumberOfPoints();
    for (const QVector3D& p : ring) points->InsertNextPoint(p.x(), p.y(), p.z());
    cells->InsertNextCell(static_cast<vtkIdType>(ring.size() + 1));
    for (std::size_t k = 0; k < ring.size(); ++k) cells->InsertCellPoint(first + static_cast<vtkIdType>(k));
    cells->InsertCellPoint(first);  // closed
    ++polyline_count_;
  }
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetLines(cells);
  vtkMapper* mapper = lines_actor_->GetMapper();
  static_cast<vtkPolyDataMapper*>(mapper)->SetInputData(poly);
  lines_actor_->GetProperty()->SetColor(color.redF(), color.greenF(), color.blueF());
  lines_actor_->SetVisibility(polyline_count_ > 0);
  update();
}

void CloudView::setOverlayText(const QString& text) {
  if (text == overlay_text_ && overlay_actor_->GetVisibility() == !text.isEmpty()) return;
  ++uploads_;
  overlay_text_ = text;
  overlay_actor_->SetInput(text.toUtf8().constData());
  overlay_actor_->SetVisibility(!text.isEmpty());
  update();
}

int CloudView::pickPoint(const QPoint& pos) {
  if (!ready_ || !has_scan_ || input_index_.empty()) return -1;
  const qreal dpr = devicePixelRatioF();
  const double x = pos.x() * dpr, y = (height() - 1 - pos.y()) * dpr;
  auto picker = vtkSmartPointer<vtkPointPicker>::New();
  // About 6 px on a 1000 px wide view: points are sparse at their edges.
  picker->SetTolerance(0.006);
  picker->PickFromListOn();
  picker->AddPickList(actor_);
  makeCurrent();
  if (!picker->Pick(x, y, 0, renderer_)) return -1;
  const vtkIdType id = picker->GetPointId();
  if (id < 0 || static_cast<std::size_t>(id) >= input_index_.size()) return -1;
  return input_index_[static_cast<std::size_t>(id)];
}

// --- images ------------------------------------------------------------------------------------

QImage CloudView::grabImage() {
  if (!ready_) return QImage();
  return grabFramebuffer().convertToFormat(QImage::Format_RGB32);
}

bool CloudView::saveImage(const QString& path) {
  const QImage img = grabImage();
  return !img.isNull() && img.save(path, "PNG");
}

// --- interaction -------------------------------------------------------------------------------

void CloudView::setEventPosition(const QPointF& pos, Qt::KeyboardModifiers mods, int repeat) {
  const qreal dpr = devicePixelRatioF();
  interactor_->SetEventInformationFlipY(static_cast<int>(std::lround(pos.x() * dpr)),
                                        static_cast<int>(std::lround(pos.y() * dpr)),
                                        mods.testFlag(Qt::ControlModifier) ? 1 : 0,
                                        mods.testFlag(Qt::ShiftModifier) ? 1 : 0, 0, repeat);
  interactor_->SetAltKey(mods.testFlag(Qt::AltModifier) ? 1 : 0);
}

namespace {
unsigned long pressEventFor(Qt::MouseButton b) {
  switch (b) {
    case Qt::LeftButton: return vtkCommand::LeftButtonPressEvent;
    case Qt::MiddleButton: return vtkCommand::MiddleButtonPressEvent;
    case Qt::RightButton: return vtkCommand::RightButtonPressEvent;
    default: return vtkCommand::NoEvent;
  }
}
unsigned long releaseEventFor(Qt::MouseButton b) {
  switch (b) {
    case Qt::LeftButton: return vtkCommand::LeftButtonReleaseEvent;
    case Qt::MiddleButton: return vtkCommand::MiddleButtonReleaseEvent;
    case Qt::RightButton: return vtkCommand::RightButtonReleaseEvent;
    default: return vtkCommand::NoEvent;
  }
}
}  // namespace

void CloudView::mousePressEvent(QMouseEvent* e) {
  camera_at_reset_ = false;
  press_left_ = e->button() == Qt::LeftButton;
  press_pos_ = e->position().toPoint();
  const unsigned long ev = pressEventFor(e->button());
  if (ev == vtkCommand::NoEvent) return QOpenGLWidget::mousePressEvent(e);
  setEventPosition(e->position(), e->modifiers());
  interactor_->InvokeEvent(ev, e);
  e->accept();
}

void CloudView::mouseDoubleClickEvent(QMouseEvent* e) {
  camera_at_reset_ = false;
  const unsigned long ev = pressEventFor(e->button());
  if (ev == vtkCommand::NoEvent) return QOpenGLWidget::mouseDoubleClickEvent(e);
  setEventPosition(e->position(), e->modifiers(), 1);
  interactor_->InvokeEvent(ev, e);
  e->accept();
}

void CloudView::mouseReleaseEvent(QMouseEvent* e) {
  const unsigned long ev = releaseEventFor(e->button());
  if (ev == vtkCommand::NoEvent) return QOpenGLWidget::mouseReleaseEvent(e);
  setEventPosition(e->position(), e->modifiers());
  interactor_->InvokeEvent(ev, e);
  e->accept();
  // A left click that did not drag (which would rotate) picks the point under the cursor.
  if (press_left_ && e->button() == Qt::LeftButton && (e->position().toPoint() - press_pos_).manhattanLength() <= 3) {
    const int index = pickPoint(e->position().toPoint());
    if (index >= 0) emit pointPicked(index);
  }
  press_left_ = false;
}

void CloudView::mouseMoveEvent(QMouseEvent* e) {
  setEventPosition(e->position(), e->modifiers());
  interactor_->InvokeEvent(vtkCommand::MouseMoveEvent, e);
  e->accept();
}

void CloudView::wheelEvent(QWheelEvent* e) {
  camera_at_reset_ = false;
  // Touchpads deliver small deltas; one zoom step per accumulated notch (120 units). Done here
  // rather than by VTK's style, whose notch is 1.2x and which needs a rendered window.
  wheel_accum_ += e->angleDelta().y();
  vtkCamera* cam = renderer_->GetActiveCamera();
  bool moved = false;
  while (wheel_accum_ >= 120) {
    cam->Dolly(kWheelZoomPerNotch);
    wheel_accum_ -= 120;
    moved = true;
  }
  while (wheel_accum_ <= -120) {
    cam->Dolly(1.0 / kWheelZoomPerNotch);
    wheel_accum_ += 120;
    moved = true;
  }
  if (moved) {
    renderer_->ResetCameraClippingRange();
    update();
  }
  e->accept();
}

void CloudView::setPivot(const QVector3D& pivot) {
  vtkCamera* cam = renderer_->GetActiveCamera();
  cam->SetFocalPoint(pivot.x(), pivot.y(), pivot.z());
  cam->OrthogonalizeViewUp();
  renderer_->ResetCameraClippingRange();
  update();
}

void CloudView::pivotAtDepthOf(const QVector3D& point) {
  vtkCamera* cam = renderer_->GetActiveCamera();
  double pos[3], dir[3];
  cam->GetPosition(pos);
  cam->GetDirectionOfProjection(dir);
  const double depth = (point.x() - pos[0]) * dir[0] + (point.y() - pos[1]) * dir[1] + (point.z() - pos[2]) * dir[2];
  if (!(depth > 1e-3)) return;  // behind the camera: rotating about it would swing the view away
  // Only the focal distance changes, so the picture stays exactly as it is.
  cam->SetFocalPoint(pos[0] + dir[0] * depth, pos[1] + dir[1] * depth, pos[2] + dir[2] * depth);
  renderer_->ResetCameraClippingRange();
  update();
}

void CloudView::frameBox(const QVector3D& lo, const QVector3D& hi) {
  vtkCamera* cam = renderer_->GetActiveCamera();
  const QVector3D centre = (lo + hi) * 0.5f;
  const double radius = std::max(0.05, 0.5 * static_cast<double>((hi - lo).length()));
  double dir[3];
  cam->GetDirectionOfProjection(dir);
  const double half = 0.5 * cam->GetViewAngle() * 3.14159265358979323846 / 180.0;
  const double dist = radius / std::sin(std::max(0.05, half)) * 1.1;
  cam->SetFocalPoint(centre.x(), centre.y(), centre.z());
  cam->SetPosition(centre.x() - dir[0] * dist, centre.y() - dir[1] * dist, centre.z() - dir[2] * dist);
  camera_at_reset_ = false;
  renderer_->ResetCameraClippingRange();
  update();
}

QVector3D CloudView::focalPoint() const {
  double f[3];
  renderer_->GetActiveCamera()->GetFocalPoint(f);
  return QVector3D(static_cast<float>(f[0]), static_cast<float>(f[1]), static_cast<float>(f[2]));
}

double CloudView::cameraDistance() const { return renderer_->GetActiveCamera()->GetDistance(); }

void CloudView::keyPressEvent(QKeyEvent* e) {
  switch (e->key()) {
    case Qt::Key_R:
      resetCamera();
      return e->accept();
    case Qt::Key_Plus:
    case Qt::Key_Equal:
      setPointSize(point_size_ + 1);
      return e->accept();
    case Qt::Key_Minus:
      setPointSize(point_size_ - 1);
      return e->accept();
    default:
      break;
  }
  // Key presses reach VTK observers, but no CharEvent: the trackball style's character bindings
  // would quit ('q', 'e'), switch to stereo ('3') or reset the camera to VTK's own view ('r').
  const QByteArray text = e->text().toLatin1();
  const char code = text.isEmpty() ? 0 : text[0];
  interactor_->SetKeyEventInformation(e->modifiers().testFlag(Qt::ControlModifier) ? 1 : 0,
                                      e->modifiers().testFlag(Qt::ShiftModifier) ? 1 : 0, code,
                                      e->isAutoRepeat() ? 1 : 0, nullptr);
  interactor_->InvokeEvent(vtkCommand::KeyPressEvent, e);
  QOpenGLWidget::keyPressEvent(e);
}

void CloudView::keyReleaseEvent(QKeyEvent* e) {
  const QByteArray text = e->text().toLatin1();
  const char code = text.isEmpty() ? 0 : text[0];
  interactor_->SetKeyEventInformation(e->modifiers().testFlag(Qt::ControlModifier) ? 1 : 0,
                                      e->modifiers().testFlag(Qt::ShiftModifier) ? 1 : 0, code,
                                      e->isAutoRepeat() ? 1 : 0, nullptr);
  interactor_->InvokeEvent(vtkCommand::KeyReleaseEvent, e);
  QOpenGLWidget::keyReleaseEvent(e);
}

void CloudView::enterEvent(QEnterEvent* e) {
  setEventPosition(e->position(), QGuiApplication::keyboardModifiers());
  interactor_->InvokeEvent(vtkCommand::EnterEvent, e);
  QOpenGLWidget::enterEvent(e);
}

void CloudView::leaveEvent(QEvent* e) {
  interactor_->InvokeEvent(vtkCommand::LeaveEvent, e);
  QOpenGLWidget::leaveEvent(e);
}

}  // namespace rasor
