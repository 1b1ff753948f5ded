#pragma once
/// Paper-style charts of sweep analyses (core/experiments/analysis.h): score-matrix heat map,
/// performance profiles with scene-group boundaries, vote histogram and the combined profile of
/// several algorithms (thesis Figures 4.7 - 4.10). Built with Qt Charts (the heat map is painted
/// directly: Qt Charts has no heat-map series) and exported as PNG and SVG without a display.
///
/// This is the separate `rasor_charts` library so rasor-cli can export charts without linking
/// the VTK widgets; rasor_widgets links it too, so the GUI shows the same charts.
#include <QColor>
#include <QString>
#include <functional>
#include <vector>

#include "core/experiments/analysis.h"

class QChart;
class QPainter;
class QRectF;

namespace rasor::charts {

/// Pixel size of exported charts (PNG at this size, SVG with this view box).
constexpr int kChartWidth = 1400;
constexpr int kChartHeight = 800;

/// Perceptually ordered colour map of the heat maps (viridis, linear between 5 anchors); t in [0, 1].
QColor viridis(double t);

/// Makes sure a QApplication exists for chart rendering. Sets QT_QPA_PLATFORM=offscreen first
/// when the variable is unset, so the CLI works without a display. Call before any chart
/// function; no-op when an application object already exists.
void ensureGuiApplication();

/// Performance profiles (thesis Figure 4.7/4.9): one line per set in `sets` (column indices of
/// the normalised matrix) over the scene index; black vertical lines at scene-group boundaries.
/// The caller owns the chart.
QChart* profileChart(const ScoreMatrix& normalized, const std::vector<std::size_t>& sets, const QString& title);
/// Votes per parameter set (thesis Figure 4.8), with the vote threshold as a line when > 0.
QChart* voteChart(const AlgorithmAnalysis& analysis, int vote_threshold, const QString& title);
/// Combined profile (thesis Figure 4.10): per scene the best generic set of each algorithm in %
/// of the best algorithm, as bars, with group boundaries.
QChart* combinedChart(const CombinedProfile& combined, const QString& title);

/// Paints a heat map of `m` (rows scenes, columns sets) into `rect`: title, axis titles, colour
/// bar with the unit.
void paintHeatMap(QPainter& painter, const QRectF& rect, const ScoreMatrix& m, const QString& title);

/// Exports a chart to `<base>.png` and `<base>.svg` (SVG titled `title`). Throws IoError naming
/// the file when it cannot be written. Takes ownership of `chart`.
void exportChart(QChart* chart, const QString& base, const QString& title);
/// Exports a painted figure the same way.
void exportPainted(const std::function<void(QPainter&, const QRectF&)>& paint, const QString& base, const QString& title);

/// Writes every chart of an analysis run into `folder`: <algorithm>-heatmap, -profiles, -votes
/// (one per analysis) and combined-profile (when `combined` is given). Returns the file bases.
std::vector<QString> exportAnalysisCharts(const std::vector<AlgorithmAnalysis>& analyses, const CombinedProfile* combined,
                                          const VoteOptions& vote, const QString& folder);

}  // namespace rasor::charts
