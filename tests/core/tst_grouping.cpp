// The `grouping` algorithm (core/grouping): known answers on virtual-Kinect scenes with the
// shipped default model, reproducible training, and clear errors for damaged model files.
#include <QtTest>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

#include "common/dominant_labels.h"
#include "common/furniture_scenes.h"
#include "common/library_compare.h"
#include "common/table_scene.h"
#include "common/testdata.h"
#include "core/common/build_info.h"
#include "core/common/error.h"
#include "core/common/json.h"
#include "core/grouping/grouping.h"
#include "core/io/scene.h"
#include "core/scoring/metrics.h"
#include "core/segmentation/segmenter.h"
#include "core/synth/virtual_kinect.h"

using namespace rasor;

namespace {

Scan render(const char* json, int index = 0) {
  const auto scene = synth::parseSceneDescription(parseJson(json, "tst_grouping"), "tst_grouping");
  return synth::renderScan(*scene, index, 7);
}

/// A blue box 20 cm wide behind a red cylinder standing in front of its middle: the sensor sees
/// the box as two parts with the cylinder between them.
const char* kOccludedBox = R"({
  "name": "grouping-occluded-box", "group": "tests", "seed": 5,
  "camera": {"target": [0.0, 0.0, 0.80], "elevation_deg": 30, "azimuth_deg": 0, "distance": 1.0, "up": [0, 0, 1]},
  "furniture": [
    {"name": "table top", "type": "box", "position": [0.0, 0.05, 0.735], "size": [1.2, 0.8, 0.03], "material": [170, 160, 150]}
  ],
  "objects": [
    {"name": "BOX", "pose": {"position": [0.0, 0.12, 0.75], "yaw_deg": 0},
     "primitives": [{"type": "box", "position": [0, 0, 0.08], "size": [0.22, 0.10, 0.16], "material": [40, 70, 170]}]},
    {"name": "CAN", "pose": {"position": [0.0, -0.10, 0.75], "yaw_deg": 0},
     "primitives": [{"type": "cylinder", "position": [0, 0, 0.15], "radius": 0.03, "height": 0.30, "material": [190, 40, 35]}]}
  ],
  "annotation": ["BOX", "CAN"]
})";

/// Two boxes side by side, touching along a face: a green one and a taller yellow one that sticks
/// out 3 cm towards the sensor. Colour and the concave creases where they meet separate them.
/// (Flush boxes of equal size would be one plane whose colour change is what a printed box shows
/// too; the mOSD training scans are full of such prints, so no learned model calls that two.)
const char* kTouchingBoxes = R"({
  "name": "grouping-touching-boxes", "group": "tests", "seed": 6,
  "camera": {"target": [0.0, 0.0, 0.80], "elevation_deg": 35, "azimuth_deg": 0, "distance": 1.0, "up": [0, 0, 1]},
  "furniture": [
    {"name": "table top", "type": "box", "position": [0.0, 0.05, 0.735], "size": [1.2, 0.8, 0.03], "material": [170, 160, 150]}
  ],
  "objects": [
    {"name": "GREEN", "pose": {"position": [-0.06, 0.0, 0.75], "yaw_deg": 0},
     "primitives": [{"type": "box", "position": [0, 0, 0.07], "size": [0.12, 0.10, 0.14], "material": [40, 150, 60]}]},
    {"name": "YELLOW", "pose": {"position": [0.06, 0.0, 0.75], "yaw_deg": 0},
     "primitives": [{"type": "box", "position": [0, 0, 0.10], "size": [0.12, 0.16, 0.20], "material": [220, 200, 40]}]}
  ],
  "annotation": ["GREEN", "YELLOW"]
})";

/// A tall red box in front of a blue one standing 14 cm behind it and further right: the blue
/// box shows right of the red one, and along the red box's edge the depth-edge dropout leaves a
/// few pixels without depth between the two (as between learn5's boxes).
Scan renderBoxBehindBox() {
  return test::renderOnTable("grouping-box-behind-box", R"([
      {"name": "FRONT", "pose": {"position": [0.0, -0.04, 0.75], "yaw_deg": 0},
       "primitives": [{"type": "box", "position": [0, 0, 0.13], "size": [0.10, 0.08, 0.26], "material": [190, 45, 40]}]},
      {"name": "BACK", "pose": {"position": [0.12, 0.14, 0.75], "yaw_deg": 0},
       "primitives": [{"type": "box", "position": [0, 0, 0.10], "size": [0.20, 0.10, 0.20], "material": [40, 70, 170]}]}])",
                             "tst_grouping", 7, "",
                             R"({"target": [0.0, 0.05, 0.82], "elevation_deg": 25, "azimuth_deg": 0, "distance": 0.9, "up": [0, 0, 1]})");
}

