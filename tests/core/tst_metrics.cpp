// Known-answer tests for the UOIS-style metrics, the Hungarian matcher and file-level evaluation.
// Every expected value below is computed by hand from the tiny label images drawn in the test.
#include <QtTest>

#include <cmath>
#include <filesystem>
#include <random>

#include "common/testdata.h"
#include "core/common/error.h"
#include "core/io/scan.h"
#include "core/scoring/evaluate.h"
#include "core/scoring/hungarian.h"
#include "core/scoring/metrics.h"

using namespace rasor;
namespace fs = std::filesystem;

namespace {

/// A label image drawn as text: '.' = 0, '1'-'9' = that id, 'a'-'z' = 10, 11, ...
struct Img {
  std::uint32_t w = 0, h = 0;
  std::vector<std::uint32_t> px;
  Img(std::initializer_list<const char*> rows) {
    for (const char* r : rows) {
      const std::string s(r);
      if (w == 0) w = static_cast<std::uint32_t>(s.size());
      requireWidth(s.size(), w);
      for (char c : s) px.push_back(c == '.' ? 0u : c <= '9' ? static_cast<std::uint32_t>(c - '0') : static_cast<std::uint32_t>(c - 'a' + 10));
      ++h;
    }
  }
  static void requireWidth(std::size_t a, std::size_t b) {
    if (a != b) throw std::logic_error("ragged test image");
  }
};

SegmentationMetrics eval(const Img& gt, const Img& pred, const std::vector<std::uint8_t>& valid = {}) {
  if (gt.w != pred.w || gt.h != pred.h) throw std::logic_error("test images differ in size");
  return evaluateSegmentation(gt.px, pred.px, gt.w, gt.h, valid);
}

bool near(double a, double b, double eps = 1e-9) { return std::abs(a - b) <= eps; }

#define QNEAR(actual, expected)                                                                      \
  QVERIFY2(near((actual), (expected)), qPrintable(QString("%1 = %2, expected %3")                    \
                                                      .arg(#actual)                                  \
                                                      .arg((actual), 0, 'g', 12)                     \
                                                      .arg((expected), 0, 'g', 12)))

double entropy(std::initializer_list<double> p) {
  double h = 0;
  for (double v : p)
    if (v > 0) h -= v * std::log(v);
  return h;
}

/// Brute-force best total weight over all injective row->column maps (rows <= cols).
double bruteBest(const std::vector<double>& w, std::size_t rows, std::size_t cols) {
  std::vector<std::size_t> perm(cols);
  for (std::size_t i = 0; i < cols; ++i) perm[i] = i;
  double best = -1e300;
  do {
    double s = 0;
    for (std::size_t r = 0; r < rows; ++r) s += w[r * cols + perm[r]];
    best = std::max(best, s);
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

/// An organized cloud of w x h points; pixels with label 0 in `nan_mask` become NaN.
Cloud gridCloud(std::uint32_t w, std::uint32_t h, const std::vector<std::uint32_t>& nan_where_zero = {}) {
  Cloud c;
  c.resize(static_cast<std::size_t>(w) * h);
  c.width = w;
  c.height = h;
  for (std::uint32_t i = 0; i < w * h; ++i) {
    auto& p = c.points[i];
    const bool nan = !nan_where_zero.empty() && nan_where_zero[i] == 0;
    p.x = nan ? NAN : 0.01f * (i % w);
    p.y = nan ? NAN : 0.01f * (i / w);
    p.z = nan ? NAN : 1.0f;
    p.r = p.g = p.b = 100;
    p.a = 255;
  }
  c.is_dense = false;
  return c;
}

std::string freshDir(const std::string& name) {
  const std::string dir = test::outputPath(QString::fromStdString("metrics_" + name));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

}  // namespace

class TestMetrics : public QObject {
  Q_OBJECT
 private slots:
  // --- Hungarian ----------------------------------------------------------------------------
  void hungarianKnownOptimum3x3() {
    // Costs; the six permutations total 6, 11, 5, 9, 7, 6: the unique minimum 5 is 0->1, 1->0, 2->2.
    const std::vector<double> c{4, 1, 3,  //
                                2, 0, 5,  //
                                3, 2, 2};
    QCOMPARE(minCostAssignment(c, 3, 3), (std::vector<int>{1, 0, 2}));
    // As weights the unique maximum 11 is 0->0, 1->2, 2->1.
    QCOMPARE(maxWeightAssignment(c, 3, 3), (std::vector<int>{0, 2, 1}));
  }

  void hungarianBeatsGreedy() {
    // Greedy would take the 0.9 pair and leave 0.1 (total 1.0); the optimum is 0.8 + 0.8.
    const std::vector<double> w{0.9, 0.8,  //
                                0.8, 0.1};
    QCOMPARE(maxWeightAssignment(w, 2, 2), (std::vector<int>{1, 0}));
  }

  void hungarianRectangular() {
    const std::vector<double> wide{0.1, 0.7, 0.2,  //
                                   0.6, 0.9, 0.0};
    QCOMPARE(maxWeightAssignment(wide, 2, 3), (std::vector<int>{1, 0}));  // 0.7 + 0.6 > 0.9 + 0.2
    const std::vector<double> tall{0.1, 0.6,  //
                                   0.7, 0.9,  //
                                   0.2, 0.0};
    QCOMPARE(maxWeightAssignment(tall, 3, 2), (std::vector<int>{1, 0, -1}));  // 0.6 + 0.7 > 0.9 + 0.2
    QCOMPARE(maxWeightAssignment({}, 0, 4), std::vector<int>{});
    QCOMPARE(maxWeightAssignment({}, 2, 0), (std::vector<int>{-1, -1}));
    QVERIFY_THROWS_EXCEPTION(Error, maxWeightAssignment({1, 2, 3}, 2, 2));
  }

  void hungarianMatchesBruteForce() {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u(0, 1);
    for (int trial = 0; trial < 200; ++trial) {
      const std::size_t rows = 1 + rng() % 5, cols = rows + rng() % 3;
      std::vector<double> w(rows * cols);
      for (auto& v : w) v = trial % 3 == 0 ? std::floor(u(rng) * 3) : u(rng);  // integer ties too
      const auto a = maxWeightAssignment(w, rows, cols);
      double total = 0;
      std::vector<int> used(cols, 0);
      for (std::size_t r = 0; r < rows; ++r) {
        QVERIFY(a[r] >= 0 && a[r] < static_cast<int>(cols));
        QVERIFY(!used[a[r]]++);
        total += w[r * cols + a[r]];
      }
      QVERIFY2(near(total, bruteBest(w, rows, cols), 1e-9), qPrintable(QString("trial %1").arg(trial)));
    }
  }

  // --- overlap metrics ----------------------------------------------------------------------
  void perfectMatchWithOtherIds() {
    const Img gt{"......",
                 ".11.22",
                 ".11.22",
                 "......"};
    const Img pred{"......",
                   ".77.33",
                   ".77.33",
                   "......"};
    const auto m = eval(gt, pred);
    QNEAR(m.overlap_precision, 1.0);
    QNEAR(m.overlap_recall, 1.0);
    QNEAR(m.overlap_f, 1.0);
    QVERIFY(m.boundary_available);
    QNEAR(m.boundary_precision, 1.0);
    QNEAR(m.boundary_recall, 1.0);
    QNEAR(m.boundary_f, 1.0);
    QNEAR(m.percent75, 1.0);
    QNEAR(m.detected75, 2.0);
    QNEAR(m.gt_objects, 2.0);
    QNEAR(m.predicted_objects, 2.0);
    QNEAR(m.over_segmented, 0.0);
    QNEAR(m.under_segmented, 0.0);
    QNEAR(m.variation_of_information, 0.0);
    QCOMPARE(m.matches.size(), std::size_t(2));
    QCOMPARE(m.matches[0].gt_id, 1u);
    QCOMPARE(m.matches[0].pred_id, 7u);
    QCOMPARE(m.matches[1].gt_id, 2u);
    QCOMPARE(m.matches[1].pred_id, 3u);
    QCOMPARE(m.matches[0].true_positives, std::size_t(4));
  }

  void splitObject() {
    // One 4x4 GT object split into two 2x4 halves.
    const Img gt{"........",
                 "........",
                 "..1111..",
                 "..1111..",
                 "..1111..",
                 "..1111..",
                 "........",
                 "........"};
    const Img pred{"........",
                   "........",
                   "..1122..",
                   "..1122..",
                   "..1122..",
                   "..1122..",
                   "........",
                   "........"};
    const auto m = eval(gt, pred);
    // Each half: F = 2*8/(16+8) = 2/3; one GT object -> one match with 8 true positives.
    QCOMPARE(m.matches.size(), std::size_t(1));
    QNEAR(m.matches[0].f, 2.0 / 3.0);
    QNEAR(m.overlap_precision, 8.0 / 16.0);
    QNEAR(m.overlap_recall, 8.0 / 16.0);
    QNEAR(m.overlap_f, 0.5);
    QNEAR(m.percent75, 0.0);  // 2/3 is not > 0.75
    QNEAR(m.over_segmented, 1.0);
    QNEAR(m.under_segmented, 0.0);
    // Boundaries: GT ring 12 px; every pixel of the 2-wide halves is a boundary (8 + 8). The matched
    // half's 8 boundary pixels all lie within 3 px of the ring, and the whole ring lies within
    // 2 px of the half: BP = 8/16, BR = 12/12.
    QNEAR(m.boundary_precision, 0.5);
    QNEAR(m.boundary_recall, 1.0);
    QNEAR(m.boundary_f, 2 * 0.5 / 1.5);
    // VI: P determines G; G's object splits 1/2 : 1/2 and weighs 16/64 -> ln(2)/4.
    QNEAR(m.variation_of_information, std::log(2.0) / 4);
  }

  void mergedObjects() {
    const Img gt{"........",
                 "..1122..",
                 "..1122..",
                 "..1122..",
                 "..1122..",
                 "........"};
    const Img pred{"........",
                   "..5555..",
                   "..5555..",
                   "..5555..",
                   "..5555..",
                   "........"};
    const auto m = eval(gt, pred);
    QCOMPARE(m.matches.size(), std::size_t(1));
    QNEAR(m.overlap_precision, 8.0 / 16.0);
    QNEAR(m.overlap_recall, 8.0 / 16.0);
    QNEAR(m.percent75, 0.0);
    QNEAR(m.under_segmented, 2.0);  // both GT objects share candidate 5
    QNEAR(m.over_segmented, 0.0);
    QNEAR(m.variation_of_information, std::log(2.0) * 16.0 / 48.0);
  }

  void extraPredictionLowersPrecision() {
    const Img gt{"11....",
                 "11....",
                 "......"};
    const Img pred{"11..22",
                   "11..22",
                   "......"};
    const auto m = eval(gt, pred);
    QNEAR(m.overlap_precision, 0.5);
    QNEAR(m.overlap_recall, 1.0);
    QNEAR(m.overlap_f, 2 * 0.5 / 1.5);
    QNEAR(m.percent75, 1.0);
    QNEAR(m.boundary_precision, 0.5);  // 4 of 8 candidate boundary pixels are matched
    QNEAR(m.boundary_recall, 1.0);
    QNEAR(m.predicted_objects, 2.0);
  }

  void missedObjectLowersRecall() {
    const Img gt{"11..22",
                 "11..22",
                 "......"};
    const Img pred{"11....",
                   "11....",
                   "......"};
    const auto m = eval(gt, pred);
    QNEAR(m.overlap_precision, 1.0);
    QNEAR(m.overlap_recall, 0.5);
    QNEAR(m.overlap_f, 2 * 0.5 / 1.5);
    QNEAR(m.percent75, 0.5);
    QNEAR(m.boundary_precision, 1.0);
    QNEAR(m.boundary_recall, 0.5);
  }

  void percent75IsStrict() {
    // Shifted by one pixel: overlap 12 of 16 + 16 -> pair F = 24/32 = 0.75 exactly, not > 0.75.
    const Img gt{"..........",
                 "..1111....",
                 "..1111....",
                 "..1111....",
                 "..1111....",
                 ".........."};
    const Img pred{"..........",
                   "...1111...",
                   "...1111...",
                   "...1111...",
                   "...1111...",
                   ".........."};
    const auto m = eval(gt, pred);
    QNEAR(m.matches.at(0).f, 0.75);
    QNEAR(m.percent75, 0.0);
    QNEAR(m.overlap_precision, 0.75);
    QNEAR(m.overlap_recall, 0.75);
    // The one-pixel offset stays inside the 3 px dilation: boundaries count fully.
    QNEAR(m.boundary_precision, 1.0);
    QNEAR(m.boundary_recall, 1.0);
  }

  void boundaryDilationRadius_data() {
    QTest::addColumn<int>("offset");
    QTest::addColumn<double>("expected");
    QTest::newRow("1 px") << 1 << 1.0;
    QTest::newRow("3 px") << 3 << 1.0;
    QTest::newRow("4 px") << 4 << 0.0;
  }
  void boundaryDilationRadius() {
    // GT fills columns 0-3 over the full height, so (the image border being no boundary) its only
    // boundary is column 3. The candidate fills columns 0..3+offset: boundary at column 3+offset.
    QFETCH(int, offset);
    QFETCH(double, expected);
    const std::uint32_t w = 12, h = 10;
    std::vector<std::uint32_t> gt(w * h, 0), pred(w * h, 0);
    for (std::uint32_t y = 0; y < h; ++y)
      for (std::uint32_t x = 0; x < w; ++x) {
        gt[y * w + x] = x <= 3 ? 1 : 0;
        pred[y * w + x] = x <= 3u + offset ? 1 : 0;
      }
    const auto m = evaluateSegmentation(gt, pred, w, h);
    QNEAR(m.boundary_precision, expected);
    QNEAR(m.boundary_recall, expected);
    QNEAR(m.overlap_recall, 1.0);
    QNEAR(m.overlap_precision, 4.0 / (4 + offset));
  }

  void hungarianDecidesTheMatch() {
    // Pair F: (1,1) = 4/9, (1,2) = 0, (2,1) = 2/3, (2,2) = 1/3. Greedy would take (2,1) first and
    // end with total F 2/3 (TP 4); the maximum-total-F assignment is (1,1) + (2,2) = 7/9 (TP 2 + 1),
    // which is what UOIS scores.
    const std::vector<std::uint32_t> gt{1, 1, 0, 2, 2, 2, 2, 2}, pred{1, 1, 1, 1, 1, 1, 1, 2};
    const auto m = evaluateSegmentation(gt, pred, 8, 1);
    QCOMPARE(m.matches.size(), std::size_t(2));
    QCOMPARE(m.matches[0].pred_id, 1u);
    QCOMPARE(m.matches[1].pred_id, 2u);
    QNEAR(m.overlap_recall, 3.0 / 7.0);
    QNEAR(m.overlap_precision, 3.0 / 8.0);
  }

  void unorganizedHasNoBoundary() {
    const std::vector<std::uint32_t> gt{1, 1, 2, 2, 0}, pred{1, 1, 2, 2, 0};
    const auto m = evaluateSegmentation(gt, pred, 5, 1);
    QVERIFY(!m.boundary_available);
    QNEAR(m.boundary_f, 0.0);
    QNEAR(m.overlap_f, 1.0);
  }

  void edgeCasesAsUois() {
    const Img none{"....", "...."};
    const Img one{".11.", "...."};
    auto both = eval(none, none);
    QNEAR(both.overlap_f, 1.0);
    QNEAR(both.overlap_precision, 1.0);
    QNEAR(both.boundary_f, 1.0);
    QNEAR(both.percent75, 1.0);
    auto missed = eval(one, none);
    QNEAR(missed.overlap_f, 0.0);
    QNEAR(missed.overlap_precision, 1.0);
    QNEAR(missed.overlap_recall, 0.0);
    QNEAR(missed.boundary_precision, 1.0);
    QNEAR(missed.percent75, 0.0);
    auto spurious = eval(none, one);
    QNEAR(spurious.overlap_f, 0.0);
    QNEAR(spurious.overlap_precision, 0.0);
    QNEAR(spurious.overlap_recall, 1.0);
    QNEAR(spurious.boundary_recall, 1.0);
    QNEAR(spurious.percent75, 0.0);
    QNEAR(spurious.predicted_objects, 1.0);
    // Disjoint objects: the Hungarian pairs them, but zero overlap is not a match.
    const Img other{"....", "..22"};
    auto disjoint = eval(one, other);
    QVERIFY(disjoint.matches.empty());
    QNEAR(disjoint.overlap_f, 0.0);
    QNEAR(disjoint.boundary_f, 0.0);  // adjacent within 3 px, yet no boundary credit
  }

  void sizeMismatchThrows() {
    QVERIFY_THROWS_EXCEPTION(Error, evaluateSegmentation({1, 2, 3}, {1, 2}, 3, 1));
    QVERIFY_THROWS_EXCEPTION(Error, evaluateSegmentation({1, 2, 3}, {1, 2, 3}, 2, 2));
    QVERIFY_THROWS_EXCEPTION(Error, evaluateSegmentation({1, 2, 3}, {1, 2, 3}, 3, 1, {1, 1}));
  }

  // --- over-/under-segmentation thresholds -----------------------------------------------------
  void strayPixelsAreNoSplit() {
    // A 1-pixel candidate inside a 40-pixel object holds 1/40 < 5 % of it: no over-segmentation.
    std::vector<std::uint32_t> gt(100, 0), pred(100, 0);
    for (int i = 0; i < 40; ++i) gt[i] = pred[i] = 1;
    pred[10] = 2;
    auto m = evaluateSegmentation(gt, pred, 10, 10);
    QNEAR(m.over_segmented, 0.0);
    // Three pixels (7.5 %) do count.
    pred[11] = pred[12] = 2;
    m = evaluateSegmentation(gt, pred, 10, 10);
    QNEAR(m.over_segmented, 1.0);
    // A candidate that merely grazes a second object (< 20 % of the second object) is no merge.
    std::vector<std::uint32_t> gt2(100, 0), pred2(100, 0);
    for (int i = 0; i < 50; ++i) gt2[i] = 1;
    for (int i = 50; i < 100; ++i) gt2[i] = 2;
    for (int i = 0; i < 55; ++i) pred2[i] = 1;  // 5 px of object 2 = 10 %
    m = evaluateSegmentation(gt2, pred2, 10, 10);
    QNEAR(m.under_segmented, 0.0);
    for (int i = 0; i < 65; ++i) pred2[i] = 1;  // 15 px = 30 %
    m = evaluateSegmentation(gt2, pred2, 10, 10);
    QNEAR(m.under_segmented, 2.0);
  }

  // --- variation of information -------------------------------------------------------------
  void variationOfInformation() {
    const std::vector<std::uint32_t> a{1, 1, 2, 2}, b{1, 1, 1, 2};
    QNEAR(evaluateSegmentation(a, a, 4, 1).variation_of_information, 0.0);
    // Joint (1,1)=2 (2,1)=1 (2,2)=1: H(G|P) = 3/4 H(2/3,1/3), H(P|G) = 1/2 ln 2.
    const double expected = 0.75 * entropy({2.0 / 3, 1.0 / 3}) + 0.5 * std::log(2.0);
    QNEAR(evaluateSegmentation(a, b, 4, 1).variation_of_information, expected);
    QNEAR(evaluateSegmentation(b, a, 4, 1).variation_of_information, expected);  // symmetric
    // Restricted to the first three pixels: G {1,1,2} vs P {1,1,1} -> H(2/3,1/3).
    QNEAR(evaluateSegmentation(a, b, 4, 1, {1, 1, 1, 0}).variation_of_information, entropy({2.0 / 3, 1.0 / 3}));
    // Background is a segment too: all-zero vs one object everywhere is identical as a partition.
    QNEAR(evaluateSegmentation({0, 0, 0}, {5, 5, 5}, 3, 1).variation_of_information, 0.0);
  }

  void meanIsPlain() {
    SegmentationMetrics a, b;
    a.overlap_f = 1.0, b.overlap_f = 0.5;
    a.gt_objects = 3, b.gt_objects = 2;
    a.variation_of_information = 0.2, b.variation_of_information = 0.4;
    a.boundary_available = true, b.boundary_available = false;
    const auto m = meanMetrics({a, b});
    QNEAR(m.overlap_f, 0.75);
    QNEAR(m.gt_objects, 2.5);
    QNEAR(m.variation_of_information, 0.3);
    QVERIFY(!m.boundary_available);
    QNEAR(meanMetrics({}).overlap_f, 0.0);
  }

  // --- files, pairing, categories ---------------------------------------------------------------
  void mosdCategories() {
    QCOMPARE(mosdCategory("learn0"), std::string("boxes"));
    QCOMPARE(mosdCategory("learn16"), std::string("boxes"));
    QCOMPARE(mosdCategory("learn17"), std::string("stacked"));
    QCOMPARE(mosdCategory("learn24"), std::string("stacked"));
    QCOMPARE(mosdCategory("learn25"), std::string("occluded"));
    QCOMPARE(mosdCategory("learn32"), std::string("occluded"));
    QCOMPARE(mosdCategory("learn33"), std::string("cylindric"));
    QCOMPARE(mosdCategory("learn44"), std::string("cylindric"));
    QCOMPARE(mosdCategory("learn45"), std::string(""));
    QCOMPARE(mosdCategory("learn"), std::string(""));
    QCOMPARE(mosdCategory("learn3b"), std::string(""));
    QCOMPARE(mosdCategory("test3"), std::string(""));
    QCOMPARE(mosdCategory("learn3.pcd"), std::string(""));
  }

  void evaluateFolders() {
    const std::string gt_dir = freshDir("gt"), pred_dir = freshDir("pred");
    // 4 x 3 scans. Raw mOSD GT labels: 0 NaN, 1 table, 20/21 two parts of object 1, 30 object 2.
    const std::vector<std::uint32_t> raw{0, 1, 1, 1,  //
                                         20, 21, 1, 30,  //
                                         20, 21, 1, 30};
    const Cloud cloud = gridCloud(4, 3, raw);
    for (const char* name : {"learn0", "learn20", "extra"}) saveLabelledPcd(gt_dir + "/" + name + ".pcd", cloud, {{"label", &raw}});
    // learn0: perfect candidates; learn20: object 2 missed; "segment" field: parts split.
    const std::vector<std::uint32_t> perfect{0, 0, 0, 0, 1, 1, 0, 2, 1, 1, 0, 2};
    const std::vector<std::uint32_t> missed{0, 0, 0, 0, 4, 4, 0, 0, 4, 4, 0, 0};
    const std::vector<std::uint32_t> parts{0, 9, 9, 9, 1, 2, 9, 3, 1, 2, 9, 3};
    saveLabelledPcd(pred_dir + "/learn0.pcd", cloud, {{"label", &perfect}, {"segment", &parts}});
    saveLabelledPcd(pred_dir + "/learn20.pcd", cloud, {{"label", &missed}, {"segment", &parts}});
    saveLabelledPcd(pred_dir + "/other.pcd", cloud, {{"label", &missed}});

    const auto pairing = pairFiles(gt_dir, pred_dir);
    QCOMPARE(pairing.pairs.size(), std::size_t(2));
    QCOMPARE(pairing.pairs[0].name, std::string("learn0"));  // natural order
    QCOMPARE(pairing.pairs[1].name, std::string("learn20"));
    QCOMPARE(pairing.unpaired_gt, std::vector<std::string>{"extra"});
    QCOMPARE(pairing.unpaired_pred, std::vector<std::string>{"other"});

    const auto r = evaluatePaths(gt_dir, pred_dir);
    QCOMPARE(r.scans.size(), std::size_t(2));
    QNEAR(r.scans[0].metrics.overlap_f, 1.0);
    QNEAR(r.scans[0].metrics.gt_objects, 2.0);  // parts 20 and 21 are one object
    QCOMPARE(r.scans[0].category, std::string("boxes"));
    // learn20: object 1 (4 px) found exactly, object 2 (2 px) missed: P 1, R 4/6.
    QNEAR(r.scans[1].metrics.overlap_precision, 1.0);
    QNEAR(r.scans[1].metrics.overlap_recall, 4.0 / 6.0);
    QNEAR(r.scans[1].metrics.percent75, 0.5);
    QCOMPARE(r.scans[1].category, std::string("stacked"));
    QNEAR(r.mean.overlap_recall, (1.0 + 4.0 / 6.0) / 2);
    QCOMPARE(r.categories.size(), std::size_t(2));
    QCOMPARE(r.categories[0].category, std::string("boxes"));
    QCOMPARE(r.categories[1].scans, std::size_t(1));
    // VI counts the 11 finite pixels only. Over them G has table 5, object 1 4, object 2 2 px; P
    // has background 7 (table + the missed object 2) and candidate 4 = object 1. P is determined
    // by G, so VI = H(G|P) = 7/11 H(5/7, 2/7).
    QNEAR(r.scans[1].metrics.variation_of_information, 7.0 / 11.0 * entropy({5.0 / 7, 2.0 / 7}));

    // The "segment" field: table is candidate 9 too; parts 1,2 split object 1.
    const auto seg = evaluatePaths(gt_dir, pred_dir + "/learn0.pcd", "segment");
    QCOMPARE(seg.scans.size(), std::size_t(1));
    QNEAR(seg.scans[0].metrics.predicted_objects, 4.0);
    QNEAR(seg.scans[0].metrics.over_segmented, 1.0);
    // Object 1 matched to part 1 (2 of 4 px), object 2 to 3: TP 4 of 6 GT px, of 11 candidate px.
    QNEAR(seg.scans[0].metrics.overlap_recall, 4.0 / 6.0);
    QNEAR(seg.scans[0].metrics.overlap_precision, 4.0 / 11.0);

    const auto j = toJson(r);
    QCOMPARE(j["scans"].size(), std::size_t(2));
    QCOMPARE(j["categories"]["stacked"]["scans"].get<int>(), 1);
    QVERIFY(std::abs(j["mean"]["overlap_recall"].get<double>() - r.mean.overlap_recall) < 1e-12);
    const std::string table = formatTable(r);
    QVERIFY(table.find("learn20") != std::string::npos);
    QVERIFY(table.find("stacked") != std::string::npos);
    QVERIFY(table.find("mean (2)") != std::string::npos);
  }

  void fileErrorsNameTheFile() {
    const std::string dir = freshDir("errors");
    const std::vector<std::uint32_t> raw(12, 20), small(6, 1);
    saveLabelledPcd(dir + "/gt.pcd", gridCloud(4, 3), {{"label", &raw}});
    saveLabelledPcd(dir + "/nolabel.pcd", gridCloud(4, 3), {});
    saveLabelledPcd(dir + "/small.pcd", gridCloud(3, 2), {{"label", &small}});
    auto expectError = [](auto fn, const std::string& must_contain) {
      try {
        fn();
        QFAIL("no error");
      } catch (const Error& e) {
        QVERIFY2(std::string(e.what()).find(must_contain) != std::string::npos, e.what());
      }
    };
    expectError([&] { evaluatePaths(dir + "/gt.pcd", dir + "/small.pcd"); }, "small.pcd");
    expectError([&] { evaluatePaths(dir + "/nolabel.pcd", dir + "/gt.pcd"); }, "nolabel.pcd: label");
    expectError([&] { evaluatePaths(dir + "/gt.pcd", dir + "/nolabel.pcd"); }, "nolabel.pcd");
    expectError([&] { evaluatePaths(dir + "/gt.pcd", dir + "/gt.pcd", "segment"); }, "gt.pcd: segment");
    expectError([&] { evaluatePaths(dir + "/missing.pcd", dir + "/gt.pcd"); }, "missing.pcd");
    expectError([&] { evaluatePaths(dir, dir + "/absent"); }, "absent");
    // Folder vs file: the file with the same stem is found in the folder.
    const auto r = evaluatePaths(dir, dir + "/gt.pcd");
    QCOMPARE(r.scans.size(), std::size_t(1));
    QNEAR(r.scans[0].metrics.overlap_f, 1.0);  // prediction label 20 is taken as-is: one candidate
  }
};

QTEST_APPLESS_MAIN(TestMetrics)
#include "tst_metrics.moc"
