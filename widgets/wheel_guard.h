#pragma once
/// Keeps the mouse wheel from changing values by accident: sliders, spin boxes and combo boxes
/// under it take wheel events only when they have keyboard focus (a click or Tab); otherwise
/// the wheel scrolls the panel they sit in, as a user scrolling down the panel expects.
#include <QObject>

class QWidget;

namespace rasor {

class WheelGuard : public QObject {
  Q_OBJECT

 public:
  /// Guards every slider, spin box and combo box inside `root` (root included) and gives them
  /// Qt::StrongFocus, so the wheel alone never focuses them. Call again after adding editors;
  /// widgets already guarded are not guarded twice.
  static void install(QWidget* root);

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  explicit WheelGuard(QObject* parent) : QObject(parent) {}
  static WheelGuard* instance();
};

}  // namespace rasor