/// Per ground-truth object: the predicted label covering most of it and that share.
std::map<std::uint32_t, std::pair<std::uint32_t, double>> dominantLabels(const Scan& scan, const std::vector<std::uint32_t>& pred) {
  return test::dominantLabels(scan.groundTruthObjects(), pred);
}

void writeAll(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

/// A few labelled virtual-Kinect scans to train small models on.
std::vector<Scan> trainingScans() {
  return {render(kOccludedBox, 0), render(kTouchingBoxes, 0), render(kOccludedBox, 1), render(kTouchingBoxes, 1)};
}

/// Expects exactly one FormatError whose message names `path`.
void expectFormatError(const std::string& path, const char* what) {
  try {
    grouping::loadModel(path);
    QFAIL(qPrintable(QString("no error for a %1 model file").arg(what)));
  } catch (const FormatError& e) {
    QVERIFY2(std::string(e.what()).find(path) != std::string::npos, e.what());
  } catch (const std::exception& e) {
    QFAIL(qPrintable(QString("%1 model file: not a FormatError: %2").arg(what, e.what())));
  }
}

}  // namespace

class TestGrouping : public QObject {
  Q_OBJECT
 private slots:
  void registeredWithSchema() {
    const Segmenter& s = SegmenterRegistry::instance().get("grouping");
    for (const char* key : {"crop", "leaf_size", "patch_normal_angle", "patch_colour", "patch_max_size", "occluder_width",
                            "occluder_depth", "stop_probability", "min_object_size", "support_margin"})
      QVERIFY2(s.schema().find(key), key);
    ParameterSet p = s.defaults();
    QVERIFY_THROWS_EXCEPTION(ParameterError, p.assign(s.schema(), "stop_probability=2"));
    QCOMPARE(grouping::featureNames().size(), std::size_t(29));
  }

  /// The same scene at the Kinect's resolution and at four times its pixel count: the occluder's
  /// width is measured in metres and the gap features in pixels of a 640-wide image, so the can
  /// (66 pixels plus its shadow at 1280x960, more than the 80 pixels that once limited a gap)
  /// joins the box's halves at both. (At 320x240 the virtual Kinect's noise, set in pixels, is
  /// twice as coarse in metres and the can joins the box; without that noise the scene segments
  /// right: README, Learned grouping, step 2.)
  void occludedBoxIsOneObject_data() {
    QTest::addColumn<int>("width");
    for (int w : {640, 1280}) QTest::newRow(qPrintable(QString("%1x%2").arg(w).arg(w * 3 / 4))) << w;
  }
  void occludedBoxIsOneObject() {
    QFETCH(int, width);
    std::string json = kOccludedBox;
    if (width != 640) {
      const double f = 525.0 * width / 640;
      const std::string sensor = "\"sensor\": {\"width\": " + std::to_string(width) + ", \"height\": " +
                                 std::to_string(width * 3 / 4) + ", \"fx\": " + std::to_string(f) + ", \"fy\": " +
                                 std::to_string(f) + ", \"cx\": " + std::to_string(width / 2 - 0.5) + ", \"cy\": " +
                                 std::to_string(width * 3 / 8 - 0.5) + "},";
      json.replace(json.find("\"camera\""), 0, sensor);
    }
    const Scan scan = render(json.c_str());
    QCOMPARE(int(scan.cloud->width), width);
    const auto seg = SegmenterRegistry::instance().get("grouping").segment(scan, SegmenterRegistry::instance().get("grouping").defaults());
    const auto dom = dominantLabels(scan, seg.labels);
    QCOMPARE(dom.size(), std::size_t(2));
    // The box (object 1) is one candidate covering most of it, the can another.
    const auto box = dom.at(1), can = dom.at(2);
    QVERIFY2(box.first != 0 && box.second >= 0.85, qPrintable(QString("box share %1").arg(box.second)));
    QVERIFY2(can.first != 0 && can.second >= 0.85, qPrintable(QString("can share %1").arg(can.second)));
    QVERIFY(box.first != can.first);
    // ... and the box really is seen in two parts: the can cuts it in the image.
    const auto gt = scan.groundTruthObjects();
    const int W = static_cast<int>(scan.cloud->width);
    bool split_row = false;
    for (int y = 0; y < static_cast<int>(scan.cloud->height) && !split_row; ++y) {
      int runs = 0;
      bool in = false;
      for (int x = 0; x < W; ++x) {
        const bool b = gt[y * W + x] == 1;
        runs += b && !in;
        in = b;
      }
      split_row = runs >= 2;
    }
    QVERIFY(split_row);
  }

