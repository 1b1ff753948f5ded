// Colour evidence of recognition: the histogram's invariance to shading, and known answers on the
// virtual turntable: a box of a model object's size and shape but another colour is rejected
// ("colour mismatch"), the same box in the model's colour is recognised, and switching colour
// off (the behaviour without colour) names both again. Also: the model file's colour data
// round-trips, format 2 (no colour) still loads with the colour check off, and damaged or
// hand-made files with NaN, Inf or out-of-range numbers fail with one FormatError naming the file.
#include <QtTest>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include "common/testdata.h"
#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/common/json.h"
#include "core/common/timer.h"
#include "core/recognition/colour.h"
#include "core/recognition/model.h"
#include "core/recognition/recognizer.h"
#include "core/synth/turntable.h"
#include "core/synth/virtual_kinect.h"

using namespace rasor;
namespace fs = std::filesystem;

namespace {

// Two boxes of other sizes and colours keep it quick; the colour background needs two objects.
const std::vector<std::string> kObjects{"CHOCLAIT-CHIPS", "PFANNER"};

synth::TurntableOptions trainOptions() {
  synth::TurntableOptions o;
  o.step_deg = 30.f;
  o.elevations_deg = {35.f};
  return o;
}

/// Views between the training views: 15 deg off in phi.
std::vector<synth::TurntableView> testViews() {
  synth::TurntableOptions o;
  o.step_deg = 90.f;
  o.elevations_deg = {35.f};
  auto v = synth::turntableViews(o);
  for (auto& x : v) x.phi_deg += 15.f;
  return v;
}

/// CHOCLAIT-CHIPS' object model with every palette colour replaced: same size, same shape, same
/// texture layout, another colour (a green and grey box).
std::string recolouredBox() {
  nlohmann::json j = readJsonFile(synth::objectModelPath("CHOCLAIT-CHIPS"));
  j["name"] = "GREEN-BOX";
  for (auto& p : j["primitives"]) {
    auto& m = p["material"];
    if (m.contains("colors")) {
      const nlohmann::json palette = {{40, 150, 60}, {30, 110, 45}, {150, 200, 150}, {90, 90, 90}, {60, 170, 80}};
      for (std::size_t i = 0; i < m["colors"].size(); ++i) m["colors"][i] = palette[i % palette.size()];
    }
    if (m.contains("color")) m["color"] = {40, 150, 60};
  }
  const std::string path = test::outputPath("colour_green_box.json");
  std::ofstream(path) << j.dump(1);
  return path;
}

ClusterDescriptor describeView(const std::string& object, const synth::TurntableView& v, const synth::TurntableOptions& o) {
  const Scan s = synth::renderTurntableView(object, v, o);
  return describeCluster(*s.cloud, trainingCluster(s), DescriptorParams{});
}

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void spit(const std::string& p, const std::string& b) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(b.data(), static_cast<std::streamsize>(b.size()));
}

/// A model file split into header JSON and records, rebuilt with a valid checksum: mutations
/// that pass the checksum must be caught by the range checks.
struct ModelBytes {
  std::uint32_t version = 0;
  nlohmann::json header;
  std::string records;
  static ModelBytes parse(const std::string& b) {
    ModelBytes m;
    std::memcpy(&m.version, b.data() + 8, 4);
    std::uint32_t hlen;
    std::memcpy(&hlen, b.data() + 12, 4);
    m.header = parseJson(b.substr(16, hlen), "model header");
    m.records = b.substr(16 + hlen, b.size() - 16 - hlen - 8);
    return m;
  }
  std::string bytes() const {
    const std::string h = header.dump();
    std::string b("RASORVFH");
    auto put = [&b](const auto v) { b.append(reinterpret_cast<const char*>(&v), sizeof(v)); };
    put(version);
    put(std::uint32_t(h.size()));
    b += h;
    b += records;
    put(fnv1a(b.data(), b.size()));
    return b;
  }
  void setFloat(std::size_t offset, float v) { std::memcpy(&records[offset], &v, 4); }
};

