#pragma once
/// The 3-D point view: a Qt 6 QOpenGLWidget that hosts a vtkGenericOpenGLRenderWindow.
///
/// Debian's VTK Qt module is built against Qt 5, so RASOR cannot use QVTKOpenGLNativeWidget;
/// this class does the same job (VTK renders into its own framebuffer inside Qt's context, the
/// result is blitted into the widget's framebuffer in paintGL) with Qt 6 only.
#include <QImage>
#include <QOpenGLWidget>
#include <QSurfaceFormat>

#include <QPoint>
#include <QString>
#include <QStringList>
#include <QVector3D>

#include <cstdint>
#include <vector>

#include <vtkSmartPointer.h>

#include "core/io/scan.h"

class vtkActor;
class vtkActor2D;
class vtkTextActor;
class vtkCallbackCommand;
class vtkCellArray;
class vtkGenericOpenGLRenderWindow;
class vtkGenericRenderWindowInteractor;
class vtkObject;
class vtkPolyData;
class vtkPolyDataMapper;
class vtkRenderer;
class vtkUnsignedCharArray;

namespace rasor {

/// A text drawn at a 3-D position (sensor frame, metres), e.g. a recognised object name.
struct TextLabel {
  QVector3D position;
  QString text;
};

class CloudView : public QOpenGLWidget {
  Q_OBJECT

 public:
  explicit CloudView(QWidget* parent = nullptr);
  ~CloudView() override;

  /// Replaces the shown cloud (finite points only) and shows it in its RGB colours. The camera is
  /// reset when `reset_camera` is true (always for the first scan).
  /// With `max_points` > 0 and more finite points than that, only every k-th row and column
  /// (organized scans) or every k²-th point is drawn, the smallest k that fits: a software GPU
  /// (llvmpipe) draws a 640x480 stream frame in a quarter of the time (see softwareRenderer).
  /// Picking and label colours still map to the scan's own point indices.
  void setScan(const Scan& scan, bool reset_camera = true, std::size_t max_points = 0);
  /// Removes the cloud.
  void clear();

  /// Shows the points in their own RGB colours.
  void showRgb();
  /// Colours points by a per-input-point label (size must equal the scan's size, otherwise the
  /// view falls back to RGB and returns false). Label 0 is drawn as dimmed grey; labels >= 1 take
  /// stable palette colours (labelColor). Only the colour array is rewritten, not the geometry.
  bool showLabels(const std::vector<std::uint32_t>& labels);
  /// True while label colours are shown.
  bool showingLabels() const { return showing_labels_; }

  /// The QSurfaceFormat VTK's OpenGL2 backend needs (OpenGL 3.2 core, 24-bit depth, no
  /// multisampling in the context). Set it with QSurfaceFormat::setDefaultFormat before the
  /// QApplication is constructed.
  static QSurfaceFormat defaultFormat();

  /// True when the platform can create OpenGL contexts. Under QT_QPA_PLATFORM=offscreen it
  /// cannot, and Qt 6.4 crashes when a window containing a QOpenGLWidget is shown there, so
  /// callers keep the view out of visible windows in that case.
  static bool openGlAvailable();
  /// True when OpenGL is rendered on the CPU (Mesa llvmpipe / softpipe / swrast), probed once.
  static bool softwareRenderer();

  /// Palette colour of label >= 1 (fully saturated, distinct for neighbouring labels, the same
  /// label always the same colour). Label 0 returns the dim grey used for unlabelled points.
  static QColor labelColor(std::uint32_t label);

  /// Point size in screen pixels (1..20).
  void setPointSize(double pixels);
  double pointSize() const { return point_size_; }

  /// Camera as the Kinect saw the scan: at the sensor origin looking along +z with -y up, with
  /// a view angle that shows the Kinect's whole field of view (kept on resize until the user
  /// moves the camera). Clouds that do not lie in front of the origin are
  /// framed from behind along the same direction instead.
  void resetCamera();

