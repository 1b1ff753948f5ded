#include "widgets/wheel_guard.h"

#include <QAbstractScrollArea>
#include <QAbstractSlider>
#include <QAbstractSpinBox>
#include <QApplication>
#include <QComboBox>
#include <QScrollBar>
#include <QWheelEvent>

namespace rasor {

namespace {
constexpr const char* kGuarded = "rasorWheelGuarded";

bool guardable(QWidget* w) {
  if (qobject_cast<QScrollBar*>(w)) return false;  // a scroll bar is the panel's own
  return qobject_cast<QAbstractSlider*>(w) || qobject_cast<QAbstractSpinBox*>(w) || qobject_cast<QComboBox*>(w);
}

void guard(QWidget* w, QObject* filter) {
  if (!guardable(w) || w->property(kGuarded).toBool()) return;
  w->setProperty(kGuarded, true);
  w->setFocusPolicy(Qt::StrongFocus);
  w->installEventFilter(filter);
}
}  // namespace

WheelGuard* WheelGuard::instance() {
  // Owned by the application, so it outlives every guarded widget.
  static WheelGuard* g = new WheelGuard(QCoreApplication::instance());
  return g;
}

void WheelGuard::install(QWidget* root) {
  if (!root) return;
  WheelGuard* g = instance();
  guard(root, g);
  for (QWidget* w : root->findChildren<QWidget*>()) guard(w, g);
}

bool WheelGuard::eventFilter(QObject* watched, QEvent* event) {
  if (event->type() != QEvent::Wheel) return false;
  auto* w = qobject_cast<QWidget*>(watched);
  if (!w || w->hasFocus()) return false;
  // Scroll the enclosing panel instead. Sent explicitly rather than left to propagate, since
  // Qt propagates only spontaneous wheel events.
  for (QWidget* p = w->parentWidget(); p; p = p->parentWidget()) {
    if (auto* area = qobject_cast<QAbstractScrollArea*>(p)) {
      QScrollBar* bar = area->verticalScrollBar();
      if (bar && bar->isVisible()) {
        auto* wheel = static_cast<QWheelEvent*>(event);
        QWheelEvent copy(bar->mapFromGlobal(wheel->globalPosition()), wheel->globalPosition(), wheel->pixelDelta(),
                         wheel->angleDelta(), wheel->buttons(), wheel->modifiers(), wheel->phase(), wheel->inverted());
        QCoreApplication::sendEvent(bar, &copy);
      }
      break;
    }
  }
  event->accept();
  return true;
}

}  // namespace rasor
