#include "widgets/charts/sweep_charts.h"

#include <QApplication>
#include <QAreaSeries>
#include <QCategoryAxis>
#include <QChart>
#include <QDir>
#include <QFileInfo>
#include <QGraphicsScene>
#include <QImage>
#include <QLegendMarker>
#include <QLineSeries>
#include <QPainter>
#include <QSvgGenerator>
#include <QValueAxis>
#include <algorithm>
#include <cmath>
#include <memory>

#include "core/common/error.h"
#include "core/experiments/scores.h"

namespace rasor::charts {

namespace {

QFont font(int px, bool bold = false) {
  QFont f("DejaVu Sans");
  f.setPixelSize(px);
  f.setBold(bold);
  return f;
}

/// Distinct, print-friendly line colours (Okabe-Ito).
QColor paletteColor(std::size_t i) {
  static const QColor c[] = {QColor(0, 114, 178), QColor(213, 94, 0),   QColor(0, 158, 115), QColor(204, 121, 167),
                             QColor(230, 159, 0), QColor(86, 180, 233), QColor(240, 228, 66), QColor(0, 0, 0)};
  return c[i % 8];
}

/// Thesis colours for the combined profile: ScI red, CbS green, others from the palette.
QColor algorithmColor(const std::string& algorithm, std::size_t i) {
  if (algorithm == "sci") return QColor(200, 30, 30);
  if (algorithm == "cbs") return QColor(30, 150, 50);
  return paletteColor(i + 2);
}

void styleChart(QChart* chart, const QString& title) {
  chart->setTitle(title);
  chart->setTitleFont(font(20, true));
  chart->setTitleBrush(Qt::black);
  chart->setBackgroundBrush(Qt::white);
  chart->setBackgroundRoundness(0);
  chart->setAnimationOptions(QChart::NoAnimation);
  chart->legend()->setFont(font(13));
  chart->legend()->setLabelColor(Qt::black);
  chart->legend()->setAlignment(Qt::AlignBottom);
  chart->setMargins(QMargins(10, 10, 20, 10));
}

void styleAxis(QAbstractAxis* axis, const QString& title) {
  axis->setTitleText(title);
  axis->setTitleFont(font(15));
  axis->setTitleBrush(Qt::black);
  axis->setLabelsFont(font(12));
  axis->setLinePen(QPen(Qt::black, 1));
  axis->setLabelsColor(Qt::black);
}

QValueAxis* valueAxis(const QString& title, double lo, double hi) {
  auto* a = new QValueAxis;
  styleAxis(a, title);
  a->setRange(lo, hi);
  a->setGridLineColor(QColor(220, 220, 220));
  return a;
}

/// X axis over scene indices, with the groups named on a second axis above the plot.
void addSceneAxes(QChart* chart, const std::vector<std::string>& groups, QValueAxis** x_out) {
  const double n = static_cast<double>(groups.size());
  auto* x = valueAxis("scene index", -0.5, n - 0.5);
  x->setLabelFormat("%d");
  x->setTickType(QValueAxis::TicksDynamic);
  x->setTickAnchor(0);
  x->setTickInterval(n > 40 ? 5 : (n > 15 ? 2 : 1));
  chart->addAxis(x, Qt::AlignBottom);
  auto* g = new QCategoryAxis;
  styleAxis(g, "scene group");
  g->setLabelsPosition(QCategoryAxis::AxisLabelsPositionCenter);
  g->setStartValue(-0.5);
  g->setRange(-0.5, n - 0.5);
  g->setGridLineVisible(false);
  for (std::size_t r = 0; r < groups.size(); ++r)
    if (r + 1 == groups.size() || groups[r + 1] != groups[r])
      g->append(QString::fromStdString(groups[r].empty() ? "-" : groups[r]) + QString(r + 1 < groups.size() ? "" : " "),
                static_cast<double>(r) + 0.5);
  chart->addAxis(g, Qt::AlignTop);
  *x_out = x;
}

/// Black vertical lines between scene groups (thesis Figure 4.10), hidden from the legend.
void addBoundaries(QChart* chart, const std::vector<std::size_t>& bounds, QValueAxis* x, QValueAxis* y, double top) {
  for (std::size_t b : bounds) {
    auto* s = new QLineSeries;
    s->append(b - 0.5, 0);
    s->append(b - 0.5, top);
    s->setPen(QPen(Qt::black, 1.5));
    chart->addSeries(s);
    s->attachAxis(x);
    s->attachAxis(y);
    for (auto* m : chart->legend()->markers(s)) m->setVisible(false);
  }
}

/// Bars drawn as an area series on a value axis (so 180 sets keep a readable numeric axis).
QAreaSeries* bars(const std::vector<double>& values, double offset, double width, const QColor& colour, const QString& name) {
  auto* upper = new QLineSeries;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double v = std::isfinite(values[i]) ? values[i] : 0.0;
    const double x0 = static_cast<double>(i) + offset - width / 2, x1 = x0 + width;
    upper->append(x0, 0);
    upper->append(x0, v);
    upper->append(x1, v);
    upper->append(x1, 0);
  }
  auto* area = new QAreaSeries(upper);
  area->setName(name);
  area->setColor(colour);
  area->setBorderColor(colour.darker(130));
  QPen pen(colour.darker(130));
  pen.setWidthF(0.5);
  area->setPen(pen);
  return area;
}

void renderScene(QGraphicsScene& scene, const QString& base, const QString& title) {
  const QRectF rect(0, 0, kChartWidth, kChartHeight);
  QImage img(kChartWidth, kChartHeight, QImage::Format_ARGB32);
  img.fill(Qt::white);
  {
    QPainter p(&img);
    p.setRenderHint(QPainter::Antialiasing);
    p.setRenderHint(QPainter::TextAntialiasing);
    scene.render(&p, rect, rect);
  }
  const QString png = base + ".png";
  if (!img.save(png, "PNG")) throw IoError(png.toStdString(), "", "cannot write PNG");
  const QString svg = base + ".svg";
  QSvgGenerator gen;
  gen.setFileName(svg);
  gen.setSize(QSize(kChartWidth, kChartHeight));
  gen.setViewBox(rect);
  gen.setTitle(title);
  gen.setDescription("Generated by RASOR " RASOR_VERSION);
  {
    QPainter p;
    if (!p.begin(&gen)) throw IoError(svg.toStdString(), "", "cannot write SVG");
    scene.render(&p, rect, rect);
  }
  if (!QFileInfo(svg).size()) throw IoError(svg.toStdString(), "", "SVG is empty");
}

/// A QGraphicsItem that runs a paint function (heat maps in a scene, like the charts).
class PaintItem : public QGraphicsItem {
 public:
  explicit PaintItem(std::function<void(QPainter&, const QRectF&)> f) : f_(std::move(f)) {}
  QRectF boundingRect() const override { return QRectF(0, 0, kChartWidth, kChartHeight); }
  void paint(QPainter* p, const QStyleOptionGraphicsItem*, QWidget*) override { f_(*p, boundingRect()); }

