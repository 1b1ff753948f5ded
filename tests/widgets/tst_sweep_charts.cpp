// Sweep charts (widgets/charts): exported PNGs are the promised size and not blank (the data's
// colours are there), SVGs carry the chart and axis titles as text.
#include <QFile>
#include <QImage>
#include <QSet>
#include <QtTest>

#include <cmath>
#include <filesystem>

#include "common/testdata.h"
#include "core/experiments/analysis.h"
#include "core/segmentation/segmenter.h"
#include "widgets/charts/sweep_charts.h"

using namespace rasor;

namespace {

/// An in-memory store: `scores[set][scene]`, one scan per scene, two scene groups.
StoredSweep store(const std::string& algorithm, const std::vector<std::vector<double>>& scores) {
  const Segmenter& seg = SegmenterRegistry::instance().get(algorithm);
  StoredSweep s;
  s.folder = "mem-" + algorithm;
  s.algorithm = algorithm;
  s.score_names = {"overlap_f"};
  const std::size_t scenes = scores.front().size();
  for (std::size_t r = 0; r < scenes; ++r) {
    s.scenes.push_back({"scene" + std::to_string(r), r < scenes / 2 ? "tabletop" : "shelf", ""});
    s.scans.push_back({r, 0, ""});
  }
  for (std::size_t k = 0; k < scores.size(); ++k) {
    ParameterSet p = seg.defaults();
    p.setName(algorithm + "-" + std::to_string(k));
    s.sets.push_back(p);
    for (std::size_t r = 0; r < scenes; ++r) {
      ExperimentResult e;
      e.set = k, e.scan = r, e.scores = {scores[k][r]};
      s.results.push_back(e);
    }
  }
  return s;
}

/// Pixels that are neither white nor grey, i.e. drawn with a data colour.
int colouredPixels(const QImage& img, QSet<QRgb>* colours) {
  int n = 0;
  for (int y = 0; y < img.height(); y += 2)
    for (int x = 0; x < img.width(); x += 2) {
      const QColor c = img.pixelColor(x, y);
      if (std::max({c.red(), c.green(), c.blue()}) - std::min({c.red(), c.green(), c.blue()}) > 40) {
        ++n;
        colours->insert(c.rgb() & 0xf0f0f0);
      }
    }
  return n;
}

QString readText(const QString& path) {
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly)) return {};
  return QString::fromUtf8(f.readAll());
}

}  // namespace

class TestSweepCharts : public QObject {
  Q_OBJECT

 private slots:
  void exportsPaperCharts() {
    AnalysisOptions o;
    o.generic.max_sets = 2;
    const AlgorithmAnalysis cbs = analyzeSweep(
        store("cbs", {{0.9, 0.8, 0.2, 0.3, 0.1, 0.5}, {0.2, 0.3, 0.9, 0.8, 0.7, 0.1}, {0.5, 0.5, 0.5, 0.5, 0.5, 0.5}}), o);
    const AlgorithmAnalysis sci = analyzeSweep(store("sci", {{0.95, 0.9, 0.1, 0.1, 0.2, 0.9}, {0.3, 0.3, 0.3, 0.3, 0.9, 0.2}}), o);
    const CombinedProfile combined = combineProfiles({cbs, sci});
    const QString dir = QString::fromStdString(test::outputPath("sweep_charts"));
    std::filesystem::remove_all(dir.toStdString());
    const auto bases = charts::exportAnalysisCharts({cbs, sci}, &combined, VoteOptions{}, dir);
    QCOMPARE(bases.size(), std::size_t(7));
    for (const QString& base : bases) {
      QImage img(base + ".png");
      QVERIFY2(!img.isNull(), qPrintable(base));
      QCOMPARE(img.size(), QSize(charts::kChartWidth, charts::kChartHeight));
      QSet<QRgb> colours;
      const int n = colouredPixels(img, &colours);
      // Not blank: data colours cover a visible share (lines: about 1 %), more than one of them.
      QVERIFY2(n > img.width() * img.height() / 4 / 500, qPrintable(base + ": " + QString::number(n)));
      QVERIFY2(colours.size() >= 2, qPrintable(base));
      const QString svg = readText(base + ".svg");
      QVERIFY2(svg.startsWith("<?xml") && svg.contains("<svg") && svg.contains("</svg>"), qPrintable(base));
    }
    const QString combined_svg = readText(dir + "/combined-profile.svg");
    QVERIFY(combined_svg.contains("Combined profile of the generic sets: cbs vs sci (overlap_f)"));
    QVERIFY(combined_svg.contains("best generic set in % of the best algorithm"));
    QVERIFY(combined_svg.contains("scene index"));
    QVERIFY(combined_svg.contains("tabletop") && combined_svg.contains("shelf"));  // group names
    QVERIFY(combined_svg.contains("cbs (wins"));                                   // legend
    const QString profiles = readText(dir + "/cbs-profiles.svg");
    QVERIFY(profiles.contains("cbs: performance profiles of the generic parameter sets"));
    QVERIFY(profiles.contains("combined (best of these sets)"));
    const QString heat = readText(dir + "/cbs-heatmap.svg");
    QVERIFY(heat.contains("cbs: overlap_f per scene and parameter set"));
    QVERIFY(heat.contains("parameter set index") && heat.contains("scene5"));
    QVERIFY(readText(dir + "/sci-votes.svg").contains("votes (scenes within the vote fraction of their best)"));

    // The combined profile shows both thesis colours (ScI red, CbS green).
    const QImage img(dir + "/combined-profile.png");
    bool red = false, green = false;
    for (int y = 0; y < img.height(); y += 3)
      for (int x = 0; x < img.width(); x += 3) {
        const QColor c = img.pixelColor(x, y);
        red |= c.red() > 180 && c.green() < 60 && c.blue() < 60;
        green |= c.green() > 130 && c.red() < 60 && c.blue() < 80;
      }
    QVERIFY(red && green);
  }
};

QTEST_MAIN(TestSweepCharts)
#include "tst_sweep_charts.moc"
