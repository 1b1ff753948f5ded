#pragma once
/// Builds a scene's annotation: the object names from left to right as the sensor sees them.
/// Entries come from clicking segments in the 3-D view in order (with the name chosen in the
/// name box) or from editing the list (add, remove, drag to reorder); every edit is undoable.
#include <QStringList>
#include <QVector3D>
#include <QWidget>

#include <optional>
#include <vector>

class QCheckBox;
class QComboBox;
class QListWidget;
class QPushButton;
class QUndoStack;

namespace rasor {

class AnnotationPanel : public QWidget {
  Q_OBJECT

 public:
  /// One annotated object. `position` is where it was picked (segment centroid, sensor frame),
  /// when it was picked in the view.
  struct Entry {
    QString name;
    std::optional<QVector3D> position;
    bool operator==(const Entry& o) const { return name == o.name && position == o.position; }
  };

  explicit AnnotationPanel(QWidget* parent = nullptr);

  /// Shows a scene's annotation and offers `known_names` in the name box; clears the undo history.
  void setScene(const QStringList& annotation, const QStringList& known_names);
  /// Names offered in the name box.
  QStringList knownNames() const;

  /// The names in order.
  QStringList annotation() const;
  const std::vector<Entry>& entries() const { return entries_; }

  /// Undoable edits.
  void append(const QString& name, std::optional<QVector3D> position = std::nullopt);
  void removeAt(int row);
  void move(int from, int to);
  void replaceAll(const std::vector<Entry>& entries, const QString& text);
  /// Orders the picked entries by their position from left to right as the sensor sees them
  /// (sensor x); entries typed in by name keep their places. One undoable edit.
  void sortLeftToRight();

  /// A segment was clicked in the view while picking is on: appends the name box's name (or
  /// the next unused known name when the box is empty) at the segment's centroid. A segment
  /// already picked (same centroid) is ignored. Returns true when an entry was added.
  bool segmentPicked(const QVector3D& centroid);
  /// Picking mode (view clicks add entries).
  bool picking() const;
  void setPicking(bool on);
  /// The name the next pick or Add uses.
  QString currentName() const;
  void setCurrentName(const QString& name);

  QUndoStack* undoStack() const { return undo_; }
  QListWidget* list() const { return list_; }
  /// True when the list differs from the last setScene / markSaved.
  bool dirty() const;
  void markSaved();

 signals:
  /// The list changed (by an edit, undo or redo).
  void annotationChanged();
  void saveRequested();

 private:
  friend class AnnotationCommand;
  void apply(const std::vector<Entry>& entries);
  void refreshList();
  void listReordered();

  std::vector<Entry> entries_;
  QListWidget* list_ = nullptr;
  QComboBox* name_ = nullptr;
  QCheckBox* pick_ = nullptr;
  QPushButton* add_ = nullptr;
  QPushButton* remove_ = nullptr;
  QPushButton* undo_button_ = nullptr;
  QPushButton* redo_button_ = nullptr;
  QPushButton* save_ = nullptr;
  QPushButton* sort_ = nullptr;
  QUndoStack* undo_ = nullptr;
  bool refreshing_ = false;
};

}  // namespace rasor
