// Known-answer tests of the virtual Kinect: depth and noise on planes against the sensor model,
// projector shadows beside edges, determinism, ground truth, the bundled default scene, and the
// errors of the description parser.
#include <QtTest>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <set>

#include "core/common/build_info.h"
#include "core/common/error.h"
#include "core/common/json.h"
#include "core/synth/kinect_model.h"
#include "core/synth/virtual_kinect.h"

using nlohmann::json;
using namespace rasor;

namespace {

/// A sensor at height 1 m looking horizontally along world +y: sensor z = world y, sensor x =
/// world x, sensor y = -world z. Jitter off unless asked for, so geometry is exact.
json lookingAlongY(bool jitter = false) {
  json j;
  j["name"] = "test";
  j["camera"] = {{"position", {0, 0, 1}}, {"look_at", {0, 1, 1}}};
  if (!jitter) j["sensor"] = {{"jitter_translation", 0}, {"jitter_rotation_deg", 0}};
  j["furniture"] = json::array();
  j["objects"] = json::array();
  return j;
}

/// A matte wall facing the sensor at sensor depth z.
json wallAt(double z) {
  return {{"type", "plane"}, {"point", {0, z, 0}}, {"normal", {0, -1, 0}}, {"material", {180, 170, 160}}};
}

Scan render(const json& j, int scan = 0, std::uint32_t seed = 1) {
  return synth::renderScan(*synth::parseSceneDescription(j, "test.json"), scan, seed);
}

const PointT& at(const Scan& s, int u, int v) { return (*s.cloud)[static_cast<std::size_t>(v) * s.cloud->width + static_cast<std::size_t>(u)]; }

struct Stats {
  double mean = 0, sigma = 0;
  std::size_t n = 0, invalid = 0;
};

/// Depth statistics in a centred window of half-size `h` px.
Stats windowStats(const Scan& s, int h) {
  Stats st;
  double sum = 0, sum2 = 0;
  for (int v = 240 - h; v < 240 + h; ++v)
    for (int u = 320 - h; u < 320 + h; ++u) {
      const float z = at(s, u, v).z;
      if (!std::isfinite(z)) {
        ++st.invalid;
        continue;
      }
      sum += z;
      sum2 += double(z) * z;
      ++st.n;
    }
  st.mean = sum / double(st.n);
  st.sigma = std::sqrt(std::max(0.0, sum2 / double(st.n) - st.mean * st.mean));
  return st;
}

/// Bitwise equality of what a scan stores (x, y, z, rgba; PCL's padding bytes are undefined).
bool sameCloud(const Scan& a, const Scan& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const PointT &p = (*a.cloud)[i], &q = (*b.cloud)[i];
    if (std::memcmp(p.data, q.data, 3 * sizeof(float)) != 0 || p.rgba != q.rgba) return false;
  }
  return true;
}

/// Expects a FormatError whose message names `source` and `field` and contains `problem`.
void expectFormatError(const json& j, const std::string& field, const std::string& problem) {
  try {
    synth::parseSceneDescription(j, "scenes/x.json");
    QFAIL(qPrintable(QString::fromStdString("no error for field " + field)));
  } catch (const FormatError& e) {
    const std::string what = e.what();
    QVERIFY2(e.source() == "scenes/x.json", what.c_str());
    QVERIFY2(e.field() == field, what.c_str());
    QVERIFY2(what.find("scenes/x.json: " + field + ": ") == 0, what.c_str());
    QVERIFY2(what.find(problem) != std::string::npos, what.c_str());
  }
}

}  // namespace

class TestVirtualKinect : public QObject {
  Q_OBJECT
 private slots:
  void planeDepthAndNoise_data() {
    QTest::addColumn<double>("z");
    QTest::newRow("1.0 m") << 1.0;
    QTest::newRow("2.5 m") << 2.5;
  }