  /// Camera zoom per wheel notch (1.1: ten notches are 2.6x, so a notch never jumps past objects).
  static constexpr double kWheelZoomPerNotch = 1.1;
  /// Points the camera at `pivot` (sensor frame, m) from where it is: rotation and zoom then
  /// centre on it (the objects, a picked point) instead of the middle of the whole cloud.
  void setPivot(const QVector3D& pivot);
  /// Moves the focal point along the view axis to the depth of `point` (sensor frame, m) without
  /// changing the picture: rotation and wheel steps then scale with the distance to it (the
  /// objects) instead of to the middle of the whole cloud. Ignored for points behind the camera.
  void pivotAtDepthOf(const QVector3D& point);
  /// Looks at the box [lo, hi] (sensor frame, m) from the current direction, near enough that
  /// it fills most of the view.
  void frameBox(const QVector3D& lo, const QVector3D& hi);
  QVector3D focalPoint() const;
  /// Distance from the camera to its focal point (m).
  double cameraDistance() const;

  /// Background colour (0..1 per channel).
  void setBackground(double r, double g, double b);

  /// Renders a frame into an image of the widget's size (device pixels). Returns a null image
  /// when the GL context does not exist yet (widget never shown, or offscreen platform).
  QImage grabImage();
  /// grabImage() written as PNG; false when there is no image or the file cannot be written.
  bool saveImage(const QString& path);

  /// True once the GL context exists and VTK initialised its OpenGL state in it.
  bool renderReady() const { return ready_; }
  /// Number of points drawn (finite points of the scan).
  std::size_t drawnPoints() const { return input_index_.size(); }
  /// True when the shown scan is drawn thinned (setScan with a point budget it exceeded).
  bool thinned() const { return stride_ > 1; }
  /// Wall-clock time of the last VTK render call in paintGL (ms), 0 before the first frame.
  double lastRenderMs() const { return last_render_ms_; }
  /// GUI-thread time of the last setScan (conversion into VTK arrays with the RGB colours, ms).
  double lastUploadMs() const { return last_upload_ms_; }
  /// Number of frames rendered so far.
  int framesRendered() const { return frames_; }
  /// Content changes handed to VTK so far (points, colours, text labels, polylines, overlay);
  /// setting what is already shown changes nothing and does not count.
  int contentUploads() const { return uploads_; }
  /// Bumped by every setScan and clear: colours computed for an older serial are gone.
  int scanSerial() const { return scan_serial_; }
  /// Calls glFinish after each frame so that lastRenderMs() includes the GPU work; for
  /// measurements only, since it stalls the pipeline.
  void setFinishEachFrame(bool on) { finish_each_frame_ = on; }

  /// Draws `labels` as white text on a dark box, centred on the projection of each position and
  /// drawn over the points (never hidden by them); replaces earlier labels. An empty list
  /// removes them.
  void setTextLabels(const std::vector<TextLabel>& labels);
  /// Number of text labels drawn.
  int textLabelCount() const { return static_cast<int>(text_actors_.size()); }
  /// Texts of the drawn labels, in the order given.
  QStringList textLabels() const;

  /// Draws closed polylines (e.g. plane hulls, sensor frame, metres) in `color`, 2 px wide, over
  /// the points; replaces earlier ones. An empty list removes them.
  void setPolylines(const std::vector<std::vector<QVector3D>>& rings, const QColor& color);
  /// Number of polylines drawn.
  int polylineCount() const { return polyline_count_; }
  /// A line of text in the view's top-left corner ("" removes it).
  void setOverlayText(const QString& text);
  QString overlayText() const { return overlay_text_; }

  /// Index into the scan of the drawn point nearest to the widget position (logical pixels),
  /// -1 when no point lies under it. Needs a rendered frame (renderReady()).
  int pickPoint(const QPoint& pos);

  /// For overlays (planes, hulls, text) added by other views of the same scene.
  vtkRenderer* renderer() const;
  vtkGenericOpenGLRenderWindow* renderWindow() const;
  vtkGenericRenderWindowInteractor* interactor() const;

  /// Requests a new frame (coalesced by Qt's update mechanism).
  void requestRender() { update(); }