 private:
  std::function<void(QPainter&, const QRectF&)> f_;
};


}  // namespace

QColor viridis(double t) {
  static const double a[5][3] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  t = std::clamp(t, 0.0, 1.0) * 4;
  const int i = std::min(3, static_cast<int>(t));
  const double f = t - i;
  return QColor::fromRgbF(static_cast<float>((a[i][0] + f * (a[i + 1][0] - a[i][0])) / 255),
                          static_cast<float>((a[i][1] + f * (a[i + 1][1] - a[i][1])) / 255),
                          static_cast<float>((a[i][2] + f * (a[i + 1][2] - a[i][2])) / 255));
}

void ensureGuiApplication() {
  if (QCoreApplication::instance()) return;
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  static int argc = 1;
  static char arg0[] = "rasor";
  static char* argv[] = {arg0, nullptr};
  static QApplication* app = new QApplication(argc, argv);  // lives until exit
  (void)app;
}

QChart* profileChart(const ScoreMatrix& normalized, const std::vector<std::size_t>& sets, const QString& title) {
  auto* chart = new QChart;
  styleChart(chart, title);
  QValueAxis* x = nullptr;
  addSceneAxes(chart, normalized.groups, &x);
  auto* y = valueAxis("score in % of the best set on the scene", 0, 105);
  y->setLabelFormat("%d");
  y->setTickType(QValueAxis::TicksDynamic);
  y->setTickAnchor(0);
  y->setTickInterval(10);
  chart->addAxis(y, Qt::AlignLeft);
  std::vector<double> combined(normalized.rows(), 0.0);
  for (std::size_t k = 0; k < sets.size(); ++k) {
    auto* s = new QLineSeries;
    s->setName(QString::fromStdString(normalized.sets[sets[k]]));
    const auto col = normalized.column(sets[k]);
    for (std::size_t r = 0; r < col.size(); ++r) {
      const double v = std::isfinite(col[r]) ? col[r] : 0.0;
      s->append(static_cast<double>(r), v);
      combined[r] = std::max(combined[r], v);
    }
    s->setPen(QPen(paletteColor(k), 2));
    s->setPointsVisible(normalized.rows() <= 60);
    chart->addSeries(s);
    s->attachAxis(x);
    s->attachAxis(y);
  }
  if (sets.size() > 1) {
    auto* s = new QLineSeries;
    s->setName("combined (best of these sets)");
    for (std::size_t r = 0; r < combined.size(); ++r) s->append(static_cast<double>(r), combined[r]);
    QPen pen(Qt::black, 2.5, Qt::DashLine);
    s->setPen(pen);
    chart->addSeries(s);
    s->attachAxis(x);
    s->attachAxis(y);
  }
  addBoundaries(chart, normalized.groupBoundaries(), x, y, 105);
  return chart;
}