  // A fronto-parallel wall: mean depth is the true depth, the spread is the model's axial sigma
  // (Nguyen et al.: 1.9 mm at 1 m, 9.6 mm at 2.5 m), and the values sit on the sensor's grid.
  void planeDepthAndNoise() {
    QFETCH(double, z);
    json j = lookingAlongY();
    j["furniture"].push_back(wallAt(z));
    const Scan s = render(j);
    QCOMPARE(int(s.cloud->width), 640);
    QCOMPARE(int(s.cloud->height), 480);
    QVERIFY(!s.cloud->is_dense);
    const Stats st = windowStats(s, 60);
    const synth::SensorModel model;
    // Inside 60 px of the centre the incidence angle stays below 7 deg: the angle term is nil.
    const double expected = synth::axialNoiseSigma(float(z), 0.f);
    qInfo("z = %.2f m: mean %.5f m, sigma %.2f mm (model %.2f mm), %zu valid", z, st.mean, st.sigma * 1e3, expected * 1e3, st.n);
    QVERIFY(st.invalid < 30);  // a matte wall at normal incidence has no dropout
    QVERIFY2(std::fabs(st.mean - z) < 0.25 * expected, "mean depth is biased");
    QVERIFY2(st.sigma > 0.8 * expected && st.sigma < 1.2 * expected, "noise sigma off the model");
    // Every depth is a whole millimetre (OpenNI output) close to a 1/8-px disparity level.
    const float fb = model.disparity_focal * model.baseline;
    for (int u = 300; u < 340; ++u) {
      const float d = at(s, u, 240).z;
      QVERIFY(std::fabs(d * 1000.f - std::round(d * 1000.f)) < 1e-3f);
      const float levels = fb / d * model.subpixel;
      QVERIFY(std::fabs(levels - std::round(levels)) < 0.5f * 0.001f * levels / d + 1e-3f);
      // x and y come from the pixel grid and the measured depth.
      QVERIFY(std::fabs(at(s, u, 240).x - (u - 319.5f) * d / 525.f) < 1e-6f);
    }
  }

  void noiseModelFormula() {
    // Nguyen, Izadi & Lovell 2012: 0.0012 + 0.0019 (z - 0.4)^2 at small angles.
    QVERIFY(std::fabs(synth::axialNoiseSigma(1.0f, 0.f) - 0.001884f) < 1e-6f);
    QVERIFY(std::fabs(synth::axialNoiseSigma(0.4f, 0.f) - 0.0012f) < 1e-6f);
    // Grows at grazing angles.
    QVERIFY(synth::axialNoiseSigma(1.f, 1.3f) > 2.f * synth::axialNoiseSigma(1.f, 0.3f));
    const synth::SensorModel s;
    QCOMPARE(synth::grazingDropoutProbability(s, 60.f * float(M_PI) / 180.f), 0.f);
    QCOMPARE(synth::grazingDropoutProbability(s, 89.f * float(M_PI) / 180.f), 1.f);
    const float mid = synth::grazingDropoutProbability(s, 83.f * float(M_PI) / 180.f);
    QVERIFY(mid > 0.2f && mid < 0.8f);
    // One disparity step at 1 m is z^2 / (f b 8) = 2.9 mm.
    QVERIFY(std::fabs(synth::disparityStep(s, 1.f) - 1.f / (580.f * 0.075f * 8.f)) < 1e-7f);
  }

  void outOfRangeIsInvalid() {
    for (const double z : {0.45, 4.8}) {
      json j = lookingAlongY();
      j["furniture"].push_back(wallAt(z));
      const Scan s = render(j);
      QCOMPARE(s.validCount(), std::size_t(0));
      for (std::uint32_t l : s.gt_labels) QCOMPARE(l, 0u);
    }
  }

  void borderIsInvalid() {
    json j = lookingAlongY();
    j["furniture"].push_back(wallAt(1.0));
    j["sensor"]["border"] = {5, 6, 7, 8};
    const Scan s = render(j);
    QVERIFY(!std::isfinite(at(s, 4, 240).z));
    QVERIFY(std::isfinite(at(s, 5, 240).z));
    QVERIFY(!std::isfinite(at(s, 320, 5).z));
    QVERIFY(std::isfinite(at(s, 320, 6).z));
    QVERIFY(!std::isfinite(at(s, 639 - 6, 240).z));
    QVERIFY(std::isfinite(at(s, 639 - 7, 240).z));
    QVERIFY(!std::isfinite(at(s, 320, 479 - 7).z));
    QVERIFY(std::isfinite(at(s, 320, 479 - 8).z));
  }

