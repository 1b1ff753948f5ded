#include "widgets/annotation_panel.h"

#include <QAbstractItemModel>

#include <algorithm>
#include <QCheckBox>
#include <QComboBox>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLineEdit>
#include <QListWidget>
#include <QPushButton>
#include <QTimer>
#include <QUndoCommand>
#include <QUndoStack>
#include <QVBoxLayout>

namespace rasor {

/// Every edit swaps the whole (short) list: one command type covers add, remove, reorder and
/// replace, and undo can never get out of step with what the list shows.
class AnnotationCommand : public QUndoCommand {
 public:
  AnnotationCommand(AnnotationPanel* panel, std::vector<AnnotationPanel::Entry> before,
                    std::vector<AnnotationPanel::Entry> after, const QString& text)
      : QUndoCommand(text), panel_(panel), before_(std::move(before)), after_(std::move(after)) {}
  void undo() override { panel_->apply(before_); }
  void redo() override { panel_->apply(after_); }

 private:
  AnnotationPanel* panel_;
  std::vector<AnnotationPanel::Entry> before_, after_;
};

AnnotationPanel::AnnotationPanel(QWidget* parent) : QWidget(parent) {
  undo_ = new QUndoStack(this);
  undo_->setObjectName("annotationUndoStack");
  auto* v = new QVBoxLayout(this);
  v->setContentsMargins(0, 0, 0, 0);

  auto* name_row = new QHBoxLayout;
  name_ = new QComboBox(this);
  name_->setObjectName("annotationNameCombo");
  name_->setEditable(true);
  name_->setInsertPolicy(QComboBox::NoInsert);
  name_->setToolTip(tr("Name for the next picked segment or Add"));
  name_->lineEdit()->setObjectName("annotationNameEdit");
  add_ = new QPushButton(tr("Add"), this);
  add_->setObjectName("annotationAddButton");
  name_row->addWidget(name_, 1);
  name_row->addWidget(add_);
  v->addLayout(name_row);

  pick_ = new QCheckBox(tr("Pick segments in the view, left to right"), this);
  pick_->setObjectName("annotationPickCheck");
  pick_->setToolTip(tr("Each click on a segment appends the chosen name at that segment"));
  v->addWidget(pick_);

  list_ = new QListWidget(this);
  list_->setObjectName("annotationList");
  list_->setDragDropMode(QAbstractItemView::InternalMove);
  list_->setDefaultDropAction(Qt::MoveAction);
  list_->setSelectionMode(QAbstractItemView::SingleSelection);
  list_->setToolTip(tr("Objects from left to right; drag to reorder"));
  v->addWidget(list_, 1);

  auto* buttons = new QHBoxLayout;
  remove_ = new QPushButton(tr("Remove"), this);
  remove_->setObjectName("annotationRemoveButton");
  undo_button_ = new QPushButton(tr("Undo"), this);
  undo_button_->setObjectName("annotationUndoButton");
  redo_button_ = new QPushButton(tr("Redo"), this);
  redo_button_->setObjectName("annotationRedoButton");
  save_ = new QPushButton(tr("Save"), this);
  save_->setObjectName("annotationSaveButton");
  save_->setToolTip(tr("Write the annotation into the scene's scene.json"));
  sort_ = new QPushButton(tr("Sort"), this);
  sort_->setObjectName("annotationSortButton");
  sort_->setToolTip(tr("Order the picked objects from left to right as the sensor sees them"));
  buttons->addWidget(remove_);
  buttons->addWidget(sort_);
  buttons->addWidget(undo_button_);
  buttons->addWidget(redo_button_);
  buttons->addStretch(1);
  buttons->addWidget(save_);
  v->addLayout(buttons);

  connect(add_, &QPushButton::clicked, this, [this] {
    if (!currentName().isEmpty()) append(currentName());
  });
  connect(remove_, &QPushButton::clicked, this, [this] {
    if (list_->currentRow() >= 0) removeAt(list_->currentRow());
  });
  connect(sort_, &QPushButton::clicked, this, &AnnotationPanel::sortLeftToRight);
  connect(undo_button_, &QPushButton::clicked, undo_, &QUndoStack::undo);
  connect(redo_button_, &QPushButton::clicked, undo_, &QUndoStack::redo);
  connect(undo_, &QUndoStack::canUndoChanged, undo_button_, &QPushButton::setEnabled);
  connect(undo_, &QUndoStack::canRedoChanged, redo_button_, &QPushButton::setEnabled);
  connect(save_, &QPushButton::clicked, this, &AnnotationPanel::saveRequested);
  // A drop moves rows inside the model; the new order becomes one undoable edit. Deferred, as
  // the view is still inside its drop handling when the model signals.
  connect(list_->model(), &QAbstractItemModel::rowsMoved, this, [this] {
    if (!refreshing_) QTimer::singleShot(0, this, &AnnotationPanel::listReordered);
  });
  undo_button_->setEnabled(false);
  redo_button_->setEnabled(false);
}

void AnnotationPanel::setScene(const QStringList& annotation, const QStringList& known_names) {
  undo_->clear();
  entries_.clear();
  for (const QString& n : annotation) entries_.push_back({n, std::nullopt});
  name_->clear();
  name_->addItems(known_names);
  refreshList();
  undo_->setClean();
  emit annotationChanged();
}

QStringList AnnotationPanel::knownNames() const {
  QStringList out;
  for (int i = 0; i < name_->count(); ++i) out << name_->itemText(i);
  return out;
}

QStringList AnnotationPanel::annotation() const {
  QStringList out;
  for (const Entry& e : entries_) out << e.name;
  return out;
}

void AnnotationPanel::apply(const std::vector<Entry>& entries) {
  entries_ = entries;
  refreshList();
  emit annotationChanged();
}

void AnnotationPanel::refreshList() {
  refreshing_ = true;
  const int row = list_->currentRow();
  list_->clear();
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    auto* item = new QListWidgetItem(entries_[i].name, list_);
    item->setData(Qt::UserRole, static_cast<int>(i));  // index into entries_, to read a drop back
    item->setFlags(item->flags() | Qt::ItemIsDragEnabled);
    item->setToolTip(entries_[i].position ? tr("picked in the view") : tr("entered by name"));
  }
  if (row >= 0 && row < list_->count()) list_->setCurrentRow(row);
  refreshing_ = false;
}