QChart* voteChart(const AlgorithmAnalysis& a, int vote_threshold, const QString& title) {
  auto* chart = new QChart;
  styleChart(chart, title);
  const double n = static_cast<double>(a.votes.votes.size());
  auto* x = valueAxis("parameter set index", -0.5, std::max(0.5, n - 0.5));
  x->setLabelFormat("%d");
  x->setTickType(QValueAxis::TicksDynamic);
  x->setTickAnchor(0);
  x->setTickInterval(n > 100 ? 20 : (n > 30 ? 5 : 1));
  chart->addAxis(x, Qt::AlignBottom);
  const double top = std::max(1.0, static_cast<double>(a.matrix.rows()));
  auto* y = valueAxis("votes (scenes within the vote fraction of their best)", 0, top);
  y->setLabelFormat("%d");
  y->setTickType(QValueAxis::TicksDynamic);
  y->setTickAnchor(0);
  y->setTickInterval(std::max(1.0, std::ceil(top / 10)));
  chart->addAxis(y, Qt::AlignLeft);
  std::vector<double> all(a.votes.votes.begin(), a.votes.votes.end()), chosen(all.size(), 0.0);
  for (std::size_t c : a.generic.chosen) {
    chosen[c] = all[c];
    all[c] = 0;
  }
  for (auto* s : {bars(all, 0, 0.8, paletteColor(0), "votes"), bars(chosen, 0, 0.8, paletteColor(1), "chosen generic sets")}) {
    chart->addSeries(s);
    s->attachAxis(x);
    s->attachAxis(y);
  }
  if (vote_threshold > 0) {
    auto* t = new QLineSeries;
    t->setName(QString("vote threshold (%1)").arg(vote_threshold));
    t->append(-0.5, vote_threshold);
    t->append(n - 0.5, vote_threshold);
    t->setPen(QPen(QColor(200, 0, 0), 2, Qt::DashLine));
    chart->addSeries(t);
    t->attachAxis(x);
    t->attachAxis(y);
  }
  return chart;
}

