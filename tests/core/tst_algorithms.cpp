// Contract tests that every registered segmenter must meet, whatever its algorithm: a complete
// schema, clear errors for bad parameters, zero segments (no crash) on degenerate clouds,
// labels for every input point with organization kept, and determinism.
#include <QtTest>

#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "common/dominant_labels.h"
#include "common/furniture_scenes.h"
#include "common/library_compare.h"
#include "common/synthetic_tabletop.h"
#include "common/table_scene.h"
#include "core/common/build_info.h"
#include "core/common/error.h"
#include "core/io/scene.h"
#include "core/params/schema.h"
#include "core/scoring/metrics.h"
#include "core/segmentation/furniture_panels.h"
#include "core/segmentation/object_limits.h"
#include "core/segmentation/segmenter.h"

using namespace rasor;

namespace {

/// An organized cloud of the given size whose points are all NaN.
Scan nanScan(std::uint32_t w, std::uint32_t h) {
  Scan s;
  PointT p;
  p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  s.cloud->assign(std::size_t(w) * h, p);
  s.cloud->width = w;
  s.cloud->height = h;
  s.cloud->is_dense = false;
  return s;
}

/// A handful of valid points: far below what any algorithm can call an object or a plane.
Scan tinyScan() {
  Scan s;
  for (int i = 0; i < 5; ++i) {
    PointT p;
    p.x = 0.01f * i;
    p.y = 0.1f;
    p.z = 0.8f;
    p.r = p.g = p.b = 120;
    p.a = 255;
    s.cloud->push_back(p);
  }
  s.cloud->width = 5;
  s.cloud->height = 1;
  return s;
}

/// A table with a long, low wooden board lying across its back (0.9 m x 12 cm x 8 cm: its top
/// is too narrow for support, and its top and front meet in a convex edge, so no algorithm sees
/// one flat plane) and a box and a can in front of it. The board is furniture in the ground truth.
Scan boardBehindObjects() {
  return test::renderOnTable("long-board", R"([
      {"name": "BOX", "pose": {"position": [-0.1, -0.08, 0.75], "yaw_deg": 10},
       "primitives": [{"type": "box", "position": [0, 0, 0.06], "size": [0.10, 0.08, 0.12], "material": [40, 120, 200]}]},
      {"name": "CAN", "pose": {"position": [0.15, -0.05, 0.75], "yaw_deg": 0},
       "primitives": [{"type": "cylinder", "position": [0, 0, 0.06], "radius": 0.035, "height": 0.12, "material": [200, 60, 40]}]}])",
                             "tst_algorithms", 5,
                             R"({"name": "board", "type": "box", "position": [0.0, 0.15, 0.79], "size": [0.9, 0.12, 0.08], "material": [120, 90, 60]})");
}

}  // namespace

class TestAlgorithms : public QObject {
  Q_OBJECT
 private slots:
  void algorithms_data() {
    QTest::addColumn<QString>("name");
    for (const std::string& n : SegmenterRegistry::instance().names()) QTest::newRow(n.c_str()) << QString::fromStdString(n);
  }

  void registryHoldsTheHeterogeneousAlgorithms() {
    const auto names = SegmenterRegistry::instance().names();
    const std::set<std::string> have(names.begin(), names.end());
    for (const char* n : {"euclidean", "cbs", "sci", "lccp", "spc"}) QVERIFY2(have.count(n), n);
    QVERIFY_THROWS_EXCEPTION(Error, SegmenterRegistry::instance().get("no-such-algorithm"));
  }

