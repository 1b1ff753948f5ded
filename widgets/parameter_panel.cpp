#include "widgets/parameter_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QSignalBlocker>
#include <QSlider>
#include <QSpinBox>
#include <QToolButton>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

#include "core/common/error.h"
#include "widgets/wheel_guard.h"

namespace rasor {

namespace {

/// Linear sliders get one position per step up to this many; wider ranges are subsampled.
constexpr int kMaxLinearPositions = 10000;
/// Ranges spanning at least this factor (with min > 0) get a logarithmic slider, so that small
/// values such as a minimum cluster size of 50 out of 1..100000 remain reachable.
constexpr double kLogRangeFactor = 1000.0;
constexpr int kLogPositions = 1000;

QString groupTitle(const std::string& group) {
  if (group == "preprocess") return QObject::tr("Preprocessing");
  if (group == "algorithm") return QObject::tr("Algorithm");
  QString g = QString::fromStdString(group);
  if (!g.isEmpty()) g[0] = g[0].toUpper();
  return g;
}

int decimalsFor(double step) {
  if (step <= 0) return 3;
  return std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)), 0, 8);
}

QString formatNumber(const ParameterSpec& s, double v) {
  if (s.type == ParamType::Int) return QString::number(static_cast<long long>(std::llround(v)));
  return QString::number(v, 'g', 6);
}

}  // namespace

QString ParameterPanel::displayUnit(const std::string& unit) {
  QString u = QString::fromStdString(unit);
  u.replace("^2", QStringLiteral("\u00B2")).replace("^3", QStringLiteral("\u00B3"));
  if (u == "deg") u = QStringLiteral("\u00B0");
  return u;
}

ParameterPanel::ParameterPanel(QWidget* parent) : QWidget(parent) {
  layout_ = new QVBoxLayout(this);
  layout_->setContentsMargins(0, 0, 0, 0);
}

QStringList ParameterPanel::keys() const { return order_; }

QWidget* ParameterPanel::editor(const QString& key) const {
  auto it = rows_.find(key);
  if (it == rows_.end()) return nullptr;
  if (it->check) return it->check;
  if (it->combo) return it->combo;
  return it->row;
}

QSlider* ParameterPanel::slider(const QString& key) const {
  auto it = rows_.find(key);
  return it == rows_.end() ? nullptr : it->slider;
}

QWidget* ParameterPanel::spinBox(const QString& key) const {
  auto it = rows_.find(key);
  if (it == rows_.end()) return nullptr;
  if (it->int_spin) return it->int_spin;
  return it->double_spin;
}

void ParameterPanel::setSchema(const QString& algorithm, const ParameterSchema& schema) {
  algorithm_ = algorithm;
  schema_ = schema;
  params_ = ParameterSet(algorithm.toStdString(), schema_);
  rows_.clear();
  order_.clear();
  // Deleted at once (not deleteLater) so that no stale editors with the same object names linger.
  delete content_;
  content_ = new QWidget(this);
  auto* content_layout = new QVBoxLayout(content_);
  content_layout->setContentsMargins(0, 0, 0, 0);

  // The algorithm's own parameters first; the shared preprocessing (crop box, voxel grid) is
  // rarely touched, so it comes last and starts collapsed.
  std::vector<std::string> groups;
  for (const auto& s : schema_.specs())
    if (s.group != "preprocess" && std::find(groups.begin(), groups.end(), s.group) == groups.end())
      groups.push_back(s.group);
  for (const auto& s : schema_.specs())
    if (s.group == "preprocess") {
      groups.push_back(s.group);
      break;
    }
  for (const auto& g : groups) {
    const QString name = QString::fromStdString("group_" + g);
    auto* box = new QGroupBox(content_);
    box->setObjectName(name);
    auto* form = new QFormLayout(box);
    form->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
    form->setContentsMargins(6, 4, 6, 4);
    for (const auto& s : schema_.specs())
      if (s.group == g) buildRow(s, form);
    if (g == "preprocess") {
      auto* toggle = new QToolButton(content_);
      toggle->setObjectName(name + "_toggle");
      toggle->setCheckable(true);
      toggle->setChecked(preprocess_open_);
      toggle->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
      toggle->setArrowType(preprocess_open_ ? Qt::DownArrow : Qt::RightArrow);
      toggle->setText(tr("%1 (crop box, voxel grid)").arg(groupTitle(g)));
      toggle->setAutoRaise(true);
      toggle->setToolTip(tr("Show or hide the shared preprocessing parameters"));
      box->setVisible(preprocess_open_);
      connect(toggle, &QToolButton::toggled, this, [this, box, toggle](bool on) {
        preprocess_open_ = on;
        toggle->setArrowType(on ? Qt::DownArrow : Qt::RightArrow);
        box->setVisible(on);
      });
      content_layout->addWidget(toggle);
    } else {
      box->setTitle(groupTitle(g));
    }
    content_layout->addWidget(box);
  }
  rule_label_ = new QLabel(content_);
  rule_label_->setObjectName("param_rule_problem");
  rule_label_->setWordWrap(true);
  rule_label_->setStyleSheet("color: #c0392b;");
  rule_label_->hide();
  content_layout->addWidget(rule_label_);
  content_layout->addStretch(1);
  layout_->addWidget(content_);
  WheelGuard::install(content_);
  for (const Row& r : rows_) showValue(r);
}

