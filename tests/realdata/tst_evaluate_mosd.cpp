// The metrics on real mOSD scans: ground truth against itself scores perfectly, a single blob
// over all objects scores exactly what the matching predicts, and folders pair by name.
#include <QtTest>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>

#include "common/testdata.h"
#include "core/io/scan.h"
#include "core/scoring/evaluate.h"
#include "core/scoring/metrics.h"

using namespace rasor;
namespace fs = std::filesystem;

class TestEvaluateMosd : public QObject {
  Q_OBJECT
 private slots:
  void groundTruthAgainstItselfIsPerfect() {
    RASOR_REQUIRE_DATA("mosd/learn/learn0.pcd");
    const auto gt = loadGroundTruth(test::dataFile("mosd/learn/learn0.pcd"));
    QCOMPARE(gt.width, 640u);
    QCOMPARE(gt.height, 480u);
    std::map<std::uint32_t, std::size_t> sizes;
    for (auto id : gt.objects)
      if (id) ++sizes[id];
    QVERIFY(sizes.size() >= 2);

    const auto t0 = std::chrono::steady_clock::now();
    const auto m = evaluateSegmentation(gt.objects, gt.objects, gt.width, gt.height, gt.valid);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    qInfo("learn0: %zu GT objects, self-evaluation %.1f ms", sizes.size(), ms);
    QCOMPARE(m.gt_objects, static_cast<double>(sizes.size()));
    QCOMPARE(m.overlap_f, 1.0);
    QCOMPARE(m.boundary_f, 1.0);
    QCOMPARE(m.percent75, 1.0);
    QCOMPARE(m.over_segmented, 0.0);
    QCOMPARE(m.under_segmented, 0.0);
    QVERIFY(m.variation_of_information < 1e-12);
  }

  void oneBlobOverAllObjects() {
    RASOR_REQUIRE_DATA("mosd/learn/learn17.pcd");
    const auto gt = loadGroundTruth(test::dataFile("mosd/learn/learn17.pcd"));
    std::vector<std::uint32_t> blob(gt.objects.size(), 0);
    std::map<std::uint32_t, std::size_t> sizes;
    std::size_t total = 0;
    for (std::size_t i = 0; i < blob.size(); ++i)
      if (gt.objects[i]) blob[i] = 1, ++sizes[gt.objects[i]], ++total;
    QVERIFY(sizes.size() >= 2);
    std::size_t largest = 0;
    for (const auto& kv : sizes) largest = std::max(largest, kv.second);
    const auto m = evaluateSegmentation(gt.objects, blob, gt.width, gt.height, gt.valid);
    // The blob's best partner is the largest object: TP = its size, of `total` on both sides.
    QCOMPARE(m.overlap_precision, static_cast<double>(largest) / total);
    QCOMPARE(m.overlap_recall, static_cast<double>(largest) / total);
    // Every object lies wholly in the blob; it is a piece of it when it holds >= 5 % of the blob.
    const auto pieces = std::count_if(sizes.begin(), sizes.end(),
                                      [&](const auto& kv) { return kv.second >= kPieceMinFraction * total; });
    QCOMPARE(m.under_segmented, pieces >= 2 ? static_cast<double>(pieces) : 0.0);
    QCOMPARE(m.over_segmented, 0.0);
    // The blob determines nothing within itself: VI = H(G|P) = total/valid * H(object sizes / total).
    const auto valid = static_cast<double>(std::count(gt.valid.begin(), gt.valid.end(), 1));
    double h = 0;
    for (const auto& kv : sizes) h -= kv.second / double(total) * std::log(kv.second / double(total));
    QVERIFY(std::abs(m.variation_of_information - total / valid * h) < 1e-9);
    QVERIFY(m.variation_of_information > 0);
    QVERIFY(m.percent75 <= 1.0 / sizes.size() + 1e-12);
  }

  void folderOfPredictionsPairsByName() {
    RASOR_REQUIRE_DATA("mosd/learn/learn0.pcd");
    RASOR_REQUIRE_DATA("mosd/learn/learn25.pcd");
    const std::string pred_dir = test::outputPath("evaluate_mosd_pred");
    fs::remove_all(pred_dir);
    fs::create_directories(pred_dir);
    for (const char* name : {"learn0", "learn25"}) {
      const Scan scan = loadScan(test::dataFile(QString("mosd/learn/%1.pcd").arg(name)));
      const auto ids = scan.groundTruthObjects();  // a "perfect" prediction: object ids as candidates
      saveLabelledPcd(pred_dir + "/" + name + ".pcd", *scan.cloud, {{"label", &ids}});
    }
    const auto r = evaluatePaths(test::dataFile("mosd/learn"), pred_dir);
    QCOMPARE(r.scans.size(), std::size_t(2));
    QCOMPARE(r.scans[1].name, std::string("learn25"));
    QCOMPARE(r.mean.overlap_f, 1.0);
    QCOMPARE(r.categories.size(), std::size_t(2));
    QCOMPARE(r.categories[1].category, std::string("occluded"));
    QVERIFY(r.unpaired_gt.size() >= 43);
    QVERIFY(r.unpaired_pred.empty());
    // Raw GT labels as a prediction: object parts (20, 21, ...) become separate candidates and the
    // table (1-9) becomes candidates too, so precision must drop below 1.
    const auto raw = evaluatePaths(test::dataFile("mosd/learn/learn0.pcd"), test::dataFile("mosd/learn/learn0.pcd"));
    QVERIFY(raw.scans[0].metrics.overlap_precision < 1.0);
    QCOMPARE(raw.scans[0].metrics.overlap_recall, 1.0);
  }
};

QTEST_APPLESS_MAIN(TestEvaluateMosd)
#include "tst_evaluate_mosd.moc"