  void schemaIsComplete_data() { algorithms_data(); }
  void schemaIsComplete() {
    QFETCH(QString, name);
    const Segmenter& s = SegmenterRegistry::instance().get(name.toStdString());
    QVERIFY(!s.description().empty());
    std::set<std::string> keys;
    for (const ParameterSpec& p : s.schema().specs()) {
      QVERIFY2(keys.insert(p.key).second, p.key.c_str());
      QVERIFY2(!p.label.empty() && !p.help.empty(), p.key.c_str());
      if (p.type == ParamType::Int || p.type == ParamType::Double) {
        QVERIFY2(p.min <= p.default_number && p.default_number <= p.max, p.key.c_str());
        QVERIFY2(p.step > 0, p.key.c_str());
      }
    }
    // The defaults validate against their own schema and survive a JSON round trip.
    const ParameterSet d = s.defaults();
    const ParameterSet back = ParameterSet::fromJson(d.toJson(), s.name(), s.schema(), "round trip");
    QVERIFY(back == d);
  }

  /// The object size limits (core/segmentation/object_limits.h) are one declaration: every
  /// algorithm that has them has the same keys, ranges, defaults and help. The euclidean
  /// baseline keeps PCL's cluster size bounds instead; auto delegates to its candidates.
  /// The object limits and the panel rule are declared once (object_limits.h,
  /// furniture_panels.h): every algorithm that has them has the same specs.
  void sharedRulesAreOneDeclaration_data() { algorithms_data(); }
  void sharedRulesAreOneDeclaration() {
    QFETCH(QString, name);
    const Segmenter& s = SegmenterRegistry::instance().get(name.toStdString());
    const std::vector<const char*> keys{"max_object_size", "max_object_length", "panel_inliers", "panel_min_length",
                                        "panel_min_width", "under_support", "join_rims"};
    if (name == "euclidean" || name == "auto") {
      for (const char* key : keys) QVERIFY2(!s.schema().find(key), key);
      return;
    }
    const Segmenter& ref = SegmenterRegistry::instance().get("cbs");
    for (const char* key : keys) {
      QVERIFY2(s.schema().find(key), key);
      const ParameterSpec& a = *s.schema().find(key);
      const ParameterSpec& b = *ref.schema().find(key);
      QVERIFY2(a.type == b.type && a.min == b.min && a.max == b.max && a.step == b.step &&
                   a.default_number == b.default_number && a.label == b.label && a.help == b.help && a.unit == b.unit,
               key);
    }
  }

  /// Known answer: the sides of an open drawer are furniture panels, not objects. With the rule
  /// the box and the can inside are the only candidates; without it the two sides come back.
  void drawerSidesAreBackground_data() {
    QTest::addColumn<QString>("name");
    for (const char* n : {"lccp", "grouping"}) QTest::newRow(n) << QString(n);
  }
  void drawerSidesAreBackground() {
    QFETCH(QString, name);
    const Segmenter& s = SegmenterRegistry::instance().get(name.toStdString());
    const Scan scan = test::renderScene(test::kDrawer, "tst_algorithms");
    const auto seg = s.segment(scan, s.defaults(), nullptr);
    const auto dom = test::dominantLabels(scan.groundTruthObjects(), seg.labels);
    QCOMPARE(dom.size(), std::size_t(2));
    QVERIFY(dom.at(1).first != 0 && dom.at(2).first != 0 && dom.at(1).first != dom.at(2).first);
    QVERIFY2(dom.at(1).second >= 0.8 && dom.at(2).second >= 0.8,
             qPrintable(QString("shares %1 %2").arg(dom.at(1).second).arg(dom.at(2).second)));
    QCOMPARE(test::objectCount(seg), 2);
    ParameterSet off = s.defaults();
    off.assign(s.schema(), "panel_inliers=0");
    QCOMPARE(test::objectCount(s.segment(scan, off, nullptr)), 4);
  }

  /// The library's cluttered-tabletop-3, second scan: the table's front legs are seen below the
  /// table top. They lie under the support, reach up to it and lie inside its hull, so they
  /// carry it and are no candidates (the shared rule of furniture_panels.h).
  void tableLegsAreBackground_data() {
    QTest::addColumn<QString>("name");
    for (const char* n : {"cbs", "grouping"}) QTest::newRow(n) << QString(n);
  }
  void tableLegsAreBackground() {
    QFETCH(QString, name);
    const auto c = test::compareSetting(name.toStdString(), "cluttered-tabletop/cluttered-tabletop-3.json", 1,
                                        "under_support=false");
    QVERIFY2(c.f > c.f_off + 0.03, qPrintable(QString("F %1, with the legs %2").arg(c.f).arg(c.f_off)));
    QVERIFY(test::objectCount(c.on) < test::objectCount(c.off));
  }