constexpr std::size_t kRecordV3 = 4 + 4 * 4 + 3 * 4 + 2 * 4 + 4 * kColourBins + 4 * kVfhBins;

}  // namespace

class TestColour : public QObject {
  Q_OBJECT
  VfhModel model_;
  std::string green_;
  std::vector<ClusterDescriptor> box_, green_box_;

 private slots:
  void initTestCase() {
    Stopwatch sw;
    const auto o = trainOptions();
    std::vector<TrainingView> tv;
    for (const auto& obj : kObjects)
      for (const auto& v : synth::turntableViews(o)) tv.push_back(makeTrainingView(synth::renderTurntableView(obj, v, o), obj, v.phi_deg, v.theta_deg, {}));
    model_ = trainModel(tv, TrainOptions{});
    QVERIFY(model_.has_colour);
    green_ = recolouredBox();
    for (const auto& v : testViews()) {
      box_.push_back(describeView("CHOCLAIT-CHIPS", v, o));
      green_box_.push_back(describeView(green_, v, o));
      QVERIFY(box_.back().valid && green_box_.back().valid);
    }
    qInfo("trained %zu views and described %zu test views in %.0f ms; colour background mu %.3f sigma %.3f", model_.size(),
          2 * box_.size(), sw.ms(), model_.colour_mu, model_.colour_sigma);
  }

  /// Shading (a factor on every channel) changes neither hue nor saturation; grey goes to grey bins.
  void histogramIgnoresShading() {
    ColourHistogram bright{}, dark{}, grey{};
    addColour(bright, 200, 80, 40);
    addColour(dark, 100, 40, 20);
    QVERIFY(colourDistance(bright, dark) < 1e-6f);
    addColour(grey, 128, 128, 128);
    float chroma = 0;
    for (int i = 0; i < kHueBins * kSaturationRings; ++i) chroma += grey[i];
    QCOMPARE(chroma, 0.f);
    QVERIFY(colourDistance(bright, grey) > 1.99f);
    // Hue is shared between neighbouring sectors, so a small hue shift (6 deg) moves little
    // weight, a large one (60 deg) all of it.
    ColourHistogram shifted{}, far{};
    addColour(shifted, 200, 95, 40);
    addColour(far, 200, 200, 40);
    QVERIFY2(colourDistance(bright, shifted) < 0.3f, qPrintable(QString::number(colourDistance(bright, shifted))));
    QVERIFY(colourDistance(bright, far) > 1.9f);
    Cloud c;
    for (int i = 0; i < 10; ++i) {
      PointT p;
      p.x = p.y = 0.f;
      p.z = 1.f;
      p.r = 200, p.g = 30, p.b = 30;
      c.push_back(p);
    }
    c.points[3].x = NAN;
    std::vector<int> idx{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 42};
    const ColourHistogram h = colourHistogram(c, idx);
    float sum = 0;
    for (float v : h) sum += v;
    QVERIFY(std::fabs(sum - 1.f) < 1e-5f);
  }

  /// colourHistogram takes a table-driven path for 8-bit channels; it must give the same sums as
  /// addColour, bit for bit, for every colour (the shipped model's histograms were made by it).
  void eightBitPathEqualsAddColour() {
    Cloud c;
    c.resize(256);
    std::vector<int> idx(256);
    for (int i = 0; i < 256; ++i) {
      idx[i] = i;
      c.points[i].x = c.points[i].y = 0.f;
      c.points[i].z = 1.f;
    }
    int differing = 0;
    for (int r = 0; r < 256; ++r)
      for (int g = 0; g < 256; ++g) {
        ColourHistogram ref{};
        for (int b = 0; b < 256; ++b) {
          c.points[b].r = static_cast<std::uint8_t>(r), c.points[b].g = static_cast<std::uint8_t>(g);
          c.points[b].b = static_cast<std::uint8_t>(b);
          addColour(ref, float(r), float(g), float(b));
        }
        for (float& v : ref) v = static_cast<float>(v / 256.0);
        const ColourHistogram h = colourHistogram(c, idx);
        differing += std::memcmp(h.data(), ref.data(), sizeof(float) * kColourBins) != 0;
      }
    QCOMPARE(differing, 0);
  }

