#pragma once
/// Picks a named parameter set for the current algorithm: the schema defaults, the sets shipped
/// in resources/parameter-sets/, and the user's own sets (saved with Save as). Marks the choice
/// as modified when the panel's values differ from it; revert goes back to it.
#include <QString>
#include <QWidget>

#include <vector>

#include "core/params/schema.h"

class QComboBox;
class QLabel;
class QPushButton;

namespace rasor {

class ParameterSetPicker : public QWidget {
  Q_OBJECT

 public:
  explicit ParameterSetPicker(QWidget* parent = nullptr);

  /// Folder of the shipped sets (default: the source tree's resources/parameter-sets).
  void setBuiltinDirectory(const QString& dir) { builtin_dir_ = dir; }
  /// Folder of the user's sets (default: <AppDataLocation>/parameter-sets). Created on save.
  void setUserDirectory(const QString& dir) { user_dir_ = dir; }
  const QString& userDirectory() const { return user_dir_; }

  /// Lists the sets for `algorithm` and selects its defaults. Files that fail to load are
  /// skipped and reported through errorOccurred (once each).
  void setAlgorithm(const QString& algorithm, const ParameterSchema& schema);
  /// Names of the listed sets, in order ("default" first).
  QStringList setNames() const;
  /// Selects a listed set by name and emits setChosen; false for unknown names.
  bool choose(const QString& name);
  /// Lists `set` (same algorithm) under its own name, or picks the listed set with that name
  /// and these values, selects it and emits setChosen; Revert returns to it from then on.
  /// `origin` (a file or a sweep folder) becomes its tool tip. Kept until setAlgorithm.
  void adopt(const ParameterSet& set, const QString& origin);
  /// The chosen set (as stored, not as edited).
  const ParameterSet& current() const;
  /// Where the chosen set lives ("" for the defaults).
  QString currentPath() const;

  /// Compares the panel's values with the chosen set and marks the choice as modified.
  void compareWith(const ParameterSet& edited);
  bool modified() const { return modified_; }

  /// Saves `params` as the user set `name` (file <user dir>/<algorithm>-<name>.json, written
  /// atomically),
  /// lists and selects it. Returns false and emits errorOccurred when it cannot be written or
  /// the name is empty or not a plain file name.
  bool saveAs(const QString& name, const ParameterSet& params);

  QComboBox* combo() const { return combo_; }

 signals:
  /// The user (or choose()) selected a set; the panel should show it.
  void setChosen(const rasor::ParameterSet& params);
  /// The user asked for Save as (the window asks for a name).
  void saveAsRequested();
  void errorOccurred(const QString& message);

 private:
  struct Entry {
    QString name;
    QString path;  ///< "" for defaults
    bool user = false;
    ParameterSet params;
  };
  void rebuildCombo();
  void updateMark();

  QString builtin_dir_;
  QString user_dir_;
  QString algorithm_;
  ParameterSchema schema_;
  std::vector<Entry> entries_;
  int current_ = 0;
  bool modified_ = false;
  QComboBox* combo_ = nullptr;
  QLabel* mark_ = nullptr;
  QPushButton* save_as_ = nullptr;
  QPushButton* revert_ = nullptr;
};

}  // namespace rasor