  /// Known answer: a table top seen from close by shows its 3 cm front edge below the top, along
  /// the near border of the support's hull and just outside it. It hangs below the support's
  /// plane and rises no higher than its band, so it is the support's edge, not a candidate (the
  /// shared rule of furniture_panels.h); nothing standing on a table lies below its plane. Seen
  /// from higher up ("above"), the candidate also holds the noisy rim of the top: a few of its
  /// voxels rise above the band, and only a third of them hang below it.
  void tableEdgeIsBackground_data() {
    QTest::addColumn<QString>("name");
    QTest::addColumn<QString>("camera");
    QTest::addColumn<int>("seed");
    for (const char* n : {"cbs", "sci", "lccp", "spc", "grouping"}) {
      QTest::newRow((std::string(n) + " near").c_str())
          << QString(n) << R"({"target": [0.04, 0.07, 0.80], "elevation_deg": 31.5, "distance": 0.95, "azimuth_deg": 7, "up": [0, 0, 1]})" << 7;
      QTest::newRow((std::string(n) + " above").c_str())
          << QString(n) << R"({"target": [0.0, 0.06, 0.80], "elevation_deg": 58, "distance": 1.18, "azimuth_deg": -20, "up": [0, 0, 1]})" << 3;
    }
  }
  void tableEdgeIsBackground() {
    QFETCH(QString, name);
    QFETCH(QString, camera);
    QFETCH(int, seed);
    const Segmenter& s = SegmenterRegistry::instance().get(name.toStdString());
    const Scan scan = test::renderOnTable("table-edge", R"([
        {"name": "PINK", "pose": {"position": [0.30, 0.10, 0.75]},
         "primitives": [{"type": "cylinder", "position": [0, 0, 0.08], "radius": 0.029, "height": 0.16, "material": [244, 73, 152]}]},
        {"name": "YELLOW", "pose": {"position": [-0.10, -0.05, 0.75]},
         "primitives": [{"type": "cylinder", "position": [0, 0, 0.125], "radius": 0.066, "height": 0.25, "material": [218, 219, 80]}]}])",
                                          "tst_algorithms", static_cast<std::uint32_t>(seed), "", camera.toStdString());
    ParameterSet off = s.defaults();
    off.assign(s.schema(), "under_support=false");
    const auto on = s.segment(scan, s.defaults(), nullptr), without = s.segment(scan, off, nullptr);
    // Candidates made mostly of table points (or of none with ground truth): the edge.
    const auto phantoms = [&scan](const Segmentation& seg) {
      const std::vector<std::uint32_t> gt = scan.groundTruthObjects();
      std::map<std::uint32_t, std::pair<std::size_t, std::size_t>> table_and_all;
      for (std::size_t i = 0; i < seg.labels.size(); ++i)
        if (seg.labels[i] != 0) {
          auto& c = table_and_all[seg.labels[i]];
          c.first += gt[i] == 0 ? 1 : 0;
          ++c.second;
        }
      int n = 0;
      for (const auto& [label, c] : table_and_all) n += 2 * c.first > c.second ? 1 : 0;
      return n;
    };
    qInfo("%s: %d candidates (%d of the table), without the rule %d (%d)", qPrintable(name), test::objectCount(on),
          phantoms(on), test::objectCount(without), phantoms(without));
    QCOMPARE(phantoms(on), 0);
    // Both objects found, whatever else an algorithm splits off them (cbs: the yellow lid).
    const auto dom = test::dominantLabels(scan.groundTruthObjects(), on.labels);
    QVERIFY(dom.at(1).first != 0 && dom.at(2).first != 0 && dom.at(1).first != dom.at(2).first);
    if (QByteArray(QTest::currentDataTag()).endsWith("near")) QCOMPARE(test::objectCount(on), 2);
    if (name == "grouping") QVERIFY(phantoms(without) >= 1);  // the edge, which the scene must show
  }

  /// Known answer for the shared crop rule: a flat 12 x 12 cm piece of voxels in a corner of the
  /// crop box (along its left and top faces, at the far end) is a surface cut by the box, not an
  /// object; the same piece in the middle, a piece along one face only, and a box's corner (two
  /// faces at right angles, not flat) in the same crop corner stay objects. Without cropping
  /// nothing is cut.
  void cropPiecesAreBackground() {
    PreprocessParams pre;  // box x, y in [-0.5, 0.5], z in [0.4, 1.5]; 1 cm voxels
    Cloud voxels;
    auto square = [&voxels](float x0, float y0, float z, bool bent) {
      std::vector<int> idx;
      for (int i = 0; i < 12; ++i)
        for (int j = 0; j < 12; ++j) {
          PointT p;
          p.x = x0 + 0.01f * i;
          p.y = y0 + 0.01f * j;
          p.z = bent && i >= 6 ? z - 0.01f * (i - 5) : z;
          if (bent && i >= 6) p.x = x0 + 0.06f;
          idx.push_back(static_cast<int>(voxels.size()));
          voxels.push_back(p);
        }
      return idx;
    };
    VoxelSegments segs = {{square(-0.495f, -0.495f, 1.495f, false), SegmentKind::Object},
                          {square(-0.06f, -0.06f, 1.0f, false), SegmentKind::Object},
                          {square(-0.495f, -0.06f, 1.0f, false), SegmentKind::Object},
                          {square(0.385f, -0.495f, 1.495f, true), SegmentKind::Object}};
    VoxelSegments uncropped = segs;
    QCOMPARE(cropPiecesToBackground(voxels, pre, segs), 1);
    QCOMPARE(segs[0].kind, SegmentKind::Background);
    for (int k : {1, 2, 3}) QCOMPARE(segs[k].kind, SegmentKind::Object);
    pre.crop = false;
    QCOMPARE(cropPiecesToBackground(voxels, pre, uncropped), 0);
  }

  /// The library's desk-2: the crop box cuts the wall behind the monitor into two flat corner
  /// pieces, which cbs, spc and grouping took for objects (lccp did not); now
  /// none is.
  void wallCornersCutByTheCropBox_data() {
    QTest::addColumn<QString>("name");
    for (const char* n : {"cbs", "spc", "grouping"}) QTest::newRow(n) << QString(n);
  }
  void wallCornersCutByTheCropBox() {
    QFETCH(QString, name);
    const Scan scan = openScene(rasor::sourceDir() + "/scenes/desk/desk-2.json", 2).scan(1);
    const Segmenter& s = SegmenterRegistry::instance().get(name.toStdString());
    const Segmentation seg = s.segment(scan, s.defaults(), nullptr);
    const std::vector<std::uint32_t> gt = scan.groundTruthObjects();
    int corners = 0;
    for (const auto& g : seg.segments) {
      if (!g.isObject()) continue;
      float x_lo = INFINITY, x_hi = -INFINITY, y_lo = INFINITY;
      std::size_t none = 0;
      for (int i : g.indices) {
        const auto& p = scan.cloud->points[i];
        x_lo = std::min(x_lo, p.x), x_hi = std::max(x_hi, p.x), y_lo = std::min(y_lo, p.y);
        none += gt[i] == 0;
      }
      // Without ground truth, up at the top edge of the box and out at its left or right one.
      corners += 2 * none > g.indices.size() && y_lo < -0.48f && (x_lo < -0.48f || x_hi > 0.48f);
    }
    QCOMPARE(corners, 0);
  }

  /// The library's box-4: the objects in the open box cut the inside of its back wall into
  /// pieces shorter than a panel. Upright flat candidates in one plane, apart from each other,
  /// are judged as one panel (the shared rule); with the panel rule off they come back.
  void wallPiecesAreOnePanel() {
    const auto c = test::compareSetting("cbs", "box/box-4.json", 0, "panel_inliers=0");
    QVERIFY2(c.f >= 0.95 && c.f > c.f_off + 0.1, qPrintable(QString("F %1, without the panel rule %2").arg(c.f).arg(c.f_off)));
    QCOMPARE(test::objectCount(c.on), 4);
  }

  /// Known answer: flat objects standing on the table are nearly one plane on the support too,
  /// and stay objects: a book is shorter than a panel, a bar narrower. Without that limit each
  /// would be background.
  void flatObjectsStayObjects_data() {
    QTest::addColumn<QString>("name");
    QTest::addColumn<QString>("object");
    QTest::addColumn<QString>("lifted");
    for (const char* n : {"cbs", "sci", "lccp", "grouping"}) {
      QTest::newRow((std::string(n) + " book").c_str()) << QString(n) << "book" << "panel_min_length=0";
      QTest::newRow((std::string(n) + " bar").c_str()) << QString(n) << "bar" << "panel_min_width=0";
    }
  }
  void flatObjectsStayObjects() {
    QFETCH(QString, name);
    QFETCH(QString, object);
    QFETCH(QString, lifted);
    const Segmenter& s = SegmenterRegistry::instance().get(name.toStdString());
    const Scan scan = object == "book" ? test::standingBookScan("tst_algorithms") : test::standingBarScan("tst_algorithms");
    const auto seg = s.segment(scan, s.defaults(), nullptr);
    const auto dom = test::dominantLabels(scan.groundTruthObjects(), seg.labels);
    QVERIFY(dom.at(1).first != 0 && dom.at(2).first != 0 && dom.at(1).first != dom.at(2).first);
    QVERIFY2(dom.at(1).second >= 0.8, qPrintable(QString("%1 share %2").arg(object).arg(dom.at(1).second)));
    QCOMPARE(test::objectCount(seg), 2);
    ParameterSet without = s.defaults();
    without.assign(s.schema(), lifted.toStdString());
    QCOMPARE(test::objectCount(s.segment(scan, without, nullptr)), 1);
  }

  /// Known answer: a long board behind the objects is background for every algorithm with the
  /// object limits, and it is the limits that make it so: lifted, the board comes back as an
  /// object candidate and overlap F drops.
  void longFurnitureIsBackground_data() {
    QTest::addColumn<QString>("name");
    for (const char* n : {"cbs", "sci", "lccp", "grouping"}) QTest::newRow(n) << QString(n);
  }
  void longFurnitureIsBackground() {
    QFETCH(QString, name);
    const Segmenter* s = SegmenterRegistry::instance().find(name.toStdString());
    QVERIFY2(s, "algorithm not registered");
    const Scan scan = boardBehindObjects();
    const auto gt = scan.groundTruthObjects();
    const Segmentation r = s->segment(scan, s->defaults(), nullptr);
    const auto m = evaluateSegmentation(gt, r.labels, r.width, r.height);
    QVERIFY2(m.overlap_f > 0.9, qPrintable(QString("overlap F %1").arg(m.overlap_f)));
    QCOMPARE(int(m.predicted_objects), 2);

    ParameterSet lifted = s->defaults();
    lifted.assign(s->schema(), "max_object_length=10");
    lifted.assign(s->schema(), "max_object_size=10000000");
    lifted.assign(s->schema(), "panel_inliers=0");  // the board's front is a panel too
    const Segmentation u = s->segment(scan, lifted, nullptr);
    const auto mu = evaluateSegmentation(gt, u.labels, u.width, u.height);
    QVERIFY2(mu.overlap_f < m.overlap_f - 0.2, qPrintable(QString("without limits F %1, with %2").arg(mu.overlap_f).arg(m.overlap_f)));
  }

  void badParametersGiveClearErrors_data() { algorithms_data(); }
  void badParametersGiveClearErrors() {
    QFETCH(QString, name);
    const Segmenter& s = SegmenterRegistry::instance().get(name.toStdString());
    ParameterSet p = s.defaults();
    // Unknown key: the message names the key.
    try {
      p.assign(s.schema(), "no_such_key=1");
      QFAIL("unknown key accepted");
    } catch (const Error& e) {
      QVERIFY2(std::string(e.what()).find("no_such_key") != std::string::npos, e.what());
    }
    for (const ParameterSpec& spec : s.schema().specs()) {
      if (spec.type != ParamType::Int && spec.type != ParamType::Double) continue;
      // Out of range, both ends, and wrong type: each names the key.
      for (const std::string& v : {std::to_string(spec.max + std::max(1.0, spec.max - spec.min)),
                                   std::to_string(spec.min - std::max(1.0, spec.max - spec.min)), std::string("abc")}) {
        try {
          p.assign(s.schema(), spec.key + "=" + v);
          QFAIL(qPrintable(QString::fromStdString(spec.key + "=" + v + " accepted")));
        } catch (const Error& e) {
          QVERIFY2(std::string(e.what()).find(spec.key) != std::string::npos, e.what());
        }
      }
      // JSON of the wrong type is rejected as well.
      nlohmann::json j = p.toJson();
      j["params"][spec.key] = "text";
      QVERIFY_THROWS_EXCEPTION(Error, ParameterSet::fromJson(j, s.name(), s.schema(), "bad.json"));
    }
  }

  void degenerateCloudsGiveZeroSegments_data() { algorithms_data(); }
  void degenerateCloudsGiveZeroSegments() {
    QFETCH(QString, name);
    const Segmenter& s = SegmenterRegistry::instance().get(name.toStdString());
    Scan empty;
    const Segmentation e = s.segment(empty, s.defaults(), nullptr);
    QCOMPARE(e.labels.size(), std::size_t(0));
    QCOMPARE(e.objectCount(), std::size_t(0));

    const Scan nan = nanScan(64, 48);
    const Segmentation n = s.segment(nan, s.defaults(), nullptr);
    QCOMPARE(n.labels.size(), nan.size());
    QCOMPARE(n.width, 64u);
    QCOMPARE(n.height, 48u);
    QCOMPARE(n.objectCount(), std::size_t(0));
    for (auto l : n.labels) QCOMPARE(l, 0u);

    const Scan tiny = tinyScan();
    const Segmentation t = s.segment(tiny, s.defaults(), nullptr);
    QCOMPARE(t.labels.size(), tiny.size());
    QCOMPARE(t.objectCount(), std::size_t(0));
  }

  /// On a small synthetic tabletop every algorithm labels every point, keeps labels within its
  /// segment list, and gives the same answer twice.
  void labelsCoverTheInputAndRepeat_data() { algorithms_data(); }
  void labelsCoverTheInputAndRepeat() {
    QFETCH(QString, name);
    const Segmenter& s = SegmenterRegistry::instance().get(name.toStdString());
    const Scan scan = test::syntheticTabletop();
    const Segmentation a = s.segment(scan, s.defaults(), nullptr);
    QCOMPARE(a.labels.size(), scan.size());
    QCOMPARE(a.segment_labels.size(), scan.size());
    QVERIFY2(a.objectCount() >= 1, "no object on a tabletop with three boxes");
    std::uint32_t max_label = 0;
    for (auto l : a.labels) max_label = std::max(max_label, l);
    QCOMPARE(std::size_t(max_label), a.objectCount());
    QVERIFY(!a.timings.empty());
    const Segmentation b = s.segment(scan, s.defaults(), nullptr);
    QVERIFY(a.labels == b.labels);
  }
};

QTEST_APPLESS_MAIN(TestAlgorithms)
#include "tst_algorithms.moc"
