#pragma once
/// The Help menu: the keyboard shortcuts of a window and an About box with the version of RASOR
/// and of the Qt, VTK and PCL it runs with.
#include <QMenu>
#include <QString>
#include <QStringList>

namespace rasor {

class HelpMenu : public QMenu {
  Q_OBJECT

 public:
  /// A menu "Help" (object name "menuHelp") with "Keyboard Shortcuts" (actionShortcuts, F1) and
  /// "About RASOR" (actionAbout); the shortcuts listed are those of `window`'s actions.
  explicit HelpMenu(QWidget* window);

  /// The About box's text (rich text): version, Qt (run and build), VTK and PCL versions.
  static QString aboutText();
  /// Every action of `window` that has a shortcut as "keys: what", sorted, then the mouse
  /// bindings of the 3-D view and the panels.
  static QStringList shortcutList(const QWidget* window);

 private:
  QWidget* window_;
};

}  // namespace rasor
