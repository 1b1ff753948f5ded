// Training from a real recording, known answer on PCL's milk-carton scan
// ($RASOR_DATA/pcl/milk_cartoon_all_small_clorox.pcd, a Kinect scan of a milk carton beside two
// bottles, and milk_indices_in_milk_cartoon_all_small_clorox.txt, the carton's 13,704 points):
// the shipped default model plus the labelled carton segment as object MILK; the scan segmented
// by an algorithm with its defaults; the candidate that is the carton must be named MILK, the
// bottles (every other object candidate) nothing. It is the view the carton was trained from,
// so this proves the real-recording path (real colours, real sensor noise, one view with a
// borrowed error model), not generalisation to other views.
#include <QtTest>

#include <algorithm>
#include <map>
#include <set>

#include "common/testdata.h"
#include "core/recognition/default_model.h"
#include "core/recognition/recognizer.h"
#include "core/segmentation/segmenter.h"

using namespace rasor;

class TestMilkCarton : public QObject {
  Q_OBJECT
  Scan scan_;
  std::vector<int> carton_;
  VfhModel model_;

 private slots:
  void initTestCase() {
    RASOR_REQUIRE_DATA("pcl/milk_cartoon_all_small_clorox.pcd");
    RASOR_REQUIRE_DATA("pcl/milk_indices_in_milk_cartoon_all_small_clorox.txt");
    scan_ = loadScan(test::dataFile("pcl/milk_cartoon_all_small_clorox.pcd"));
    carton_ = loadIndexFile(test::dataFile("pcl/milk_indices_in_milk_cartoon_all_small_clorox.txt"), scan_.size());
    QCOMPARE(carton_.size(), std::size_t(13704));
    const VfhModel base = VfhModel::load(defaultModelPath());
    auto views = trainingViewsOf(base);
    views.push_back(makeSegmentView(scan_, carton_, "MILK", base.descriptor));
    model_ = trainModel(views, TrainOptions{});
    QCOMPARE(model_.objects.back(), std::string("MILK"));
    QCOMPARE(model_.countOf(int(model_.objects.size()) - 1), 1);
  }

  void cartonNamedBottlesNot_data() {
    QTest::addColumn<QString>("algorithm");
    for (const char* a : {"euclidean", "cbs", "lccp"}) QTest::newRow(a) << a;
  }

  void cartonNamedBottlesNot() {
    QFETCH(QString, algorithm);
    const Segmenter& seg = SegmenterRegistry::instance().get(algorithm.toStdString());
    const auto labels = seg.segment(scan_, seg.defaults()).labels;
    const std::set<int> carton(carton_.begin(), carton_.end());
    std::map<std::uint32_t, std::pair<int, int>> overlap;  // label -> (points, carton points)
    for (std::size_t i = 0; i < labels.size(); ++i)
      if (labels[i]) {
        ++overlap[labels[i]].first;
        overlap[labels[i]].second += carton.count(int(i));
      }
    const auto rec = recognizeLabels(*scan_.cloud, labels, model_);
    int carton_named = 0, others = 0, others_named = 0;
    for (const auto& r : rec) {
      const auto [points, in_carton] = overlap[r.label];
      const bool is_carton = in_carton > points / 2 && in_carton > int(carton_.size()) / 2;
      qInfo("%s label %u: %d points (%d of the carton): %s (%s, Q %.3g, colour %.3f)", qPrintable(algorithm), r.label, points, in_carton,
            r.known ? r.name.c_str() : "unknown", r.best_name.c_str(), r.q, r.colour_difference);
      if (is_carton) {
        carton_named += r.known && r.name == "MILK";
      } else if (points >= 1000) {  // the bottles (small crumbs of the table edge are no object)
        ++others;
        others_named += r.known;
      }
    }
    QVERIFY2(carton_named == 1, qPrintable(algorithm + ": the carton is not named MILK"));
    QVERIFY2(others >= 2, qPrintable(QString("%1: %2 bottle candidates").arg(algorithm).arg(others)));
    QVERIFY2(others_named == 0, qPrintable(QString("%1: %2 bottle candidates named").arg(algorithm).arg(others_named)));
  }
};

QTEST_APPLESS_MAIN(TestMilkCarton)
#include "tst_milk_carton.moc"
