#include "widgets/results_view.h"

#include <QChart>
#include <QChartView>
#include <QCheckBox>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QSortFilterProxyModel>
#include <QTableView>
#include <QTabWidget>
#include <QVBoxLayout>
#include <cmath>

#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "widgets/charts/sweep_charts.h"

namespace rasor {

ScoreMatrixModel::ScoreMatrixModel(QObject* parent) : QAbstractTableModel(parent) {}

void ScoreMatrixModel::setAnalysis(const AlgorithmAnalysis* analysis) {
  beginResetModel();
  analysis_ = analysis;
  endResetModel();
}

void ScoreMatrixModel::setNormalized(bool normalized) {
  if (normalized == normalized_) return;
  normalized_ = normalized;
  if (rowCount() && columnCount()) emit dataChanged(index(0, 0), index(rowCount() - 1, columnCount() - 1));
}

int ScoreMatrixModel::rowCount(const QModelIndex& parent) const {
  return parent.isValid() || !analysis_ ? 0 : static_cast<int>(analysis_->matrix.rows());
}

int ScoreMatrixModel::columnCount(const QModelIndex& parent) const {
  return parent.isValid() || !analysis_ ? 0 : static_cast<int>(analysis_->matrix.cols());
}

QVariant ScoreMatrixModel::data(const QModelIndex& index, int role) const {
  if (!analysis_ || !index.isValid()) return {};
  const double raw = analysis_->matrix.values[index.row()][index.column()];
  const double pct = analysis_->normalized.values[index.row()][index.column()];
  const double shown = normalized_ ? pct : raw;
  switch (role) {
    case Qt::DisplayRole:
      if (!std::isfinite(shown)) return QString("-");
      return normalized_ ? QString::number(shown, 'f', 1) : QString::number(shown, 'f', 3);
    case Qt::UserRole: return std::isfinite(shown) ? shown : -1.0;
    case Qt::BackgroundRole: return std::isfinite(pct) ? charts::viridis(pct / 100.0) : QColor(200, 200, 200);
    case Qt::ForegroundRole: return std::isfinite(pct) && pct > 60 ? QColor(Qt::black) : QColor(Qt::white);
    case Qt::ToolTipRole:
      return QString("%1 with %2: %3 = %4 (%5 % of the scene's best)")
          .arg(QString::fromStdString(analysis_->matrix.scenes[index.row()]),
               QString::fromStdString(analysis_->matrix.sets[index.column()]),
               QString::fromStdString(analysis_->matrix.score))
          .arg(raw, 0, 'f', 3)
          .arg(pct, 0, 'f', 1);
    default: return {};
  }
}

QVariant ScoreMatrixModel::headerData(int section, Qt::Orientation orientation, int role) const {
  if (!analysis_ || role != Qt::DisplayRole) return QAbstractTableModel::headerData(section, orientation, role);
  if (orientation == Qt::Horizontal) return QString::fromStdString(analysis_->matrix.sets[section]);
  return QString::fromStdString(analysis_->matrix.scenes[section]);
}

ResultsView::ResultsView(QWidget* parent) : QWidget(parent) {
  model_ = new ScoreMatrixModel(this);
  proxy_ = new QSortFilterProxyModel(this);
  proxy_->setSourceModel(model_);
  proxy_->setSortRole(Qt::UserRole);
  table_ = new QTableView;
  table_->setModel(proxy_);
  table_->setSortingEnabled(true);
  table_->horizontalHeader()->setDefaultSectionSize(64);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  connect(table_, &QTableView::doubleClicked, this, [this](const QModelIndex& i) { onActivated(proxy_->mapToSource(i)); });

  summary_ = new QLabel(tr("Open a results folder written by rasor-cli sweep."));
  summary_->setWordWrap(true);
  normalized_ = new QCheckBox(tr("% of the scene's best"));
  connect(normalized_, &QCheckBox::toggled, model_, &ScoreMatrixModel::setNormalized);
  auto* open = new QPushButton(tr("Open..."));
  connect(open, &QPushButton::clicked, this, [this] {
    const QString dir = QFileDialog::getExistingDirectory(this, tr("Results folder"));
    if (!dir.isEmpty()) openFolder(dir);
  });
  auto* export_button = new QPushButton(tr("Export..."));
  connect(export_button, &QPushButton::clicked, this, [this] {
    if (!analysis_) return;
    const QString dir = QFileDialog::getExistingDirectory(this, tr("Export to folder"));
    if (dir.isEmpty()) return;
    const QString base = dir + "/" + QString::fromStdString(analysis_->algorithm);
    QString error;
    if (!exportCsv(base + "-matrix.csv", &error) || !exportChart("profiles", base + "-profiles", &error) ||
        !exportChart("votes", base + "-votes", &error))
      summary_->setText(error);
  });

  profiles_ = new QChartView;
  votes_ = new QChartView;
  for (auto* v : {profiles_, votes_}) v->setRenderHint(QPainter::Antialiasing);
  tabs_ = new QTabWidget;
  tabs_->addTab(table_, tr("Score matrix"));
  tabs_->addTab(profiles_, tr("Profiles"));
  tabs_->addTab(votes_, tr("Votes"));

  auto* bar = new QHBoxLayout;
  bar->addWidget(open);
  bar->addWidget(normalized_);
  bar->addStretch();
  bar->addWidget(export_button);
  auto* layout = new QVBoxLayout(this);
  layout->addLayout(bar);
  layout->addWidget(summary_);
  layout->addWidget(tabs_, 1);
}

ResultsView::~ResultsView() {
  // The model and the charts refer to the analysis; drop them first.
  model_->setAnalysis(nullptr);
}

bool ResultsView::openFolder(const QString& folder, QString* error) {
  try {
    const StoredSweep sweep = ResultStore::load(folder.toStdString());
    auto a = std::make_unique<AlgorithmAnalysis>(analyzeSweep(sweep, AnalysisOptions{}));
    std::vector<std::string> first(sweep.scenes.size());
    for (const auto& s : sweep.scans)
      if (first[s.scene].empty()) first[s.scene] = s.source;
    model_->setAnalysis(nullptr);
    analysis_ = std::move(a);
    first_scan_ = std::move(first);
    model_->setAnalysis(analysis_.get());
    QString generic;
    for (const auto& s : analysis_->generic_sets) generic += (generic.isEmpty() ? "" : ", ") + QString::fromStdString(s.name());
    summary_->setText(tr("%1 (%2): %3 of %4 experiments, %5 scenes x %6 sets, score %7; generic sets %8 cover %9 scenes")
                          .arg(QString::fromStdString(analysis_->name), QString::fromStdString(analysis_->algorithm))
                          .arg(analysis_->experiments)
                          .arg(analysis_->expected)
                          .arg(analysis_->matrix.rows())
                          .arg(analysis_->matrix.cols())
                          .arg(QString::fromStdString(analysis_->matrix.score), generic)
                          .arg(analysis_->generic.covered));
    rebuildCharts();
    return true;
  } catch (const Error& e) {
    if (error) *error = QString::fromUtf8(e.what());
    summary_->setText(QString::fromUtf8(e.what()));
    return false;
  }
}

void ResultsView::rebuildCharts() {
  if (!analysis_) return;
  const QString alg = QString::fromStdString(analysis_->algorithm);
  // QChartView::setChart does not delete the previous chart.
  QChart* p = charts::profileChart(analysis_->normalized, analysis_->generic.chosen, tr("%1: performance profiles").arg(alg));
  QChart* old = profiles_->chart();
  profiles_->setChart(p);
  delete old;
  QChart* v = charts::voteChart(*analysis_, 0, tr("%1: votes per parameter set").arg(alg));
  old = votes_->chart();
  votes_->setChart(v);
  delete old;
}

void ResultsView::onActivated(const QModelIndex& index) {
  if (!analysis_ || !index.isValid()) return;
  const auto row = static_cast<std::size_t>(index.row()), col = static_cast<std::size_t>(index.column());
  if (row >= first_scan_.size() || col >= analysis_->sets.size()) return;
  emit experimentRequested(QString::fromStdString(first_scan_[row]), analysis_->sets[col]);
}

bool ResultsView::exportCsv(const QString& path, QString* error) const {
  if (!analysis_) return false;
  try {
    writeFileAtomic(path.toStdString(), matrixCsv(model_->normalized() ? analysis_->normalized : analysis_->matrix));
    return true;
  } catch (const Error& e) {
    if (error) *error = QString::fromUtf8(e.what());
    return false;
  }
}

bool ResultsView::exportChart(const QString& which, const QString& base, QString* error) const {
  if (!analysis_) return false;
  const QString alg = QString::fromStdString(analysis_->algorithm);
  try {
    if (which == "profiles") {
      const QString title = tr("%1: performance profiles of the generic parameter sets (%2)")
                                .arg(alg, QString::fromStdString(analysis_->matrix.score));
      charts::exportChart(charts::profileChart(analysis_->normalized, analysis_->generic.chosen, title), base, title);
    } else if (which == "votes") {
      const QString title = tr("%1: votes per parameter set").arg(alg);
      charts::exportChart(charts::voteChart(*analysis_, 0, title), base, title);
    } else {
      if (error) *error = tr("unknown chart '%1' (profiles, votes)").arg(which);
      return false;
    }
    return true;
  } catch (const Error& e) {
    if (error) *error = QString::fromUtf8(e.what());
    return false;
  }
}

}  // namespace rasor
