#include "widgets/parameter_set_picker.h"

#include <QComboBox>
#include <QDir>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSignalBlocker>
#include <QStandardPaths>

#include <exception>

#include "core/segmentation/segmenter.h"
#include "core/common/build_info.h"

namespace rasor {

ParameterSetPicker::ParameterSetPicker(QWidget* parent) : QWidget(parent) {
  builtin_dir_ = QString::fromStdString(rasor::resourceRoot()) + "/resources/parameter-sets";
  user_dir_ = QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + "/parameter-sets";
  auto* h = new QHBoxLayout(this);
  h->setContentsMargins(0, 0, 0, 0);
  combo_ = new QComboBox(this);
  combo_->setObjectName("parameterSetCombo");
  combo_->setToolTip(tr("Parameter set: defaults, shipped sets and your own"));
  mark_ = new QLabel(this);
  mark_->setObjectName("parameterSetModifiedLabel");
  save_as_ = new QPushButton(tr("Save as…"), this);
  save_as_->setObjectName("parameterSetSaveAsButton");
  revert_ = new QPushButton(tr("Revert"), this);
  revert_->setObjectName("parameterSetRevertButton");
  revert_->setToolTip(tr("Go back to the chosen set's stored values"));
  h->addWidget(combo_, 1);
  h->addWidget(mark_);
  h->addWidget(save_as_);
  h->addWidget(revert_);
  connect(combo_, qOverload<int>(&QComboBox::currentIndexChanged), this, [this](int i) {
    if (i < 0 || i >= static_cast<int>(entries_.size())) return;
    current_ = i;
    modified_ = false;
    updateMark();
    emit setChosen(entries_[static_cast<std::size_t>(i)].params);
  });
  connect(save_as_, &QPushButton::clicked, this, &ParameterSetPicker::saveAsRequested);
  connect(revert_, &QPushButton::clicked, this, [this] {
    modified_ = false;
    updateMark();
    emit setChosen(current());
  });
}

void ParameterSetPicker::setAlgorithm(const QString& algorithm, const ParameterSchema& schema) {
  algorithm_ = algorithm;
  schema_ = schema;
  entries_.clear();
  ParameterSet defaults(algorithm.toStdString(), schema);
  defaults.setName("default");
  entries_.push_back({"default", QString(), false, defaults});
  auto scan = [&](const QString& dir, bool user) {
    const QFileInfoList files = QDir(dir).entryInfoList({"*.json"}, QDir::Files, QDir::Name);
    for (const QFileInfo& f : files) {
      const std::string path = f.absoluteFilePath().toStdString();
      if (!isParameterSetFile(path)) continue;
      try {
        ParameterSet set = loadParameterSetFile(path);
        if (set.algorithm() != algorithm.toStdString()) continue;
        QString name = QString::fromStdString(set.name());
        if (name.isEmpty() || name == "default") name = f.completeBaseName();
        if (user) name += tr(" (mine)");
        entries_.push_back({name, f.absoluteFilePath(), user, set});
      } catch (const std::exception& e) {
        emit errorOccurred(QString::fromUtf8(e.what()));
      }
    }
  };
  scan(builtin_dir_, false);
  scan(user_dir_, true);
  current_ = 0;
  modified_ = false;
  rebuildCombo();
}

void ParameterSetPicker::rebuildCombo() {
  const QSignalBlocker block(combo_);
  combo_->clear();
  for (const Entry& e : entries_) {
    combo_->addItem(e.name, e.path);
    combo_->setItemData(combo_->count() - 1, e.path.isEmpty() ? tr("Schema defaults") : e.path, Qt::ToolTipRole);
  }
  combo_->setCurrentIndex(current_);
  updateMark();
}

QStringList ParameterSetPicker::setNames() const {
  QStringList out;
  for (const Entry& e : entries_) out << e.name;
  return out;
}

bool ParameterSetPicker::choose(const QString& name) {
  for (std::size_t i = 0; i < entries_.size(); ++i)
    if (entries_[i].name == name) {
      if (combo_->currentIndex() == static_cast<int>(i)) {
        modified_ = false;
        updateMark();
        emit setChosen(entries_[i].params);
      } else {
        combo_->setCurrentIndex(static_cast<int>(i));
      }
      return true;
    }
  return false;
}

void ParameterSetPicker::adopt(const ParameterSet& set, const QString& origin) {
  QString name = QString::fromStdString(set.name());
  if (name.isEmpty()) name = tr("opened set");
  std::size_t i = 0;
  for (; i < entries_.size(); ++i)
    if (entries_[i].name == name && entries_[i].params == set) break;
  if (i == entries_.size()) {
    // A different set under a listed name gets the origin's name as a suffix, so both stay apart.
    for (const Entry& e : entries_)
      if (e.name == name) name += QString(" (%1)").arg(QFileInfo(origin).fileName());
    ParameterSet stored = set;
    stored.setName(name.toStdString());
    entries_.push_back({name, origin, false, stored});
  }
  current_ = static_cast<int>(i);
  modified_ = false;
  rebuildCombo();
  emit setChosen(entries_[i].params);
}

const ParameterSet& ParameterSetPicker::current() const {
  static const ParameterSet empty;
  return entries_.empty() ? empty : entries_[static_cast<std::size_t>(current_)].params;
}

QString ParameterSetPicker::currentPath() const {
  return entries_.empty() ? QString() : entries_[static_cast<std::size_t>(current_)].path;
}

void ParameterSetPicker::compareWith(const ParameterSet& edited) {
  modified_ = !entries_.empty() && edited != current();
  updateMark();
}

void ParameterSetPicker::updateMark() {
  mark_->setText(modified_ ? tr("modified") : QString());
  mark_->setStyleSheet(modified_ ? "color: #d08000; font-weight: bold" : QString());
  revert_->setEnabled(modified_);
  // The combo's own text carries the mark too, so it shows wherever the picker is laid out.
  if (current_ >= 0 && current_ < combo_->count()) {
    const QString base = entries_[static_cast<std::size_t>(current_)].name;
    combo_->setItemText(current_, modified_ ? base + " *" : base);
  }
}

bool ParameterSetPicker::saveAs(const QString& name, const ParameterSet& params) {
  const QString clean = name.trimmed();
  if (clean.isEmpty() || clean.contains('/') || clean.contains('\\') || clean.startsWith('.')) {
    emit errorOccurred(tr("%1: not a usable parameter-set name (no slashes, not empty)").arg(name));
    return false;
  }
  QDir().mkpath(user_dir_);
  // The algorithm in the file name keeps equally named sets of different algorithms apart.
  const QString path = QDir(user_dir_).filePath(algorithm_ + "-" + clean + ".json");
  ParameterSet set = params;
  set.setName(clean.toStdString());
  try {
    set.save(path.toStdString());
  } catch (const std::exception& e) {
    emit errorOccurred(QString::fromUtf8(e.what()));
    return false;
  }
  setAlgorithm(algorithm_, schema_);
  for (std::size_t i = 0; i < entries_.size(); ++i)
    if (entries_[i].path == QFileInfo(path).absoluteFilePath()) {
      current_ = static_cast<int>(i);
      rebuildCombo();
      emit setChosen(entries_[i].params);
      return true;
    }
  return true;
}

}  // namespace rasor