void ParameterPanel::buildRow(const ParameterSpec& spec, QFormLayout* form) {
  const QString key = QString::fromStdString(spec.key);
  Row row;
  row.spec = &spec;
  QString tip = QString::fromStdString(spec.help);
  if (spec.type == ParamType::Int || spec.type == ParamType::Double) {
    tip += QString("\nRange %1 to %2%3, step %4.")
               .arg(formatNumber(spec, spec.min), formatNumber(spec, spec.max),
                    spec.unit.empty() ? QString() : " " + displayUnit(spec.unit),
                    formatNumber(spec, spec.step));
  }
  tip += QString("\nKey: %1").arg(key);

  auto* label = new QLabel(QString::fromStdString(spec.label.empty() ? spec.key : spec.label), content_);
  label->setToolTip(tip);
  label->setObjectName("param_" + key + "_label");

  switch (spec.type) {
    case ParamType::Bool: {
      row.check = new QCheckBox(content_);
      row.check->setObjectName("param_" + key);
      row.check->setToolTip(tip);
      connect(row.check, &QCheckBox::toggled, this, [this, key](bool on) {
        if (!updating_) commit(key, ParamValue(on ? 1.0 : 0.0));
      });
      row.row = row.check;
      break;
    }
    case ParamType::Choice: {
      row.combo = new QComboBox(content_);
      row.combo->setObjectName("param_" + key);
      row.combo->setToolTip(tip);
      for (const auto& c : spec.choices) row.combo->addItem(QString::fromStdString(c));
      connect(row.combo, &QComboBox::currentTextChanged, this, [this, key](const QString& text) {
        if (!updating_) commit(key, ParamValue(text.toStdString()));
      });
      row.row = row.combo;
      break;
    }
    case ParamType::Int:
    case ParamType::Double: {
      row.row = new QWidget(content_);
      row.row->setObjectName("param_" + key);
      row.row->setToolTip(tip);
      auto* h = new QHBoxLayout(row.row);
      h->setContentsMargins(0, 0, 0, 0);
      row.slider = new QSlider(Qt::Horizontal, row.row);
      row.slider->setObjectName("param_" + key + "_slider");
      row.slider->setToolTip(tip);
      row.slider->setMinimumWidth(80);
      const double span = spec.max - spec.min;
      row.log_scale = spec.min > 0 && spec.max / spec.min >= kLogRangeFactor;
      if (row.log_scale) {
        row.positions = kLogPositions;
      } else {
        const double steps = spec.step > 0 ? std::round(span / spec.step) : 100.0;
        row.positions = static_cast<int>(std::clamp(steps, 1.0, static_cast<double>(kMaxLinearPositions)));
      }
      row.slider->setRange(0, row.positions);
      row.slider->setPageStep(std::max(1, row.positions / 10));
      h->addWidget(row.slider, 3);
      const QString unit = displayUnit(spec.unit);
      const QString suffix = unit.isEmpty() ? QString() : (unit == QStringLiteral("\u00B0") ? unit : " " + unit);
      if (spec.type == ParamType::Int) {
        row.int_spin = new QSpinBox(row.row);
        row.int_spin->setObjectName("param_" + key + "_spin");
        row.int_spin->setRange(static_cast<int>(std::ceil(spec.min)), static_cast<int>(std::floor(spec.max)));
        row.int_spin->setSingleStep(std::max(1, static_cast<int>(std::lround(spec.step))));
        row.int_spin->setSuffix(suffix);
        row.int_spin->setKeyboardTracking(false);  // typing "150" must not run for "1" and "15"
        row.int_spin->setToolTip(tip);
        h->addWidget(row.int_spin, 2);
        connect(row.int_spin, qOverload<int>(&QSpinBox::valueChanged), this,
                [this, key](int v) { numberEdited(key, v, false); });
      } else {
        row.double_spin = new QDoubleSpinBox(row.row);
        row.double_spin->setObjectName("param_" + key + "_spin");
        row.double_spin->setDecimals(decimalsFor(spec.step));
        row.double_spin->setRange(spec.min, spec.max);
        row.double_spin->setSingleStep(spec.step > 0 ? spec.step : span / 100.0);
        row.double_spin->setSuffix(suffix);
        row.double_spin->setKeyboardTracking(false);
        row.double_spin->setToolTip(tip);
        h->addWidget(row.double_spin, 2);
        connect(row.double_spin, qOverload<double>(&QDoubleSpinBox::valueChanged), this,
                [this, key](double v) { numberEdited(key, v, false); });
      }
      connect(row.slider, &QSlider::valueChanged, this,
              [this, key](int pos) { numberEdited(key, sliderValue(key, pos), true); });
      break;
    }
  }
  form->addRow(label, row.row);
  label->setBuddy(row.row);
  rows_.insert(key, row);
  order_.push_back(key);
}