void AnnotationPanel::listReordered() {
  std::vector<Entry> after;
  for (int r = 0; r < list_->count(); ++r) {
    const int i = list_->item(r)->data(Qt::UserRole).toInt();
    if (i < 0 || i >= static_cast<int>(entries_.size())) return refreshList();
    after.push_back(entries_[static_cast<std::size_t>(i)]);
  }
  if (after.size() != entries_.size() || after == entries_) return refreshList();
  replaceAll(after, tr("Reorder"));
}

void AnnotationPanel::replaceAll(const std::vector<Entry>& entries, const QString& text) {
  if (entries == entries_) return;
  undo_->push(new AnnotationCommand(this, entries_, entries, text));
}

void AnnotationPanel::append(const QString& name, std::optional<QVector3D> position) {
  auto after = entries_;
  after.push_back({name, position});
  replaceAll(after, tr("Add %1").arg(name));
}

void AnnotationPanel::removeAt(int row) {
  if (row < 0 || row >= static_cast<int>(entries_.size())) return;
  auto after = entries_;
  const QString name = after[static_cast<std::size_t>(row)].name;
  after.erase(after.begin() + row);
  replaceAll(after, tr("Remove %1").arg(name));
}

void AnnotationPanel::move(int from, int to) {
  const int n = static_cast<int>(entries_.size());
  if (from < 0 || from >= n || to < 0 || to >= n || from == to) return;
  auto after = entries_;
  const Entry e = after[static_cast<std::size_t>(from)];
  after.erase(after.begin() + from);
  after.insert(after.begin() + to, e);
  replaceAll(after, tr("Move %1").arg(e.name));
}

void AnnotationPanel::sortLeftToRight() {
  std::vector<Entry> picked;
  for (const Entry& e : entries_)
    if (e.position) picked.push_back(e);
  std::stable_sort(picked.begin(), picked.end(),
                   [](const Entry& a, const Entry& b) { return a.position->x() < b.position->x(); });
  std::vector<Entry> after = entries_;
  std::size_t k = 0;
  for (Entry& e : after)
    if (e.position) e = picked[k++];
  replaceAll(after, tr("Sort left to right"));
}

bool AnnotationPanel::segmentPicked(const QVector3D& centroid) {
  if (!picking()) return false;
  for (const Entry& e : entries_)
    if (e.position && (*e.position - centroid).length() < 1e-4f) return false;
  QString name = currentName();
  if (name.isEmpty()) {
    const QStringList used = annotation();
    for (const QString& k : knownNames())
      if (!used.contains(k)) {
        name = k;
        break;
      }
  }
  if (name.isEmpty()) name = tr("object %1").arg(entries_.size() + 1);
  append(name, centroid);
  return true;
}

bool AnnotationPanel::picking() const { return pick_->isChecked(); }
void AnnotationPanel::setPicking(bool on) { pick_->setChecked(on); }
QString AnnotationPanel::currentName() const { return name_->currentText().trimmed(); }
void AnnotationPanel::setCurrentName(const QString& name) { name_->setCurrentText(name); }
bool AnnotationPanel::dirty() const { return !undo_->isClean(); }
void AnnotationPanel::markSaved() { undo_->setClean(); }

}  // namespace rasor