  // A 20 cm cube 0.9 m in front of a wall at 1.5 m. The projector sits 7.5 cm to the right
  // (+x), so it cannot light a band of the wall left of the cube: from the geometry that band
  // spans u = 243.9 .. 261.2 px (the cube's left silhouette edge). Right of the cube the
  // projector's shadow falls behind the cube itself, so no band there.
  void projectorShadowBand() {
    json j = lookingAlongY();
    j["furniture"].push_back(wallAt(1.5));
    j["objects"].push_back({{"name", "CUBE"}, {"type", "box"}, {"position", {0, 1.0, 1}}, {"size", {0.2, 0.2, 0.2}},
                            {"material", {200, 40, 40}}});
    const Scan s = render(j);
    double left_nan = 0, left_n = 0, right_nan = 0, right_n = 0, far_nan = 0, far_n = 0, run_sum = 0;
    int rows = 0;
    for (int v = 200; v < 280; ++v) {
      for (int u = 246; u <= 258; ++u) left_nan += !std::isfinite(at(s, u, v).z), ++left_n;
      for (int u = 384; u <= 404; ++u) right_nan += !std::isfinite(at(s, u, v).z), ++right_n;
      for (int u = 40; u <= 200; ++u) far_nan += !std::isfinite(at(s, u, v).z), ++far_n;
      for (int u = 430; u <= 600; ++u) far_nan += !std::isfinite(at(s, u, v).z), ++far_n;
      // Width of the invalid run directly left of the cube's left edge.
      int u = 262;
      while (u > 0 && at(s, u, v).z < 1.2f) --u;  // cube pixels (or already the band)
      int run = 0;
      while (u > 0 && !std::isfinite(at(s, u, v).z)) --u, ++run;
      run_sum += run;
      ++rows;
    }
    const double mean_run = run_sum / rows;
    qInfo("shadow: left band %.3f invalid, right band %.3f, far %.4f, mean run %.1f px (geometry 17.3)", left_nan / left_n,
          right_nan / right_n, far_nan / far_n, mean_run);
    QVERIFY(left_nan / left_n > 0.95);
    QVERIFY(right_nan / right_n < 0.03);
    QVERIFY(far_nan / far_n < 0.005);
    QVERIFY(mean_run > 14.0 && mean_run < 21.0);
    // The cube's front face (normal incidence, lit by the projector) is valid.
    QVERIFY(std::isfinite(at(s, 320, 240).z));
    QVERIFY(std::fabs(at(s, 320, 240).z - 0.9f) < 0.01f);
  }

  void deterministic() {
    const auto d = synth::loadSceneDescription(rasor::sourceDir() + "/scenes/tabletop/default.json");
    const Scan a = synth::renderScan(*d, 3, 42);
    const Scan b = synth::renderScan(*d, 3, 42);
    QVERIFY(sameCloud(a, b));
    QVERIFY(a.gt_labels == b.gt_labels);
    QVERIFY(a.up == b.up);
    // Independent of the number of threads.
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
    const Scan c = synth::renderScan(*d, 3, 42);
    omp_set_num_threads(std::max(2, threads));
    const Scan e = synth::renderScan(*d, 3, 42);
    omp_set_num_threads(threads);
    QVERIFY(sameCloud(a, c));
    QVERIFY(sameCloud(a, e));
    QVERIFY(a.gt_labels == c.gt_labels);

    // Another scan index (or seed) re-draws noise and jitter.
    for (const auto& [scan, seed] : {std::pair{4, 42u}, std::pair{3, 43u}}) {
      const Scan o = synth::renderScan(*d, scan, seed);
      std::size_t both = 0, differ = 0;
      for (std::size_t i = 0; i < a.size(); ++i) {
        const float za = (*a.cloud)[i].z, zo = (*o.cloud)[i].z;
        if (!std::isfinite(za) || !std::isfinite(zo)) continue;
        ++both;
        differ += za != zo;
      }
      qInfo("scan %d seed %u: %zu of %zu depths differ", scan, seed, differ, both);
      QVERIFY(both > 150000);
      QVERIFY(differ > both / 2);
      QVERIFY(!(a.up == o.up));
      QVERIFY(a.up.dot(o.up) > std::cos(1.5 * M_PI / 180));  // jitter stays small
    }
  }

