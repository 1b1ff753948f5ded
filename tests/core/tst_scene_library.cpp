// The scene library (scenes/<group>/<scene>.json) and the object models (resources/objects):
// every scene parses and renders, every object is in the ground truth with a plausible number
// of points, the annotation follows the objects' left-to-right order in the image, unknown
// objects stay out of the annotation, rendering is deterministic.
#include <QtTest>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/common/build_info.h"
#include "core/common/error.h"
#include "core/common/json.h"
#include "core/io/scene.h"
#include "core/synth/scene_description.h"
#include "core/synth/turntable.h"
#include "core/synth/virtual_kinect.h"

using nlohmann::json;
using namespace rasor;
namespace fs = std::filesystem;

namespace {

const char* kGroups[] = {"tabletop", "sideboard", "drawer", "shelf", "couch", "desk", "stairs", "floor", "cluttered-tabletop", "box"};
const char* kKnown[] = {"KAFFEEMASCHINE", "KAFFEEKANNE", "PRINGLES", "PFANNER", "CHOCLAIT-CHIPS"};

std::vector<std::string> libraryScenes() {
  std::vector<std::string> out;
  for (const char* g : kGroups) {
    const fs::path dir = fs::path(rasor::sourceDir()) / "scenes" / g;
    if (!fs::is_directory(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".json" && e.path().filename() != "default.json") out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string readFile(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool isKnown(const std::string& n) {
  return std::find_if(std::begin(kKnown), std::end(kKnown), [&](const char* k) { return n == k; }) != std::end(kKnown);
}

}  // namespace

class TestSceneLibrary : public QObject {
  Q_OBJECT
 private slots:
  void libraryHasTheThesisGroups() {
    const auto scenes = libraryScenes();
    QCOMPARE(int(scenes.size()), 36);
    std::map<std::string, int> per_group;
    for (const auto& s : scenes) ++per_group[fs::path(s).parent_path().filename().string()];
    QCOMPARE(int(per_group.size()), 10);
    for (const auto& [g, n] : per_group) QVERIFY2(n >= 3 && n <= 5, g.c_str());
  }

  void modelsExistWithRealSizes() {
    for (const char* k : kKnown) QVERIFY2(fs::exists(synth::objectModelPath(k)), k);
    for (const char* u : {"KEYBOARD", "MOUSE", "BOOK", "BOOKS", "BOWL", "MUG"}) QVERIFY2(fs::exists(synth::objectModelPath(u)), u);
    // The Pringles can is 7.5 cm x 23 cm (plus its lid).
    const json p = readJsonFile(synth::objectModelPath("PRINGLES"));
    QVERIFY(std::fabs(p["size"][0].get<double>() - 0.077) < 0.005);
    QVERIFY(std::fabs(p["size"][2].get<double>() - 0.242) < 0.015);
  }

  // A model reference is equivalent to inlining the model's primitives at the pose.
  void modelReferenceMatchesInline() {
    const json model = readJsonFile(synth::objectModelPath("PFANNER"));
    json base;
    base["name"] = "t";
    base["camera"] = {{"target", {0, 0, 0.1}}, {"elevation_deg", 35}, {"distance", 0.8}};
    base["sensor"] = {{"jitter_translation", 0}, {"jitter_rotation_deg", 0}};
    base["furniture"] = json::array({{{"type", "plane"}, {"point", {0, 0, 0}}, {"normal", {0, 0, 1}}, {"material", {200, 200, 200}}}});
    json a = base, b = base;
    a["objects"] = json::array({{{"model", "PFANNER"}, {"position", {0.05, 0, 0}}, {"yaw_deg", 30}}});
    b["objects"] = json::array({{{"name", "PFANNER"}, {"pose", {{"position", {0.05, 0, 0}}, {"yaw_deg", 30}}}, {"primitives", model["primitives"]}}});
    const Scan sa = synth::renderScan(*synth::parseSceneDescription(a, "a.json"), 0, 3);
    const Scan sb = synth::renderScan(*synth::parseSceneDescription(b, "b.json"), 0, 3);
    QCOMPARE(sa.gt_labels, sb.gt_labels);
    QCOMPARE(sa.object_names.at(1), std::string("PFANNER"));
    const auto n = std::count(sa.gt_labels.begin(), sa.gt_labels.end(), 20u);
    QVERIFY2(n > 2000, qPrintable(QString::number(n)));
    // Errors name the field.
    json c = base;
    c["objects"] = json::array({{{"model", "NO-SUCH-OBJECT"}}});
    // A missing object model is reported under the referring description and key.
    try {
      synth::parseSceneDescription(c, "c.json");
      QFAIL("a missing object model was accepted");
    } catch (const Error& e) {
      const QString m = e.what();
      QVERIFY2(m.contains("c.json") && m.contains("objects[0].model") && m.contains("does not exist"), e.what());
    }
    c["objects"] = json::array({{{"model", "PFANNER"}, {"size", 3}}});
    QVERIFY_THROWS_EXCEPTION(FormatError, synth::parseSceneDescription(c, "c.json"));
  }

  void everySceneRendersWithGroundTruth_data() {
    QTest::addColumn<QString>("path");
    for (const auto& s : libraryScenes()) QTest::newRow(fs::path(s).stem().string().c_str()) << QString::fromStdString(s);
  }

  void everySceneRendersWithGroundTruth() {
    QFETCH(QString, path);
    const auto d = synth::loadSceneDescription(path.toStdString());
    QVERIFY(!d->group.empty());
    QVERIFY(d->objects.size() >= 3);
    const Scan s = synth::renderScan(*d, 0, d->seed);
    QCOMPARE(int(s.cloud->width), 640);
    QCOMPARE(int(s.cloud->height), 480);
    QCOMPARE(s.gt_labels.size(), s.size());
    const auto ids = s.groundTruthObjects();
    std::map<std::uint32_t, std::size_t> count;
    std::map<std::uint32_t, double> sum_u;
    for (std::size_t i = 0; i < ids.size(); ++i)
      if (ids[i]) {
        ++count[ids[i]];
        sum_u[ids[i]] += double(i % 640);
      }
    std::size_t support = 0;
    for (auto l : s.gt_labels) support += (l >= 1 && l <= 9);
    QVERIFY(support > 10000);

    QString line = QString::fromStdString(d->name) + ":";
    std::vector<std::pair<double, std::string>> order;
    int annotated = 0;
    for (std::size_t k = 0; k < d->objects.size(); ++k) {
      const auto id = std::uint32_t(k + 1);
      const auto& o = d->objects[k];
      line += QString(" %1=%2").arg(QString::fromStdString(o.name)).arg(count[id]);
      QCOMPARE(s.object_names.at(id), o.name);
      // Known objects are annotated, unknown ones never are; both have ground truth.
      QCOMPARE(o.in_annotation, isKnown(o.name));
      QVERIFY2(count[id] > (o.in_annotation ? 300u : 100u), qPrintable(line));
      if (o.in_annotation) {
        ++annotated;
        order.emplace_back(sum_u[id] / double(count[id]), o.name);
      }
    }
    qInfo("%s", qPrintable(line));
    std::sort(order.begin(), order.end());
    std::vector<std::string> image_order;
    for (const auto& [u, n] : order) image_order.push_back(n);
    QCOMPARE(synth::sceneAnnotation(*d), image_order);
    QVERIFY(annotated >= 3 && annotated <= 6);
  }

  // Same seed: byte-identical files; another seed: different noise.
  void sameSeedSameFiles() {
    const std::string scene = rasor::sourceDir() + "/scenes/couch/couch-1.json";
    QTemporaryDir tmp;
    QVERIFY(tmp.isValid());
    const std::string a = tmp.path().toStdString() + "/a", b = tmp.path().toStdString() + "/b";
    writeScene(openScene(scene, 2), a);
    writeScene(openScene(scene, 2), b);
    int files = 0;
    for (const auto& e : fs::directory_iterator(a)) {
      ++files;
      const std::string other = b + "/" + e.path().filename().string();
      QVERIFY2(readFile(e.path().string()) == readFile(other), e.path().c_str());
    }
    QVERIFY(files >= 3);  // scene.json + 2 scans
    const auto d = synth::loadSceneDescription(scene);
    const Scan s1 = synth::renderScan(*d, 0, 1), s2 = synth::renderScan(*d, 0, 2);
    int differ = 0;
    for (std::size_t i = 0; i < s1.size(); ++i) differ += std::memcmp((*s1.cloud)[i].data, (*s2.cloud)[i].data, 12) != 0;
    QVERIFY(differ > 1000);
  }

  // Defaults: 120 rotations x 6 elevations, elevation-major, phi every 3 deg from 0.
  void turntableViewsByDefault() {
    const synth::TurntableOptions o;
    const auto v = synth::turntableViews(o);
    QCOMPARE(int(v.size()), 720);
    const float elev[] = {20, 25, 30, 35, 40, 45};
    std::set<std::string> files;
    for (int i = 0; i < 720; ++i) {
      QCOMPARE(v[i].index, i);
      QCOMPARE(v[i].phi_deg, float(3 * (i % 120)));
      QCOMPARE(v[i].theta_deg, elev[i / 120]);
      files.insert(v[i].file);
    }
    QCOMPARE(int(files.size()), 720);
    synth::TurntableOptions c;
    c.step_deg = 45;
    c.elevations_deg = {30};
    QCOMPARE(int(synth::turntableViews(c).size()), 8);
    c.step_deg = 7;  // does not divide 360
    QVERIFY_THROWS_EXCEPTION(ParameterError, synth::turntableViews(c));
  }

  // A few rendered views: the object is there, turning it changes the view, the plate is support.
  void turntableRendersViews() {
    synth::TurntableOptions o;
    o.step_deg = 90;
    o.elevations_deg = {20, 45};
    const auto v = synth::turntableViews(o);
    QCOMPARE(int(v.size()), 8);
    QTemporaryDir tmp;
    o.elevations_deg = {30};
    const auto written = synth::writeTurntable("PFANNER", tmp.path().toStdString(), o);
    QCOMPARE(int(written.size()), 4);
    const json index = readJsonFile(tmp.path().toStdString() + "/views.json");
    QCOMPARE(int(index["views"].size()), 4);
    QCOMPARE(index["views"][1]["phi_deg"].get<double>(), 90.0);
    QCOMPARE(index["views"][1]["theta_deg"].get<double>(), 30.0);
    const Scan a = loadScan(tmp.path().toStdString() + "/view_0000.pcd");
    const Scan b = loadScan(tmp.path().toStdString() + "/view_0001.pcd");
    const auto na = std::count(a.gt_labels.begin(), a.gt_labels.end(), 20u), nb = std::count(b.gt_labels.begin(), b.gt_labels.end(), 20u);
    const auto plate = std::count(a.gt_labels.begin(), a.gt_labels.end(), 1u);
    qInfo("PFANNER at phi 0: %ld px, at phi 90: %ld px, support %ld px", long(na), long(nb), long(plate));
    QVERIFY(na > 2000 && nb > 2000);
    // The 9 cm face turned away and the 6 cm face turned to the sensor: fewer pixels.
    QVERIFY(nb < na);
    QVERIFY(plate > 5000);
  }
};

QTEST_APPLESS_MAIN(TestSceneLibrary)
#include "tst_scene_library.moc"