QChart* combinedChart(const CombinedProfile& c, const QString& title) {
  auto* chart = new QChart;
  styleChart(chart, title);
  QValueAxis* x = nullptr;
  addSceneAxes(chart, c.groups, &x);
  auto* y = valueAxis("best generic set in % of the best algorithm", 0, 105);
  y->setLabelFormat("%d");
  y->setTickType(QValueAxis::TicksDynamic);
  y->setTickAnchor(0);
  y->setTickInterval(10);
  chart->addAxis(y, Qt::AlignLeft);
  const double width = 0.8 / std::max<std::size_t>(1, c.algorithms.size());
  for (std::size_t a = 0; a < c.algorithms.size(); ++a) {
    const double offset = -0.4 + width * (a + 0.5);
    auto* s = bars(c.relative[a], offset, width, algorithmColor(c.algorithms[a], a),
                   QString("%1 (wins %2 of %3 scenes)").arg(QString::fromStdString(c.algorithms[a])).arg(c.wins[a]).arg(c.scenes.size()));
    chart->addSeries(s);
    s->attachAxis(x);
    s->attachAxis(y);
  }
  addBoundaries(chart, c.groupBoundaries(), x, y, 105);
  return chart;
}

void paintHeatMap(QPainter& p, const QRectF& rect, const ScoreMatrix& m, const QString& title) {
  p.save();
  p.fillRect(rect, Qt::white);
  p.setRenderHint(QPainter::TextAntialiasing);
  p.setPen(Qt::black);
  p.setFont(font(20, true));
  const QRectF title_rect(rect.left(), rect.top() + 10, rect.width(), 34);
  p.drawText(title_rect, Qt::AlignCenter, title);
  const bool row_labels = m.rows() <= 60;
  const double left = rect.left() + (row_labels ? 150 : 80), right = rect.right() - 140;
  const double top = rect.top() + 60, bottom = rect.bottom() - 80;
  const QRectF plot(left, top, std::max(1.0, right - left), std::max(1.0, bottom - top));
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& row : m.values)
    for (double v : row)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (m.unit == "%") lo = 0, hi = 100;
  if (hi <= lo) hi = lo + 1;
  const double cw = plot.width() / std::max<std::size_t>(1, m.cols()), rh = plot.height() / std::max<std::size_t>(1, m.rows());
  for (std::size_t r = 0; r < m.rows(); ++r)
    for (std::size_t c = 0; c < m.cols(); ++c) {
      const double v = m.values[r][c];
      const QRectF cell(plot.left() + c * cw, plot.top() + r * rh, cw + 0.5, rh + 0.5);
      p.fillRect(cell, std::isfinite(v) ? viridis((v - lo) / (hi - lo)) : QColor(200, 200, 200));
    }
  p.setPen(QPen(Qt::white, 2));
  for (std::size_t b : m.groupBoundaries()) p.drawLine(QPointF(plot.left(), plot.top() + b * rh), QPointF(plot.right(), plot.top() + b * rh));
  p.setPen(QPen(Qt::black, 1));
  p.drawRect(plot);
  // Row labels (scene names) or indices.
  p.setFont(font(std::clamp(static_cast<int>(rh * 0.8), 8, 12)));
  const std::size_t row_step = row_labels ? 1 : std::max<std::size_t>(1, m.rows() / 20);
  for (std::size_t r = 0; r < m.rows(); r += row_step)
    p.drawText(QRectF(rect.left(), plot.top() + r * rh, plot.left() - rect.left() - 6, rh), Qt::AlignRight | Qt::AlignVCenter,
               row_labels ? QString::fromStdString(m.scenes[r]) : QString::number(r));
  // Column indices.
  p.setFont(font(12));
  const std::size_t col_step = std::max<std::size_t>(1, m.cols() / 20);
  for (std::size_t c = 0; c < m.cols(); c += col_step)
    p.drawText(QRectF(plot.left() + c * cw - 20, plot.bottom() + 4, cw + 40, 18), Qt::AlignHCenter | Qt::AlignTop, QString::number(c));
  p.setFont(font(15));
  p.drawText(QRectF(plot.left(), plot.bottom() + 30, plot.width(), 24), Qt::AlignCenter, "parameter set index");
  p.save();
  p.translate(rect.left() + 18, plot.center().y());
  p.rotate(-90);
  p.drawText(QRectF(-plot.height() / 2, -12, plot.height(), 24), Qt::AlignCenter, "scene");
  p.restore();
  // Colour bar.
  const QRectF bar(rect.right() - 115, plot.top(), 24, plot.height());
  for (int i = 0; i < 100; ++i)
    p.fillRect(QRectF(bar.left(), bar.bottom() - (i + 1) * bar.height() / 100, bar.width(), bar.height() / 100 + 0.5), viridis(i / 99.0));
  p.setPen(Qt::black);
  p.drawRect(bar);
  p.setFont(font(12));
  for (int k = 0; k <= 4; ++k) {
    const double v = lo + (hi - lo) * k / 4;
    p.drawText(QRectF(bar.right() + 4, bar.bottom() - k * bar.height() / 4 - 9, 60, 18), Qt::AlignLeft | Qt::AlignVCenter,
               QString::number(v, 'g', 3));
  }
  p.save();
  p.translate(rect.right() - 128, plot.center().y());
  p.rotate(-90);
  p.setFont(font(14));
  const QString label = m.unit == "%" ? QString::fromStdString(m.score) + " in % of the scene's best"
                                      : QString::fromStdString(scoreLabel(m.score));
  p.drawText(QRectF(-plot.height() / 2, -12, plot.height(), 24), Qt::AlignCenter, label);
  p.restore();
  p.restore();
}