  /// The known answers: same size and shape, another colour: rejected; the model's colour: named.
  void otherColourIsRejected() {
    int named = 0, rejected = 0, named_without_colour = 0;
    RecognitionParams off;
    off.colour = false;
    for (std::size_t i = 0; i < box_.size(); ++i) {
      const Recognition same = recognizeDescriptor(model_, box_[i], {});
      named += same.known && same.name == "CHOCLAIT-CHIPS";
      const Recognition green = recognizeDescriptor(model_, green_box_[i], {});
      QVERIFY2(!green.known, qPrintable(QString("view %1 named %2").arg(i).arg(QString::fromStdString(green.name))));
      rejected += green.reason == "colour mismatch";
      const Recognition g0 = recognizeDescriptor(model_, green_box_[i], off);
      named_without_colour += g0.known && g0.name == "CHOCLAIT-CHIPS";
      qInfo("view %zu: box %s (Q %.3g, colour %.3f), green box %s (%s, colour %.3f), without colour %s", i, same.name.c_str(), same.q,
            same.colour_difference, green.known ? green.name.c_str() : "unknown", green.reason.c_str(), green.colour_difference,
            g0.known ? g0.name.c_str() : "unknown");
    }
    const int n = int(box_.size());
    QVERIFY2(named == n, qPrintable(QString("box in the model's colour named in %1 of %2 views").arg(named).arg(n)));
    QVERIFY2(rejected == n, qPrintable(QString("green box rejected for its colour in %1 of %2 views").arg(rejected).arg(n)));
    // Only the colour tells them apart: without it, the green box is the biscuit box again.
    QVERIFY2(named_without_colour >= n - 1, qPrintable(QString("%1 of %2").arg(named_without_colour).arg(n)));
  }

  void viewsWithoutColourRowsAreAnError() {
    // A model extended in memory (the timing model of bench-recognition tiles its views) once kept
    // fewer colour rows than views, and recognition read past them (ASan, make sanitize).
    VfhModel tiled = model_;
    tiled.views.insert(tiled.views.end(), model_.views.begin(), model_.views.end());
    tiled.histograms.insert(tiled.histograms.end(), model_.histograms.begin(), model_.histograms.end());
    tiled.buildScanIndex();
    try {
      recognizeDescriptor(tiled, box_[0], {});
      QFAIL("no error for a model with fewer colour rows than views");
    } catch (const Error& e) {
      QVERIFY2(std::string(e.what()).find("colour rows") != std::string::npos, e.what());
    }
    RecognitionParams off;
    off.colour = false;
    QCOMPARE(recognizeDescriptor(tiled, box_[0], off).name, recognizeDescriptor(model_, box_[0], off).name);
    tiled.colours.insert(tiled.colours.end(), model_.colours.begin(), model_.colours.end());
    QCOMPARE(recognizeDescriptor(tiled, box_[0], {}).name, recognizeDescriptor(model_, box_[0], {}).name);
  }

  void colourRoundTripAndFormatTwo() {
    const std::string path = test::outputPath("colour_model.vfh");
    model_.save(path);
    const VfhModel m = VfhModel::load(path);
    QVERIFY(m.has_colour);
    QCOMPARE(m.colours, model_.colours);
    QCOMPARE(m.colour_mu, model_.colour_mu);
    for (std::size_t i = 0; i < m.size(); ++i) QCOMPARE(m.views[i].colour_sigma0, model_.views[i].colour_sigma0);
    QCOMPARE(recognizeDescriptor(m, green_box_[0], {}).reason, recognizeDescriptor(model_, green_box_[0], {}).reason);
    // A model without colour is written and read as format 2 and recognises without colour.
    VfhModel old = model_;
    old.has_colour = false;
    old.colours.clear();
    const std::string p2 = test::outputPath("colour_model_v2.vfh");
    old.save(p2);
    std::uint32_t version = 0;
    std::memcpy(&version, slurp(p2).data() + 8, 4);
    QCOMPARE(version, 2u);
    const VfhModel m2 = VfhModel::load(p2);
    QVERIFY(!m2.has_colour);
    RecognitionParams off;
    off.colour = false;
    for (const auto& d : green_box_) {
      const Recognition a = recognizeDescriptor(m2, d, {}), b = recognizeDescriptor(model_, d, off);
      QCOMPARE(a.known, b.known);
      QCOMPARE(a.name, b.name);
      QCOMPARE(a.q, b.q);
      QVERIFY(std::isnan(a.q_colour));
    }
    QVERIFY_THROWS_EXCEPTION(ParameterError, trainingViewsOf(m2));
  }

