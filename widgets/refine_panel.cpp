#include "widgets/refine_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QFormLayout>
#include <QLabel>
#include <QSpinBox>
#include <QVBoxLayout>

#include <algorithm>

#include "core/segmentation/segmenter.h"
#include "core/selection/recursive.h"

namespace rasor {

namespace {
// The colour-based segmentation splits what a geometric first stage joined (two touching
// boxes of different colour), which is what refinement is for (thesis section 3.6).
constexpr const char* kDefaultStage = "cbs";
}  // namespace

RefinePanel::RefinePanel(QWidget* parent) : QGroupBox(tr("Refine unrecognised candidates"), parent) {
  setObjectName("refineGroup");
  setCheckable(true);
  setChecked(false);
  const RecursionOptions defaults;
  // Unchecked, the box is one line: every line it takes is a parameter slider row less.
  setFlat(true);
  auto* outer = new QVBoxLayout(this);
  outer->setContentsMargins(0, 0, 0, 0);
  auto* body = new QWidget(this);
  body->setObjectName("refineBody");
  body->setVisible(false);
  outer->addWidget(body);
  auto* form = new QFormLayout(body);
  form->setContentsMargins(0, 0, 0, 0);
  algorithm_ = new QComboBox(body);
  algorithm_->setObjectName("refineAlgorithmCombo");
  algorithm_->setToolTip(tr("Algorithm (with its defaults) that segments an unrecognised candidate again"));
  for (const auto& n : SegmenterRegistry::instance().names()) algorithm_->addItem(QString::fromStdString(n));
  if (const int i = algorithm_->findText(kDefaultStage); i >= 0) algorithm_->setCurrentIndex(i);
  depth_ = new QSpinBox(body);
  depth_->setObjectName("refineDepthSpin");
  depth_->setRange(1, kMaxRecursionDepth);
  depth_->setValue(std::max(1, defaults.max_depth));
  depth_->setToolTip(tr("Refinement levels below the scene"));
  min_points_ = new QSpinBox(body);
  min_points_->setObjectName("refineMinPointsSpin");
  min_points_->setRange(1, kMaxRecursionMinPoints);
  min_points_->setValue(defaults.min_points);
  min_points_->setSuffix(tr(" points"));
  min_points_->setToolTip(tr("Candidates with fewer input points are not segmented again"));
  auto label = [body](const QString& text, const char* name) {
    auto* l = new QLabel(text, body);
    l->setObjectName(name);
    return l;
  };
  form->addRow(label(tr("Stage"), "refineStageLabel"), algorithm_);
  form->addRow(label(tr("Depth"), "refineDepthLabel"), depth_);
  form->addRow(label(tr("Minimum size"), "refineMinPointsLabel"), min_points_);
  join_ = new QCheckBox(tr("Join parts of known objects"), body);
  join_->setObjectName("refineJoinCheck");
  join_->setChecked(defaults.join);
  join_->setToolTip(tr("Join touching candidates whose union is recognised as a known object (one that a stage cut "
                       "into parts), matching it no worse than a known part did"));
  form->addRow(join_);
  connect(join_, &QCheckBox::toggled, this, [this] {
    if (isChecked()) emit changed();
  });
  connect(this, &QGroupBox::toggled, this, [this, body, outer](bool on) {
    body->setVisible(on);
    outer->setContentsMargins(on ? QMargins(6, 2, 6, 2) : QMargins());
    emit changed();
  });
  connect(algorithm_, &QComboBox::currentTextChanged, this, [this] {
    if (isChecked()) emit changed();
  });
  for (QSpinBox* s : {depth_, min_points_})
    connect(s, &QSpinBox::valueChanged, this, [this] {
      if (isChecked()) emit changed();
    });
}

std::optional<Refinement> RefinePanel::refinement() const {
  if (!isChecked() || !isEnabled()) return std::nullopt;
  const Segmenter* s = SegmenterRegistry::instance().find(algorithm_->currentText().toStdString());
  if (!s) return std::nullopt;
  Refinement r;
  r.stages.emplace_back(s->name(), s->schema());
  r.options.max_depth = depth_->value();
  r.options.min_points = min_points_->value();
  r.options.join = join_->isChecked();
  return r;
}

bool RefinePanel::setRefinement(const QString& algorithm, int depth, int min_points) {
  const int i = algorithm_->findText(algorithm);
  if (i < 0) return false;
  {
    const QSignalBlocker block(this);
    algorithm_->setCurrentIndex(i);
    depth_->setValue(depth);
    min_points_->setValue(min_points);
    setChecked(true);
  }
  findChild<QWidget*>("refineBody")->setVisible(true);  // toggled was blocked
  layout()->setContentsMargins(6, 2, 6, 2);
  emit changed();
  return true;
}

void RefinePanel::turnOff() { setChecked(false); }

void RefinePanel::setModelAvailable(bool available) {
  setEnabled(available);
  setToolTip(available ? QString() : tr("Refinement needs a recognition model to tell known from unknown candidates"));
}

}  // namespace rasor