  /// A gap relates patches for the grouping only where a surface can run on hidden behind what is
  /// in front: a box seen across a few pixels without depth beside the edge of a box 14 cm nearer
  /// cannot continue behind it, so that pair gets no weight. (The halves of a box on either side
  /// of a can in front do continue: occludedBoxIsOneObject.)
  void noRelationAcrossASilhouette() {
    const Scan scan = renderBoxBehindBox();
    const grouping::Evidence ev = grouping::evidence(scan, grouping::defaultModel());
    const auto& g = ev.graph;
    // Per patch: the ground-truth object most of its voxels show.
    const auto gt = scan.groundTruthObjects();
    std::vector<std::map<std::uint32_t, int>> votes(g.patches.size());
    for (std::size_t i = 0; i < gt.size(); ++i) {
      const int v = g.pre.point_to_voxel[i];
      if (v >= 0 && g.voxel_patch[v] >= 0) ++votes[g.voxel_patch[v]][gt[i]];
    }
    std::vector<std::uint32_t> object(g.patches.size(), 0);
    for (std::size_t p = 0; p < votes.size(); ++p)
      for (const auto& [o, n] : votes[p])
        if (!object[p] || n > votes[p].at(object[p])) object[p] = o;
    // Lines relating the two boxes across a gap, and of those the ones a surface continues behind.
    int lines = 0, continuing = 0, gap_rows = 0;
    double weight = 0, weight_all_lines = 0;
    const double px = 640.0 / scan.cloud->width;
    for (std::size_t k = 0; k < g.pairs.size(); ++k) {
      const auto& pair = g.pairs[k];
      if (!object[pair.a] || !object[pair.b] || object[pair.a] == object[pair.b]) continue;
      lines += pair.occluded_lines;
      continuing += pair.continuing_lines;
      weight += g.weights[k];
      weight_all_lines += std::sqrt(pair.contact + pair.occluded_lines * px);
    }
    // The scene does hold such gaps: rows where the front box meets the back one across pixels
    // without depth.
    const int W = static_cast<int>(scan.cloud->width);
    for (int y = 0; y < static_cast<int>(scan.cloud->height); ++y)
      for (std::uint32_t x = 1, last = 0; x < scan.cloud->width; ++x) {
        const std::uint32_t o = gt[y * W + x];
        const bool valid = std::isfinite(scan.cloud->points[y * W + x].z);
        if (valid && o) {
          gap_rows += last && o != last && !std::isfinite(scan.cloud->points[y * W + x - 1].z);
          last = o;
        }
      }
    QVERIFY2(gap_rows >= 5, qPrintable(QString("%1 rows cross a gap between the boxes").arg(gap_rows)));
    // The pairs across those gaps are found (the classifier sees them, as in training), but
    // nearly every line between the boxes is a silhouette and only the others weigh.
    QVERIFY2(lines >= 5, qPrintable(QString("%1 lines relate the boxes").arg(lines)));
    QVERIFY2(4 * continuing <= lines, qPrintable(QString("%1 of %2 lines continue").arg(continuing).arg(lines)));
    QVERIFY2(weight < 0.5 * weight_all_lines, qPrintable(QString("weight %1 of %2").arg(weight).arg(weight_all_lines)));
    const auto& s = SegmenterRegistry::instance().get("grouping");
    const auto seg = s.segment(scan, s.defaults());
    const auto dom = dominantLabels(scan, seg.labels);
    QCOMPARE(dom.size(), std::size_t(2));
    QVERIFY(dom.at(1).first != 0 && dom.at(2).first != 0 && dom.at(1).first != dom.at(2).first);
    QVERIFY2(dom.at(1).second >= 0.8 && dom.at(2).second >= 0.8,
             qPrintable(QString("shares %1 %2").arg(dom.at(1).second).arg(dom.at(2).second)));
  }