 signals:
  /// Emitted after each rendered frame with the VTK render time (ms).
  void frameRendered(double ms);
  /// A left click without dragging hit a point: its index in the scan.
  void pointPicked(int scan_index);

 protected:
  void initializeGL() override;
  void resizeGL(int w, int h) override;
  void paintGL() override;

  void mousePressEvent(QMouseEvent* e) override;
  void mouseReleaseEvent(QMouseEvent* e) override;
  void mouseMoveEvent(QMouseEvent* e) override;
  void mouseDoubleClickEvent(QMouseEvent* e) override;
  void wheelEvent(QWheelEvent* e) override;
  void keyPressEvent(QKeyEvent* e) override;
  void keyReleaseEvent(QKeyEvent* e) override;
  void enterEvent(QEnterEvent* e) override;
  void leaveEvent(QEvent* e) override;

 private:
  static void onRenderWindowEvent(vtkObject* caller, unsigned long event, void* client, void* call);
  void releaseGl();
  void applyRgb();
  /// Sets the interactor's event position (device pixels, VTK's y-up convention) and modifiers.
  void setEventPosition(const QPointF& pos, Qt::KeyboardModifiers mods, int repeat = 0);
  void colorsChanged();

  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window_;
  vtkSmartPointer<vtkGenericRenderWindowInteractor> interactor_;
  vtkSmartPointer<vtkRenderer> renderer_;
  vtkSmartPointer<vtkPolyData> poly_;
  /// Vertex cells of the last cloud (reused while the point count stays).
  vtkSmartPointer<vtkCellArray> verts_;
  vtkSmartPointer<vtkUnsignedCharArray> colors_;
  vtkSmartPointer<vtkPolyDataMapper> mapper_;
  vtkSmartPointer<vtkActor> actor_;
  vtkSmartPointer<vtkCallbackCommand> window_observer_;
  vtkSmartPointer<vtkCallbackCommand> render_observer_;
  std::vector<vtkSmartPointer<vtkTextActor>> text_actors_;
  /// What the text actors, the polylines and the overlay show now: a stream frame sets the
  /// same labels, rings and notes again at 30 Hz, and rebuilding them (FreeType rasterisation,
  /// a new line mapper) would cost the GUI thread more than the points.
  std::vector<TextLabel> shown_labels_;
  std::vector<std::vector<QVector3D>> shown_rings_;
  QColor shown_ring_color_;
  bool rings_set_ = false;
  /// Content changes since construction (setScan, colours, labels, rings, overlay), for tests.
  int uploads_ = 0;
  int scan_serial_ = 0;
  std::size_t stride_ = 1;
  vtkSmartPointer<vtkActor> lines_actor_;
  /// Second layer with the same camera: outlines drawn over the points, never hidden by them.
  vtkSmartPointer<vtkRenderer> overlay_renderer_;
  vtkSmartPointer<vtkTextActor> overlay_actor_;
  QString overlay_text_;
  int polyline_count_ = 0;
  QPoint press_pos_;
  bool press_left_ = false;

  /// Per drawn point: its index in the scan (the view drops non-finite points).
  std::vector<int> input_index_;
  /// RGB of every drawn point, kept to restore RGB mode and to dim unlabelled points.
  std::vector<std::uint8_t> rgb_;
  std::size_t scan_size_ = 0;
  bool sensor_frame_ = true;
  bool has_scan_ = false;
  bool showing_labels_ = false;
  bool ready_ = false;
  /// Releases VTK's GL resources when Qt destroys the context (re-parenting); dropped first in the
  /// destructor, because QOpenGLWidget's destructor destroys the context after this object is gone.
  QMetaObject::Connection context_release_;
  bool finish_each_frame_ = false;
  bool in_paint_ = false;
  /// True from resetCamera() until the user moves the camera.
  bool camera_at_reset_ = true;
  double point_size_ = 2.0;
  double last_render_ms_ = 0;
  double last_upload_ms_ = 0;
  int frames_ = 0;
  int wheel_accum_ = 0;
};

}  // namespace rasor
