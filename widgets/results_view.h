#pragma once
/// Results view of a sweep folder (issue 8, GUI): the score matrix as a sortable heat-map table
/// (rows scenes, columns parameter sets; cell colour = % of the scene's best), the profile and
/// vote charts of the same analysis, and export of the matrix (CSV) and the charts (PNG, SVG).
/// Double-clicking a cell asks the application to open that scene with that parameter set.
#include <QAbstractTableModel>
#include <QString>
#include <QWidget>
#include <memory>

#include "core/experiments/analysis.h"
#include "widgets/segmentation_worker.h"  // Q_DECLARE_METATYPE(rasor::ParameterSet)

class QChartView;
class QLabel;
class QSortFilterProxyModel;
class QTableView;
class QTabWidget;
class QCheckBox;

namespace rasor {

/// Table model of an analysis: Qt::DisplayRole the mean score (or % of the row's best when
/// `normalized`), Qt::BackgroundRole the heat-map colour, Qt::UserRole the number for sorting.
class ScoreMatrixModel : public QAbstractTableModel {
  Q_OBJECT

 public:
  explicit ScoreMatrixModel(QObject* parent = nullptr);
  void setAnalysis(const AlgorithmAnalysis* analysis);
  void setNormalized(bool normalized);
  bool normalized() const { return normalized_; }

  int rowCount(const QModelIndex& parent = {}) const override;
  int columnCount(const QModelIndex& parent = {}) const override;
  QVariant data(const QModelIndex& index, int role) const override;
  QVariant headerData(int section, Qt::Orientation orientation, int role) const override;

 private:
  const AlgorithmAnalysis* analysis_ = nullptr;
  bool normalized_ = false;
};

class ResultsView : public QWidget {
  Q_OBJECT

 public:
  explicit ResultsView(QWidget* parent = nullptr);
  ~ResultsView() override;

  /// Loads and analyses a results folder; on failure shows nothing new and returns false with
  /// the one-line error in `error`.
  bool openFolder(const QString& folder, QString* error = nullptr);
  const AlgorithmAnalysis* analysis() const { return analysis_.get(); }
  QTableView* table() const { return table_; }
  ScoreMatrixModel* model() const { return model_; }

  /// Writes the score matrix as CSV; false (and `error`) when it cannot be written.
  bool exportCsv(const QString& path, QString* error = nullptr) const;
  /// Writes `<base>.png` and `<base>.svg` of chart `which` ("profiles" or "votes").
  bool exportChart(const QString& which, const QString& base, QString* error = nullptr) const;

 signals:
  /// The user double-clicked a cell: open `scan_path` (first scan of the scene) with `set`.
  void experimentRequested(const QString& scan_path, const rasor::ParameterSet& set);

 private:
  void rebuildCharts();
  void onActivated(const QModelIndex& index);

  std::unique_ptr<AlgorithmAnalysis> analysis_;
  std::vector<std::string> first_scan_;  ///< per scene row: path of its first scan
  ScoreMatrixModel* model_ = nullptr;
  QSortFilterProxyModel* proxy_ = nullptr;
  QTableView* table_ = nullptr;
  QTabWidget* tabs_ = nullptr;
  QChartView* profiles_ = nullptr;
  QChartView* votes_ = nullptr;
  QLabel* summary_ = nullptr;
  QCheckBox* normalized_ = nullptr;
};

}  // namespace rasor