  void touchingBoxesOfDifferentColourAreTwo() {
    const Scan scan = render(kTouchingBoxes);
    const auto& s = SegmenterRegistry::instance().get("grouping");
    const auto seg = s.segment(scan, s.defaults());
    const auto dom = dominantLabels(scan, seg.labels);
    QCOMPARE(dom.size(), std::size_t(2));
    QVERIFY(dom.at(1).first != 0 && dom.at(2).first != 0);
    QVERIFY(dom.at(1).first != dom.at(2).first);
    QVERIFY2(dom.at(1).second >= 0.8 && dom.at(2).second >= 0.8,
             qPrintable(QString("shares %1 %2").arg(dom.at(1).second).arg(dom.at(2).second)));
  }

  /// Table points at a box's foot share voxels with the box; those within two RMS of the table's
  /// own spread about its plane go back to the table (170 -> 27 here), and the boxes lose only
  /// their lowest few millimetres (under 1.5 % of their points).
  void tablePointsAtTheFootAreSupport() {
    const Scan scan = render(kTouchingBoxes);
    const auto& s = SegmenterRegistry::instance().get("grouping");
    ParameterSet off = s.defaults();
    off.assign(s.schema(), "support_band=0");
    const auto with = s.segment(scan, s.defaults()), without = s.segment(scan, off);
    const auto gt = scan.groundTruthObjects();
    auto counts = [&](const Segmentation& seg) {
      std::pair<int, int> table_in_objects{0, 0};  // (table points, object points) labelled as objects
      for (std::size_t i = 0; i < gt.size(); ++i)
        if (seg.labels[i]) ++(gt[i] ? table_in_objects.second : table_in_objects.first);
      return table_in_objects;
    };
    const auto [table_with, objects_with] = counts(with);
    const auto [table_without, objects_without] = counts(without);
    QVERIFY2(table_without >= 50, qPrintable(QString("%1 table points in objects without the band").arg(table_without)));
    QVERIFY2(2 * table_with <= table_without, qPrintable(QString("%1 with the band, %2 without").arg(table_with).arg(table_without)));
    QVERIFY2(objects_with >= 0.985 * objects_without, qPrintable(QString("object points %1, %2").arg(objects_with).arg(objects_without)));
  }

  /// A group larger than any object is cut again on stronger evidence: in the library's box-4
  /// (four objects in an open cardboard box), objects joined to the box's bottom and walls come
  /// out as objects of their own.
  void oversizedGroupsAreCutAgain() {
    const auto c = rasor::test::compareSetting("grouping", "box/box-4.json", 0, "resplit_stop=0");
    QVERIFY2(c.f >= 0.95 && c.f > c.f_off + 0.05, qPrintable(QString("F %1, without cutting again %2").arg(c.f).arg(c.f_off)));
  }

  /// The floor of an open box is smaller than any support the support search takes, and the
  /// model never saw objects next to a support: in the library's box-2 (three objects in an open
  /// cardboard box) the bottom, the walls and two of the objects stay one group even when it is
  /// cut again. The up-facing patches at one height inside that group are its floor; what stands
  /// over the floor's hull is judged again, and the pieces of the back wall that the objects cut
  /// apart are one panel with the rest of that wall.
  void floorsInsideOversizedGroupsAreSupport() {
    const auto c = rasor::test::compareSetting("grouping", "box/box-2.json", 0, "nested_support_min_size=0");
    QVERIFY2(c.f >= 0.95 && c.f > c.f_off + 0.3, qPrintable(QString("F %1, without the inner floor %2").arg(c.f).arg(c.f_off)));
    QCOMPARE(rasor::test::objectCount(c.on), 3);
    // The floor is reported as a support plane, next to the table's.
    QCOMPARE(c.on.diagnostics.planes.size(), c.off.diagnostics.planes.size() + 1);
  }

