// `auto` on real mOSD learn scans: the shipped chooser reaches a minimum overlap F on one scan
// of every category, and inside the protocol the fitted auto's real segmentation of a held-out
// scan scores exactly what the protocol's cached figure says (the cache is no shortcut).
#include <QtTest>

#include "common/testdata.h"
#include "core/selection/auto_chooser.h"
#include "core/selection/crossval.h"
#include "core/io/scan.h"
#include "core/scoring/evaluate.h"
#include "core/scoring/metrics.h"
#include "core/segmentation/segmenter.h"

using namespace rasor;

namespace {

double overlap(const Scan& scan, const Segmentation& s) {
  std::vector<std::uint8_t> valid(scan.size());
  for (std::size_t i = 0; i < scan.size(); ++i) valid[i] = std::isfinite(scan.cloud->points[i].z) ? 1 : 0;
  return evaluateSegmentation(scan.groundTruthObjects(), s.labels, scan.cloud->width, scan.cloud->height, valid).overlap_f;
}

}  // namespace

class TestAutoReal : public QObject {
  Q_OBJECT
 private slots:
  void shippedAutoSegmentsEveryCategory() {
    const Segmenter& a = SegmenterRegistry::instance().get("auto");
    double sum = 0;
    for (const char* name : {"learn3", "learn20", "learn28", "learn40"}) {
      RASOR_REQUIRE_DATA(QString("mosd/learn/") + name + ".pcd");
      const Scan scan = loadScan(test::dataFile(QString("mosd/learn/") + name + ".pcd"));
      const Segmentation s = a.segment(scan, a.defaults());
      const double f = overlap(scan, s);
      // The run says what it chose and why: every other candidate's predicted gain over the
      // default, and the margin it had to beat.
      const auto& notes = s.diagnostics.notes;
      QVERIFY(notes.size() >= 2);
      const std::string& chose = notes[notes.size() - 2];
      const std::string& why = notes.back();
      const AutoChooser& ch = AutoChooser::shipped();
      QVERIFY2(chose.rfind("auto (consensus) chose ", 0) == 0, chose.c_str());
      if (ch.neverSwitches()) {
        // A chooser that never switches runs its default alone and says so.
        QCOMPARE(chose, "auto (consensus) chose " + ch.labels()[ch.defaultCandidate()]);
        QVERIFY2(why.rfind("the chooser never leaves " + ch.labels()[ch.defaultCandidate()], 0) == 0, why.c_str());
        QCOMPARE(s.timings.size(), std::size_t(1));
      } else {
        QVERIFY2(why.rfind("predicted F gain over " + ch.labels()[ch.defaultCandidate()] + ":", 0) == 0, why.c_str());
        for (std::size_t c = 0; c < ch.labels().size(); ++c)
          if (static_cast<int>(c) != ch.defaultCandidate())
            QVERIFY2(why.find(" " + ch.labels()[c] + " ") != std::string::npos, why.c_str());
      }
      qInfo("%s: auto overlap F %.3f (%s; %s; %.1f ms)", name, f, chose.c_str(), why.c_str(), s.totalMs());
      QVERIFY2(f >= 0.80, name);
      sum += f;
    }
    QVERIFY2(sum / 4 >= 0.90, qPrintable(QString::number(sum / 4)));
  }

  // `make auto-chooser` and `make crossval` run the default candidates; the shipped file must be
  // fitted on those, or the protocol table would describe another auto than `segment -a auto`.
  void shippedChooserRunsTheDefaultCandidates() {
    std::vector<std::string> shipped = AutoChooser::shipped().labels();
    QCOMPARE(shipped, defaultAutoCandidateLabels(true));
  }

  void protocolFigureIsTheRealSegmentation() {
    RASOR_REQUIRE_DATA("mosd/learn/learn44.pcd");
    ProtocolData d;
    for (const char* name : {"learn1", "learn18", "learn26", "learn34", "learn35"})
      d.scans.push_back({name, mosdCategory(name), test::dataFile(QString("mosd/learn/") + name + ".pcd"), 0});
    buildPool(d, {"euclidean"}, {"euclidean", "cbs"});
    computeProtocolData(d, 2);
    // Fold "cylindric" held out (learn34, learn35): fit on the other three.
    const FoldTraining view(d, {0, 1, 2});
    for (const char* method : {"auto", "euclidean"}) {
      const auto fitted = makeProtocolMethod(method)->fit(view);
      for (std::size_t i : {std::size_t(3), std::size_t(4)}) {
        const Scan scan = loadScan(d.scans[i].path);
        const double real = overlap(scan, fitted->predict(scan));
        QVERIFY2(std::abs(real - fitted->score(d, i).f) < 1e-9, method);
      }
    }
  }
};

QTEST_APPLESS_MAIN(TestAutoReal)
#include "tst_auto_real.moc"