  /// Checksum-valid files with impossible numbers: one FormatError naming the file and the field.
  void impossibleNumbersRejected() {
    const std::string good = test::outputPath("colour_good.vfh");
    model_.save(good);
    const ModelBytes base = ModelBytes::parse(slurp(good));
    QCOMPARE(base.version, kModelFormatVersion);
    QCOMPARE(base.records.size(), model_.size() * kRecordV3);
    struct Case {
      const char* name;
      std::function<void(ModelBytes&)> mutate;
      const char* field;
    };
    const float nan = NAN, inf = INFINITY;
    const std::size_t r5 = 5 * kRecordV3;
    const std::vector<Case> cases{
        {"nan histogram", [&](ModelBytes& m) { m.setFloat(r5 + kRecordV3 - 4 * 10, nan); }, "descriptor 5 histogram"},
        {"huge histogram", [&](ModelBytes& m) { m.setFloat(r5 + kRecordV3 - 4, 1e30f); }, "descriptor 5 histogram"},
        {"negative histogram", [&](ModelBytes& m) { m.setFloat(r5 + kRecordV3 - 8, -1.f); }, "descriptor 5 histogram"},
        {"nan mu0", [&](ModelBytes& m) { m.setFloat(r5 + 12, nan); }, "descriptor 5 mu0"},
        {"inf sigma0", [&](ModelBytes& m) { m.setFloat(r5 + 16, inf); }, "descriptor 5 sigma0"},
        {"zero sigma0", [&](ModelBytes& m) { m.setFloat(r5 + 16, 0.f); }, "descriptor 5 sigma0"},
        {"inf phi", [&](ModelBytes& m) { m.setFloat(r5 + 4, inf); }, "descriptor 5 phi_deg"},
        {"half nan extent", [&](ModelBytes& m) { m.setFloat(r5 + 24, nan); }, "descriptor 5 extent"},
        {"nan colour mu0", [&](ModelBytes& m) { m.setFloat(r5 + 32, nan); }, "descriptor 5 colour_mu0"},
        {"zero colour sigma0", [&](ModelBytes& m) { m.setFloat(r5 + 36, 0.f); }, "descriptor 5 colour_sigma0"},
        {"nan colour bin", [&](ModelBytes& m) { m.setFloat(r5 + 40 + 4 * 3, nan); }, "descriptor 5 colour[3]"},
        {"colour over 1", [&](ModelBytes& m) { m.setFloat(r5 + 40, 0.9f), m.setFloat(r5 + 44, 0.9f); }, "descriptor 5 colour"},
        {"bad object", [&](ModelBytes& m) { const std::int32_t o = 7; std::memcpy(&m.records[r5], &o, 4); }, "descriptor 5"},
        {"leaf 0", [](ModelBytes& m) { m.header["descriptor"]["leaf"] = 0; }, "descriptor.leaf"},
        {"leaf -1", [](ModelBytes& m) { m.header["descriptor"]["leaf"] = -1; }, "descriptor.leaf"},
        {"leaf 1e300", [](ModelBytes& m) { m.header["descriptor"]["leaf"] = 1e300; }, "descriptor.leaf"},
        {"normal_k 0", [](ModelBytes& m) { m.header["descriptor"]["normal_k"] = 0; }, "descriptor.normal_k"},
        {"normal_k 1e9", [](ModelBytes& m) { m.header["descriptor"]["normal_k"] = 1000000000; }, "descriptor.normal_k"},
        {"normal_k text", [](ModelBytes& m) { m.header["descriptor"]["normal_k"] = "ten"; }, "descriptor.normal_k"},
        {"min_points 0", [](ModelBytes& m) { m.header["descriptor"]["min_points"] = 0; }, "descriptor.min_points"},
        {"normal_cell 0", [](ModelBytes& m) { m.header["descriptor"]["normal_cell"] = 0; }, "descriptor.normal_cell"},
        {"mu 1e38", [](ModelBytes& m) { m.header["background"]["mu"] = 1e38; }, "background.mu"},
        {"sigma 0", [](ModelBytes& m) { m.header["background"]["sigma"] = 0; }, "background.sigma"},
        {"colour mu -1", [](ModelBytes& m) { m.header["colour"]["mu"] = -1; }, "colour.mu"},
        {"colour bins", [](ModelBytes& m) { m.header["colour"]["bins"] = 26; }, "colour.bins"},
        {"no colour", [](ModelBytes& m) { m.header.erase("colour"); }, "header"},
        {"bins", [](ModelBytes& m) { m.header["bins"] = 307; }, "bins"},
        {"descriptors -1", [](ModelBytes& m) { m.header["descriptors"] = -1; }, "descriptors"},
        {"empty name", [](ModelBytes& m) { m.header["objects"][0] = ""; }, "objects[0]"},
    };
    for (const auto& c : cases) {
      ModelBytes m = base;
      c.mutate(m);
      const std::string p = test::outputPath(QString("colour_bad_%1.vfh").arg(QString(c.name).replace(' ', '_')));
      spit(p, m.bytes());
      try {
        VfhModel::load(p);
        QFAIL(qPrintable(QString("%1: loaded").arg(c.name)));
      } catch (const FormatError& e) {
        QCOMPARE(QString::fromStdString(e.source()), QString::fromStdString(p));
        QVERIFY2(QString::fromStdString(e.field()).startsWith(c.field), qPrintable(QString("%1: %2").arg(c.name, e.what())));
        QVERIFY2(!QString(e.what()).contains('\n'), e.what());
      }
    }
  }