  /// The library's couch-2, second scan: two cushion domes rise above the seat that the grouping
  /// takes for support and continue it without a crease (voxel normals within 6-8 deg across the
  /// boundary; every mOSD learn object meets its table at 28 deg or more). They are support
  /// bumps, background; with the rule off they come back as two candidates.
  void cushionDomesAreSupportBumps() {
    const auto c = rasor::test::compareSetting("grouping", "couch/couch-2.json", 1, "support_bump_angle=0");
    QVERIFY2(c.f > c.f_off + 0.1, qPrintable(QString("F %1, with the domes %2").arg(c.f).arg(c.f_off)));
    QCOMPARE(rasor::test::objectCount(c.off) - rasor::test::objectCount(c.on), 2);
  }

  /// In the library's shelf-3 every support plane found stands upright (the back wall, the
  /// sides); the shelf board is only found as the floor inside an oversized group. That floor is
  /// sought about the sensor's up then, not about the largest support (the back wall, which made
  /// a side panel the "floor" and left the objects in one background group).
  void shelfBoardWithUprightSupportsOnly() {
    const Scene scene = openScene(rasor::sourceDir() + "/scenes/shelf/shelf-3.json", 1);
    const Scan scan = scene.scan(0);
    const auto& s = SegmenterRegistry::instance().get("grouping");
    const auto seg = s.segment(scan, s.defaults());
    const double f = evaluateSegmentation(scan.groundTruthObjects(), seg.labels, seg.width, seg.height).overlap_f;
    QVERIFY2(f >= 0.95, qPrintable(QString("F %1").arg(f)));
  }

  /// A drawer front's handle stands 3 cm out of a support that is perpendicular to the floor (the
  /// drawer's bottom, which faces the sensor's up most nearly): a fixture, not an object. The two
  /// objects in the drawer stay objects.
  void handlesAreFixtures() {
    nlohmann::json scene = parseJson(rasor::test::kDrawer, "handle-test");
    scene["furniture"].push_back({{"name", "handle"}, {"type", "box"}, {"position", {0, -0.285, 0.57}},
                                  {"size", {0.2, 0.02, 0.02}}, {"material", {200, 190, 170}}});
    const Scan scan = rasor::test::renderScene(scene.dump().c_str(), "handle-test");
    const auto& s = SegmenterRegistry::instance().get("grouping");
    const auto seg = s.segment(scan, s.defaults());
    ParameterSet off = s.defaults();
    off.assign(s.schema(), "fixture_depth=0");
    const auto without = s.segment(scan, off);
    QCOMPARE(rasor::test::objectCount(seg), 2);
    QCOMPARE(rasor::test::objectCount(without), 3);
    const double f = evaluateSegmentation(scan.groundTruthObjects(), seg.labels, seg.width, seg.height).overlap_f;
    QVERIFY2(f >= 0.95, qPrintable(QString("F %1").arg(f)));
  }

  void agreementPrefersTheRightSegmentation() {
    const Scan scan = render(kTouchingBoxes);
    const auto& model = grouping::defaultModel();
    const auto ev = grouping::evidence(scan, model);
    Segmentation truth, merged;
    truth.labels = scan.groundTruthObjects();
    merged.labels = truth.labels;
    for (auto& l : merged.labels) l = l ? 1 : 0;
    const double good = grouping::agreement(ev, truth), bad = grouping::agreement(ev, merged);
    QVERIFY2(good > bad, qPrintable(QString("%1 vs %2").arg(good).arg(bad)));
    QVERIFY(good >= 0 && good <= 1 && bad >= 0 && bad <= 1);
    QCOMPARE(grouping::agreement(scan, truth, model), good);
  }