void exportChart(QChart* chart, const QString& base, const QString& title) {
  QGraphicsScene scene;
  scene.addItem(chart);  // the scene owns and deletes the chart
  chart->setGeometry(0, 0, kChartWidth, kChartHeight);
  scene.setSceneRect(0, 0, kChartWidth, kChartHeight);
  renderScene(scene, base, title);
}

void exportPainted(const std::function<void(QPainter&, const QRectF&)>& paint, const QString& base, const QString& title) {
  QGraphicsScene scene;
  scene.addItem(new PaintItem(paint));
  scene.setSceneRect(0, 0, kChartWidth, kChartHeight);
  renderScene(scene, base, title);
}

std::vector<QString> exportAnalysisCharts(const std::vector<AlgorithmAnalysis>& analyses, const CombinedProfile* combined,
                                          const VoteOptions& vote, const QString& folder) {
  ensureGuiApplication();
  QDir().mkpath(folder);
  std::vector<QString> out;
  for (const auto& a : analyses) {
    const QString alg = QString::fromStdString(a.algorithm);
    const QString score = QString::fromStdString(a.matrix.score);
    const QString base = folder + "/" + alg;
    const QString heat_title = QString("%1: %2 per scene and parameter set (mean over scans)").arg(alg, score);
    exportPainted([&](QPainter& p, const QRectF& r) { paintHeatMap(p, r, a.matrix, heat_title); }, base + "-heatmap", heat_title);
    const QString prof_title = QString("%1: performance profiles of the generic parameter sets (%2)").arg(alg, score);
    exportChart(profileChart(a.normalized, a.generic.chosen, prof_title), base + "-profiles", prof_title);
    const QString vote_title = QString("%1: votes per parameter set (%2 % of the scene's best)")
                                   .arg(alg)
                                   .arg(100.0 * vote.vote_fraction, 0, 'g', 3);
    exportChart(voteChart(a, vote.vote_threshold, vote_title), base + "-votes", vote_title);
    out.push_back(base + "-heatmap");
    out.push_back(base + "-profiles");
    out.push_back(base + "-votes");
  }
  if (combined) {
    QString algs;
    for (const auto& n : combined->algorithms) algs += (algs.isEmpty() ? "" : " vs ") + QString::fromStdString(n);
    const QString title = QString("Combined profile of the generic sets: %1 (%2)").arg(algs, QString::fromStdString(combined->score));
    exportChart(combinedChart(*combined, title), folder + "/combined-profile", title);
    out.push_back(folder + "/combined-profile");
  }
  return out;
}

}  // namespace rasor::charts