  void groundTruthAndNames() {
    json j = lookingAlongY(true);
    j["furniture"].push_back({{"type", "plane"}, {"point", {0, 0, 0.6}}, {"normal", {0, 0, 1}}, {"material", {120, 120, 120}}});
    j["furniture"].push_back(wallAt(2.0));
    // Two objects standing on the floor plane at z = 0.6: a box left, a cylinder right.
    j["objects"].push_back({{"name", "LEFTBOX"},
                            {"pose", {{"position", {-0.2, 1.2, 0.6}}, {"yaw_deg", 20}}},
                            {"primitives", {{{"type", "box"}, {"position", {0, 0, 0.1}}, {"size", {0.1, 0.1, 0.2}}, {"material", {20, 200, 20}}}}}});
    j["objects"].push_back({{"name", "RIGHTCAN"},
                            {"pose", {{"position", {0.2, 1.2, 0.6}}}},
                            {"primitives",
                             {{{"type", "cylinder"}, {"position", {0, 0, 0.1}}, {"radius", 0.05}, {"height", 0.2}, {"material", {20, 20, 200}}},
                              {{"type", "sphere"}, {"position", {0, 0, 0.22}}, {"radius", 0.03}, {"material", {20, 20, 200}}}}}});
    const auto d = synth::parseSceneDescription(j, "gt.json");
    QCOMPARE(synth::sceneAnnotation(*d), (std::vector<std::string>{"LEFTBOX", "RIGHTCAN"}));
    QCOMPARE(synth::sceneSeed(*d), 1u);
    const Scan s = synth::renderScan(*d, 0, 7);
    QVERIFY(s.up_known);
    // Sensor looks horizontally: world up is sensor -y (up to the 0.2 deg jitter).
    QVERIFY(s.up.dot(Eigen::Vector3f(0, -1, 0)) > 0.9995f);
    QCOMPARE(s.object_names.size(), std::size_t(2));
    QCOMPARE(s.object_names.at(1), std::string("LEFTBOX"));
    QCOMPARE(s.object_names.at(2), std::string("RIGHTCAN"));

    std::map<std::uint32_t, std::size_t> count;
    std::map<std::uint32_t, double> mean_u;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const std::uint32_t l = s.gt_labels[i];
      const bool valid = std::isfinite((*s.cloud)[i].z);
      QVERIFY((l == 0) == !valid);  // mOSD: 0 exactly for invalid points
      count[l]++;
      mean_u[l] += double(i % 640);
    }
    QCOMPARE(count.size(), std::size_t(4));
    QVERIFY(count.count(1) && count.count(20) && count.count(30));
    QCOMPARE(objectIdFromLabel(20), 1u);
    QCOMPARE(objectIdFromLabel(30), 2u);
    QCOMPARE(objectIdFromLabel(1), 0u);
    // Box 10 x 20 cm at 1.2 m: about 44 x 88 px of front faces, minus shadowed/fringe pixels.
    qInfo("points: box %zu, can %zu, support %zu", count[20], count[30], count[1]);
    QVERIFY(count[20] > 2500 && count[20] < 6500);
    QVERIFY(count[30] > 2500 && count[30] < 7500);
    QVERIFY(mean_u[20] / count[20] < 320 && mean_u[30] / count[30] > 320);
    // Points labelled as an object lie on it: the box's points within its extent.
    const auto groundTruthObjects = s.groundTruthObjects();
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (groundTruthObjects[i] != 1) continue;
      const PointT& p = (*s.cloud)[i];
      QVERIFY(p.z > 1.1f && p.z < 1.32f);
      QVERIFY(p.x > -0.3f && p.x < -0.1f);
    }
  }

  void defaultScene() {
    const auto d = synth::loadSceneDescription(rasor::sourceDir() + "/scenes/tabletop/default.json");
    QCOMPARE(synth::sceneName(*d), std::string("default"));
    QCOMPARE(synth::sceneGroup(*d), std::string("tabletop"));
    const std::vector<std::string> expected{"PRINGLES", "PFANNER", "KAFFEEKANNE"};
    QCOMPARE(synth::sceneAnnotation(*d), expected);

    QElapsedTimer timer;
    timer.start();
    const int n = 3;
    Scan s;
    for (int i = 0; i < n; ++i) s = synth::renderScan(*d, i, synth::sceneSeed(*d));
    qInfo("default scene: %.1f ms per 640x480 scan (%d threads)", double(timer.nsecsElapsed()) / 1e6 / n, omp_get_max_threads());

    // Every object present with a plausible point count, inside the thesis' crop box.
    std::map<std::uint32_t, std::size_t> count, in_crop;
    std::map<std::uint32_t, double> mean_u;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const std::uint32_t l = s.gt_labels[i];
      if (l == 0) continue;
      const PointT& p = (*s.cloud)[i];
      count[l]++;
      mean_u[l] += double(i % 640);
      in_crop[l] += std::fabs(p.x) <= 0.5f && std::fabs(p.y) <= 0.5f && p.z >= 0.4f && p.z <= 1.5f;
    }
    QCOMPARE(s.object_names.size(), std::size_t(3));
    std::vector<std::pair<double, std::string>> order;
    for (std::uint32_t k = 1; k <= 3; ++k) {
      const std::uint32_t l = 10 * (k + 1);
      qInfo("%s: %zu points, %zu in crop box", s.object_names.at(k).c_str(), count[l], in_crop[l]);
      QVERIFY(count[l] > 2500 && count[l] < 20000);
      QCOMPARE(in_crop[l], count[l]);
      order.emplace_back(mean_u[l] / count[l], s.object_names.at(k));
    }
    // The annotation is the objects' left-to-right order in the image.
    std::sort(order.begin(), order.end());
    for (std::size_t k = 0; k < 3; ++k) QCOMPARE(order[k].second, expected[k]);
    // The table dominates the crop box; the floor is far below it (not in the crop box).
    qInfo("support: %zu points, %zu in crop box; valid %zu of %zu", count[1], in_crop[1], s.validCount(), s.size());
    QVERIFY(in_crop[1] > 80000);
    // Sensor looks down at about 35 deg: up is mostly -y, tilted towards -z.
    QVERIFY(std::fabs(std::asin(-s.up.z()) * 180 / M_PI - 35) < 1.5);

    // Without the annotation key it is computed, with the same result.
    json j = readJsonFile(rasor::sourceDir() + "/scenes/tabletop/default.json");
    QVERIFY(synth::isSceneDescription(j));
    j.erase("annotation");
    QCOMPARE(synth::sceneAnnotation(*synth::parseSceneDescription(j, "no-annotation.json")), expected);
  }

  void malformedDescriptions() {
    json base = lookingAlongY();
    base["objects"] = {{{"name", "A"}, {"type", "box"}, {"position", {0, 1, 1}}, {"size", {0.1, 0.1, 0.1}}},
                       {{"name", "B"}, {"type", "box"}, {"position", {0.2, 1, 1}}, {"size", {0.1, 0.1, 0.1}}},
                       {{"name", "C"}, {"type", "box"}, {"position", {0.4, 1, 1}}, {"size", {0.1, 0.1, 0.1}}}};
    synth::parseSceneDescription(base, "scenes/x.json");  // valid as it stands

    QVERIFY(!synth::isSceneDescription(json{{"name", "x"}}));
    QVERIFY(!synth::isSceneDescription(json{{"camera", 3}}));

    json j = base;
    j["objects"][2]["size"] = {0.1, -0.1, 0.1};
    expectFormatError(j, "objects[2].size", "must be 3 positive numbers");
    j = base;
    j["objects"][2]["size"] = {0.1, 0.1};
    expectFormatError(j, "objects[2].size", "must be 3 positive numbers");
    j = base;
    j["camera"] = {{"target", {0, 0, 0}}, {"elevation_deg", 35}};
    expectFormatError(j, "camera.distance", "is missing");
    j = base;
    j["camera"] = json::object();
    expectFormatError(j, "camera", "needs");
    j = base;
    j["camera"]["look_at"] = {0, 0, 2};  // straight up: parallel to up
    expectFormatError(j, "camera", "parallel");
    j = base;
    j.erase("name");
    expectFormatError(j, "name", "is missing");
    j = base;
    j["objects"][1]["sise"] = 1;
    expectFormatError(j, "objects[1].sise", "unknown key");
    j = base;
    j["objects"][0]["material"] = {{"texture", "marble"}, {"color", {1, 2, 3}}};
    expectFormatError(j, "objects[0].material.texture", "unknown texture");
    j = base;
    j["objects"][0]["material"] = {300, 0, 0};
    expectFormatError(j, "objects[0].material", "0..255");
    j = base;
    j["objects"][0]["type"] = "cone";
    expectFormatError(j, "objects[0].type", "unknown primitive type");
    j = base;
    j["objects"][0].erase("type");
    expectFormatError(j, "objects[0]", "needs primitives");
    j = base;
    j["annotation"] = {"A", "Z"};
    expectFormatError(j, "annotation[1]", "not the name of an object");
    j = base;
    j["sensor"]["noise_scale"] = "high";
    expectFormatError(j, "sensor.noise_scale", "must be a number");
    j = base;
    j["seed"] = -1;
    expectFormatError(j, "seed", "integer between");
    j = base;
    j["furniture"] = {{{"type", "cylinder"}, {"position", {0, 1, 0}}, {"radius", 0.1}, {"height", 0}}};
    expectFormatError(j, "furniture[0].height", "positive");

    // Files: missing -> IoError, broken JSON -> FormatError naming the file.
    QVERIFY_THROWS_EXCEPTION(IoError, synth::loadSceneDescription("/nonexistent/scene.json"));
    QTemporaryDir dir;
    const QString broken = dir.filePath("broken.json");
    QFile f(broken);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("{\"name\": \"x\", \"camera\": {");
    f.close();
    try {
      synth::loadSceneDescription(broken.toStdString());
      QFAIL("no error for broken JSON");
    } catch (const FormatError& e) {
      QVERIFY(std::string(e.what()).find(broken.toStdString()) == 0);
    }
  }
};

QTEST_APPLESS_MAIN(TestVirtualKinect)
#include "tst_virtual_kinect.moc"