  void segmentHandsOverTheSameEvidence() {
    // auto takes the grouping candidate's patch graph instead of building it again: it must be
    // exactly what evidence() builds, and only the default patch graph may be taken.
    const Scan scan = render(kOccludedBox);
    const auto& model = grouping::defaultModel();
    const ParameterSet defaults("grouping", grouping::groupingSchema());
    QVERIFY(grouping::defaultPatchGraph(defaults));
    grouping::Evidence handed;
    const Segmentation with = grouping::segment(scan, defaults, model, nullptr, &handed);
    const Segmentation without = grouping::segment(scan, defaults, model);
    QVERIFY(with.labels == without.labels);
    const grouping::Evidence built = grouping::evidence(scan, model);
    QVERIFY(!built.probability.empty());
    QVERIFY(handed.probability == built.probability);
    QCOMPARE(handed.graph.pairs.size(), built.graph.pairs.size());
    QCOMPARE(handed.graph.patches.size(), built.graph.patches.size());
    QCOMPARE(grouping::agreement(handed, with), grouping::agreement(built, with));
    for (const char* change : {"patch_colour=25", "leaf_size=0.008"}) {
      ParameterSet p = defaults;
      p.assign(grouping::groupingSchema(), change);
      QVERIFY2(!grouping::defaultPatchGraph(p), change);
    }
    ParameterSet stop = defaults;
    stop.assign(grouping::groupingSchema(), "stop_probability=0.6");
    QVERIFY2(grouping::defaultPatchGraph(stop), "the stopping probability does not change the patch graph");
  }

  void trainingIsReproducible_data() {
    QTest::addColumn<QString>("backend");
    for (const auto& b : grouping::classifierBackends()) QTest::newRow(b.c_str()) << QString::fromStdString(b);
  }
  void trainingIsReproducible() {
    QFETCH(QString, backend);
    static const std::vector<Scan> scans = trainingScans();
    grouping::TrainOptions o;
    o.backend = backend.toStdString();
    o.seed = 3;
    const grouping::Model a = grouping::train(scans, o), b = grouping::train(scans, o);
    QCOMPARE(a.backend(), o.backend);
    QVERIFY(a.serialize() == b.serialize());
    // The file round trip keeps every label.
    const std::string path = test::outputPath("grouping-" + backend + ".rgm");
    grouping::save(a, path);
    const grouping::Model c = grouping::loadModel(path);
    QVERIFY(c.serialize() == a.serialize());
    const Scan probe = render(kOccludedBox, 2);
    const ParameterSet p("grouping", grouping::groupingSchema());
    const auto la = grouping::segment(probe, p, a).labels, lc = grouping::segment(probe, p, c).labels;
    QVERIFY(la == lc);
    QVERIFY(std::count_if(la.begin(), la.end(), [](std::uint32_t l) { return l != 0; }) > 1000);
  }

  void damagedModelFilesGiveOneClearError() {
    static const std::vector<Scan> scans = trainingScans();
    grouping::TrainOptions o;
    o.backend = "xgboost";
    const std::string good = grouping::train(scans, o).serialize();
    const std::string dir = test::outputPath("");
    const std::string truncated = dir + "/grouping-truncated.rgm", flipped = dir + "/grouping-flipped.rgm",
                      version = dir + "/grouping-version.rgm", foreign = dir + "/grouping-foreign.rgm";
    writeAll(truncated, good.substr(0, good.size() / 2));
    std::string f = good;
    f[f.size() / 3] ^= 0x10;
    writeAll(flipped, f);
    std::string v = good;
    v[8] = char(kModelVersionForTest + 1);
    writeAll(version, v);
    writeAll(foreign, "not a model at all");
    expectFormatError(truncated, "truncated");
    expectFormatError(flipped, "bit-flipped");
    expectFormatError(version, "wrong-version");
    expectFormatError(foreign, "foreign");
    try {
      grouping::loadModel(version);
    } catch (const FormatError& e) {
      QVERIFY2(std::string(e.what()).find("version") != std::string::npos, e.what());
    }
    QVERIFY_THROWS_EXCEPTION(IoError, grouping::loadModel(dir + "/no-such-model.rgm"));
    // Every truncation point is caught, not only the middle.
    for (std::size_t n : {std::size_t(0), std::size_t(7), std::size_t(12), std::size_t(40), good.size() - 9, good.size() - 1}) {
      writeAll(truncated, good.substr(0, n));
      QVERIFY_THROWS_EXCEPTION(FormatError, grouping::loadModel(truncated));
    }
  }

 private:
  static constexpr std::uint32_t kModelVersionForTest = grouping::kModelVersion;
};

QTEST_GUILESS_MAIN(TestGrouping)
#include "tst_grouping.moc"