double ParameterPanel::sliderValue(const QString& key, int position) const {
  auto it = rows_.find(key);
  if (it == rows_.end() || !it->slider) return 0;
  const ParameterSpec& s = *it->spec;
  const double t = it->positions > 0 ? static_cast<double>(position) / it->positions : 0.0;
  double v = it->log_scale ? s.min * std::pow(s.max / s.min, t) : s.min + t * (s.max - s.min);
  if (s.step > 0) v = s.min + std::round((v - s.min) / s.step) * s.step;
  if (s.type == ParamType::Int) v = std::round(v);
  return std::clamp(v, s.min, s.max);
}

int ParameterPanel::sliderPosition(const QString& key, double value) const {
  auto it = rows_.find(key);
  if (it == rows_.end() || !it->slider) return 0;
  const ParameterSpec& s = *it->spec;
  const double v = std::clamp(value, s.min, s.max);
  double t = 0;
  if (it->log_scale)
    t = std::log(v / s.min) / std::log(s.max / s.min);
  else if (s.max > s.min)
    t = (v - s.min) / (s.max - s.min);
  return static_cast<int>(std::lround(t * it->positions));
}

void ParameterPanel::showValue(const Row& row) {
  const QString key = QString::fromStdString(row.spec->key);
  const bool was = updating_;
  updating_ = true;
  switch (row.spec->type) {
    case ParamType::Bool:
      row.check->setChecked(params_.flag(row.spec->key));
      break;
    case ParamType::Choice:
      row.combo->setCurrentText(QString::fromStdString(params_.choice(row.spec->key)));
      break;
    case ParamType::Int:
    case ParamType::Double: {
      const double v = params_.number(row.spec->key);
      row.slider->setValue(sliderPosition(key, v));
      if (row.int_spin) row.int_spin->setValue(static_cast<int>(std::llround(v)));
      if (row.double_spin) row.double_spin->setValue(v);
      break;
    }
  }
  updating_ = was;
}

void ParameterPanel::numberEdited(const QString& key, double value, bool from_slider) {
  if (updating_) return;
  auto it = rows_.find(key);
  if (it == rows_.end()) return;
  const Row& row = *it;
  updating_ = true;
  // Keep the partner widget in step without feeding its change back.
  if (from_slider) {
    if (row.int_spin) row.int_spin->setValue(static_cast<int>(std::llround(value)));
    if (row.double_spin) {
      row.double_spin->setValue(value);
      value = row.double_spin->value();  // the value as shown (rounded to the spin box decimals)
    }
  } else {
    row.slider->setValue(sliderPosition(key, value));
  }
  updating_ = false;
  commit(key, ParamValue(value));
}

void ParameterPanel::commit(const QString& key, const ParamValue& value) {
  const std::string k = key.toStdString();
  if (params_.value(k) == value) return;
  try {
    params_.set(schema_, k, value, "parameter panel");
  } catch (const Error&) {
    // Widgets are range-limited to the schema, so this only happens on rounding at a range end;
    // show the still-valid old value rather than sending an invalid set.
    showValue(rows_[key]);
    return;
  }
  if (rulesHold()) emit parametersChanged(params_);
}

bool ParameterPanel::rulesHold() {
  QString problem;
  try {
    params_.checkRules(schema_, "parameter panel");
  } catch (const Error& e) {
    problem = QString::fromStdString(e.what());
  }
  if (rule_label_) {
    rule_label_->setText(problem);
    rule_label_->setVisible(!problem.isEmpty());
  }
  return problem.isEmpty();
}

QString ParameterPanel::ruleProblem() const { return rule_label_ ? rule_label_->text() : QString(); }

void ParameterPanel::setParameters(const ParameterSet& set) {
  for (const auto& [k, v] : set.values()) {
    if (!schema_.find(k)) continue;
    try {
      params_.set(schema_, k, v, "parameter panel");
    } catch (const Error&) {
    }
  }
  params_.setName(set.name());
  for (const Row& r : rows_) showValue(r);
  rulesHold();
}

void ParameterPanel::resetToDefaults() {
  const ParameterSet defaults(algorithm_.toStdString(), schema_);
  const bool changed = defaults != params_;
  params_ = defaults;
  for (const Row& r : rows_) showValue(r);
  rulesHold();
  if (changed) emit parametersChanged(params_);
}

}  // namespace rasor
