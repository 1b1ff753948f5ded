#pragma once
/// A form generated from an algorithm's ParameterSchema: slider + spin box per numeric
/// parameter, check box per flag, combo box per choice, grouped like the schema.
#include <QMap>
#include <QString>
#include <QStringList>
#include <QWidget>

#include "core/params/schema.h"

class QAbstractSlider;
class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QFormLayout;
class QLabel;
class QSlider;
class QSpinBox;
class QVBoxLayout;

namespace rasor {

class ParameterPanel : public QWidget {
  Q_OBJECT

 public:
  explicit ParameterPanel(QWidget* parent = nullptr);

  /// Rebuilds the form for `schema` with its defaults. Does not emit parametersChanged.
  void setSchema(const QString& algorithm, const ParameterSchema& schema);
  /// Shows the values of `set` (same algorithm and schema). Does not emit parametersChanged.
  void setParameters(const ParameterSet& set);
  /// Sets every value back to the schema default and emits parametersChanged once.
  void resetToDefaults();

  const ParameterSet& parameters() const { return params_; }
  const ParameterSchema& schema() const { return schema_; }
  const QString& algorithm() const { return algorithm_; }

  /// Keys in display order.
  QStringList keys() const;
  /// The editor of a key: the row widget holding slider and spin box for numbers
  /// ("param_<key>"), the check box or combo box otherwise; nullptr for unknown keys.
  QWidget* editor(const QString& key) const;
  /// Slider / spin box of a numeric key (nullptr otherwise). Object names
  /// "param_<key>_slider", "param_<key>_spin".
  QSlider* slider(const QString& key) const;
  QWidget* spinBox(const QString& key) const;

  /// A schema unit as shown: "m^2" as "m²", "deg" as "°".
  static QString displayUnit(const std::string& unit);

  /// Value a slider position stands for (numeric keys; clamped to the range).
  double sliderValue(const QString& key, int position) const;
  /// Slider position for a value (numeric keys).
  int sliderPosition(const QString& key, double value) const;
  /// The broken cross-field rule of the values shown ("" when they are consistent); while a rule
  /// is broken, edits are shown but not sent (object name "param_rule_problem").
  QString ruleProblem() const;

 signals:
  /// A user-visible value changed; `params` is complete and valid for the schema, its
  /// cross-field rules included.
  void parametersChanged(const rasor::ParameterSet& params);

 private:
  struct Row {
    const ParameterSpec* spec = nullptr;
    QWidget* row = nullptr;
    QSlider* slider = nullptr;
    QSpinBox* int_spin = nullptr;
    QDoubleSpinBox* double_spin = nullptr;
    QCheckBox* check = nullptr;
    QComboBox* combo = nullptr;
    bool log_scale = false;
    int positions = 0;
  };

  void buildRow(const ParameterSpec& spec, QFormLayout* form);
  void showValue(const Row& row);
  void numberEdited(const QString& key, double value, bool from_slider);
  void commit(const QString& key, const ParamValue& value);
  /// Checks the schema's rules on params_ and shows the problem; true when they hold.
  bool rulesHold();

  QString algorithm_;
  ParameterSchema schema_;
  ParameterSet params_;
  QMap<QString, Row> rows_;
  QStringList order_;
  QWidget* content_ = nullptr;
  QLabel* rule_label_ = nullptr;
  QVBoxLayout* layout_ = nullptr;
  bool updating_ = false;
  /// Whether the preprocessing section is expanded (kept across algorithm switches).
  bool preprocess_open_ = false;
};

}  // namespace rasor
