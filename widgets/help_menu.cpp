#include "widgets/help_menu.h"

#include <QAction>
#include <QCoreApplication>
#include <QKeySequence>
#include <QMessageBox>

#include <pcl/pcl_config.h>
#include <vtkVersion.h>

#include "core/common/build_info.h"
#include "widgets/cloud_view.h"

namespace rasor {

HelpMenu::HelpMenu(QWidget* window) : QMenu(tr("&Help"), window), window_(window) {
  setObjectName("menuHelp");
  menuAction()->setObjectName("actionMenuHelp");
  QAction* keys = addAction(tr("&Keyboard Shortcuts"), this, [this] {
    QMessageBox box(QMessageBox::Information, tr("Keyboard shortcuts"), shortcutList(window_).join("\n"),
                    QMessageBox::Close, window_);
    box.setObjectName("shortcutsBox");
    box.exec();
  });
  keys->setObjectName("actionShortcuts");
  keys->setShortcut(QKeySequence(Qt::Key_F1));
  QAction* about = addAction(tr("&About RASOR"), this, [this] {
    QMessageBox box(QMessageBox::Information, tr("About RASOR"), aboutText(), QMessageBox::Close, window_);
    box.setObjectName("aboutBox");
    box.setTextFormat(Qt::RichText);
    box.exec();
  });
  about->setObjectName("actionAbout");
}

QString HelpMenu::aboutText() {
  const QString version =
      QCoreApplication::applicationVersion().isEmpty() ? QString(RASOR_VERSION) : QCoreApplication::applicationVersion();
  return tr("<b>RASOR %1</b><br>Segmentation and object recognition of RGB-D point clouds.<br><br>"
            "Qt %2 (built with %3), VTK %4, PCL %5")
      .arg(version, qVersion(), QT_VERSION_STR, vtkVersion::GetVTKVersion(), PCL_VERSION_PRETTY);
}

QStringList HelpMenu::shortcutList(const QWidget* window) {
  QStringList out;
  for (QAction* a : window->findChildren<QAction*>()) {
    if (a->shortcut().isEmpty()) continue;
    const QString what = QString(a->text()).remove('&').remove(QChar(0x2026)).trimmed();
    out << QString("%1: %2").arg(a->shortcut().toString(QKeySequence::NativeText), what);
  }
  out.sort();
  out.removeDuplicates();
  out << tr("Left drag: rotate about the objects (or the clicked point)")
      << tr("Shift + left drag or middle drag: pan")
      << tr("Wheel over the view: zoom (%1x per notch)").arg(CloudView::kWheelZoomPerNotch)
      << tr("Click (annotation picking on): name the segment")
      << tr("Wheel over a slider: scrolls the panel; click the slider first to edit it");
  return out;
}

}  // namespace rasor