  /// Random bit flips with a recomputed checksum: each file either fails with a FormatError naming
  /// it, or loads into a model that recognises without crashing and with sane numbers.
  void bitFlippedModelsNeverCrash() {
    const std::string good = test::outputPath("colour_flip_base.vfh");
    model_.save(good);
    const ModelBytes base = ModelBytes::parse(slurp(good));
    std::mt19937 rng(18);
    int rejected = 0, loaded = 0;
    const std::string p = test::outputPath("colour_flipped.vfh");
    for (int t = 0; t < 300; ++t) {
      ModelBytes m = base;
      const std::size_t byte = std::uniform_int_distribution<std::size_t>(0, m.records.size() - 1)(rng);
      m.records[byte] = char(m.records[byte] ^ (1 << std::uniform_int_distribution<int>(0, 7)(rng)));
      spit(p, m.bytes());
      try {
        const VfhModel f = VfhModel::load(p);
        ++loaded;
        for (const auto* d : {&box_[t % box_.size()], &green_box_[t % green_box_.size()]}) {
          const Recognition r = recognizeDescriptor(f, *d, {});
          QVERIFY(r.q >= 0 && !std::isnan(r.q));
          QVERIFY(r.confidence >= 0 && r.confidence <= 1 + 1e-9);
        }
      } catch (const FormatError& e) {
        ++rejected;
        QCOMPARE(QString::fromStdString(e.source()), QString::fromStdString(p));
      }
    }
    qInfo("300 bit flips: %d rejected, %d loaded and recognised", rejected, loaded);
    QVERIFY(rejected > 0);
  }
};

QTEST_APPLESS_MAIN(TestColour)
#include "tst_colour.moc"
