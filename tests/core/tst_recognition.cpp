// VFH recognition on the virtual turntable: a small model of the five known objects is trained
// from views rendered in memory (a 48 deg sector every 6 deg at 40 deg elevation, to stay fast;
// the even phi steps train, the odd ones are held out), then held-out views must be recognised, unknown objects rejected, the
// model file must round-trip and damaged model files must fail with a clear error.
#include <QtTest>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/testdata.h"
#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/common/timer.h"
#include "core/recognition/model.h"
#include "core/recognition/recognizer.h"
#include "core/synth/turntable.h"

using namespace rasor;
namespace fs = std::filesystem;

namespace {

constexpr float kSectorDeg = 48.f;
const std::vector<std::string> kKnown{"PRINGLES", "PFANNER", "KAFFEEKANNE", "KAFFEEMASCHINE", "CHOCLAIT-CHIPS"};

synth::TurntableOptions options() {
  synth::TurntableOptions o;
  o.step_deg = 6.f;
  o.elevations_deg = {40.f};
  return o;
}

struct Rendered {
  std::string object;
  synth::TurntableView view;
  ClusterDescriptor desc;
};

}  // namespace

class TestRecognition : public QObject {
  Q_OBJECT
  std::vector<Rendered> train_, held_;
  VfhModel model_;

 private slots:
  void initTestCase() {
    Stopwatch sw;
    const auto o = options();
    const auto views = synth::turntableViews(o);
    std::vector<TrainingView> tv;
    for (const auto& obj : kKnown)
      for (const auto& v : views) {
        if (v.phi_deg > kSectorDeg + 0.1f) continue;
        const Scan s = synth::renderTurntableView(obj, v, o);
        const auto cluster = trainingCluster(s);
        QVERIFY(!cluster.empty());
        Rendered r{obj, v, describeCluster(*s.cloud, cluster, DescriptorParams{})};
        QVERIFY2(r.desc.valid, obj.c_str());
        const int step = static_cast<int>(std::lround(v.phi_deg / o.step_deg));
        if (step % 2 == 0) {
          tv.push_back(TrainingView::of(obj, v.phi_deg, v.theta_deg, r.desc));
          train_.push_back(r);
        } else {
          held_.push_back(r);
        }
      }
    model_ = trainModel(tv, TrainOptions{});
    qInfo("rendered and described %zu views in %.0f ms; background mu %.1f sigma %.1f", train_.size() + held_.size(), sw.ms(),
          model_.mu, model_.sigma);
  }

  void errorModel() {
    QCOMPARE(model_.objects.size(), kKnown.size());
    QCOMPARE(model_.size(), train_.size());
    for (const auto& v : model_.views) {
      QVERIFY(v.mu0 > 0.f && v.sigma0 > 0.f);
      QVERIFY(v.sigma0 >= 0.15f * v.mu0 - 1e-4f);
    }
    QVERIFY(model_.sigma > 0.f);
    // The training view itself is its own nearest descriptor at distance 0.
    const auto nn = nearestDescriptors(model_, train_[3].desc.hist, 20);
    QCOMPARE(nn.size(), std::size_t(20));
    QCOMPARE(nn[0].view, 3);
    QCOMPARE(nn[0].error, 0.f);
    for (std::size_t i = 1; i < nn.size(); ++i) QVERIFY(nn[i - 1].error <= nn[i].error);
    // Exactness: compare with a brute-force scan.
    std::vector<float> all;
    for (std::size_t i = 0; i < model_.size(); ++i) all.push_back(chiSquare(held_[0].desc.hist.data(), model_.histogram(i)));
    std::sort(all.begin(), all.end());
    const auto nh = nearestDescriptors(model_, held_[0].desc.hist, 5);
    for (int i = 0; i < 5; ++i) QVERIFY(std::fabs(nh[i].error - all[i]) < 1e-3f * (1 + all[i]));
  }

  void scanIndexGivesTheFullScansNeighbours() {
    // The compact scan index drops the bins no model descriptor uses (VFH's size component is
    // off, so at least its 45 bins) and must still find exactly the full scan's neighbours.
    QVERIFY(model_.scanIndexValid());
    QVERIFY(model_.scan_index.bins.size() <= std::size_t(kVfhBins - 45));
    VfhModel plain = model_;  // a copy's index points at the other histograms: full scan
    QVERIFY(!plain.scanIndexValid());
    for (const auto& h : held_) {
      const auto a = nearestDescriptors(model_, h.desc.hist, 20), b = nearestDescriptors(plain, h.desc.hist, 20);
      QCOMPARE(a.size(), b.size());
      for (std::size_t i = 0; i < a.size(); ++i) {
        QCOMPARE(a[i].view, b[i].view);
        QVERIFY(std::fabs(a[i].error - b[i].error) <= 1e-4f * (1.f + b[i].error));
      }
    }
    plain.buildScanIndex();
    QVERIFY(plain.scanIndexValid());

    // Known answer: mass of the query in a bin that no model descriptor uses counts in full.
    VfhModel tiny;
    tiny.objects = {"A"};
    tiny.views.resize(2);
    tiny.histograms.assign(2 * kVfhBins, 0.f);
    tiny.histograms[0] = 100.f;              // row 0: bin 0
    tiny.histograms[kVfhBins + 1] = 100.f;   // row 1: bin 1
    tiny.buildScanIndex();
    QCOMPARE(tiny.scan_index.bins.size(), std::size_t(2));
    VfhHistogram q{};
    q[0] = 50.f;
    q[200] = 50.f;
    const auto nn = nearestDescriptors(tiny, q, 2);
    QCOMPARE(nn.size(), std::size_t(2));
    QCOMPARE(nn[0].view, 0);
    // (50 - 100)^2 / 150 + 50^2 / 50 = 66.67; row 1: 50 + 100 + 50.
    QVERIFY(std::fabs(nn[0].error - 66.6667f) < 1e-3f);
    QVERIFY(std::fabs(nn[1].error - 200.f) < 1e-3f);
    QVERIFY(std::fabs(nn[0].error - chiSquare(q.data(), tiny.histogram(0))) < 1e-3f);
  }

  void heldOutViewsRecognised() {
    int correct = 0, pose_close = 0;
    for (const auto& h : held_) {
      const Recognition r = recognizeDescriptor(model_, h.desc, RecognitionParams{});
      if (r.known && r.name == h.object) {
        ++correct;
        float d = std::fmod(std::fabs(r.phi_deg - h.view.phi_deg), 360.f);
        d = std::min(d, 360.f - d);
        if (d <= 2 * options().step_deg + 0.1f) ++pose_close;
      }
      QVERIFY(r.confidence >= 0.0 && r.confidence <= 1.0 + 1e-9);
    }
    const double acc = double(correct) / double(held_.size());
    qInfo("held-out top-1 %d / %zu = %.3f, pose within one training step %d", correct, held_.size(), acc, pose_close);
    QVERIFY2(acc >= 0.9, qPrintable(QString("held-out accuracy %1").arg(acc)));
  }

  void unknownObjectsRejected() {
    const auto o = options();
    auto views = synth::turntableViews(o);
    int rejected = 0, total = 0;
    for (const std::string obj : {"KEYBOARD", "MUG", "BOWL"})
      for (std::size_t i = 1; views[i].phi_deg < kSectorDeg; i += 2) {
        const Scan s = synth::renderTurntableView(obj, views[i], o);
        const ClusterDescriptor d = describeCluster(*s.cloud, trainingCluster(s), DescriptorParams{});
        if (!d.valid) continue;
        const Recognition r = recognizeDescriptor(model_, d, RecognitionParams{});
        rejected += !r.known;
        ++total;
      }
    qInfo("unknown objects rejected %d / %d", rejected, total);
    QVERIFY(total >= 10);
    QVERIFY2(rejected >= 0.9 * total, qPrintable(QString("rejected %1 of %2").arg(rejected).arg(total)));
  }

  void modelRoundTrip() {
    const std::string path = test::outputPath("recognition_roundtrip.vfh");
    model_.save(path);
    Stopwatch sw;
    const VfhModel m = VfhModel::load(path);
    const double ms = sw.ms();
    QVERIFY2(ms < 50.0, qPrintable(QString("load took %1 ms").arg(ms)));
    QCOMPARE(m.objects, model_.objects);
    QCOMPARE(m.histograms, model_.histograms);
    QCOMPARE(m.mu, model_.mu);
    QCOMPARE(m.sigma, model_.sigma);
    QCOMPARE(m.size(), model_.size());
    for (std::size_t i = 0; i < m.size(); ++i) {
      QCOMPARE(m.views[i].object, model_.views[i].object);
      QCOMPARE(m.views[i].phi_deg, model_.views[i].phi_deg);
      QCOMPARE(m.views[i].mu0, model_.views[i].mu0);
      QCOMPARE(m.views[i].sigma0, model_.views[i].sigma0);
      QVERIFY(m.views[i].extent.allFinite());
      QCOMPARE(m.views[i].extent, model_.views[i].extent);
    }
    QCOMPARE(m.descriptor.leaf, model_.descriptor.leaf);
    QVERIFY(m.scanIndexValid());
    const auto a = recognizeDescriptor(m, held_[1].desc, {}), b = recognizeDescriptor(model_, held_[1].desc, {});
    QCOMPARE(a.name, b.name);
    QCOMPARE(a.q, b.q);
  }

  void corruptModelFiles() {
    const std::string good = test::outputPath("recognition_good.vfh");
    model_.save(good);
    std::string bytes;
    {
      std::ifstream in(good, std::ios::binary);
      bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    auto write = [](const std::string& p, const std::string& b) {
      std::ofstream out(p, std::ios::binary | std::ios::trunc);
      out.write(b.data(), static_cast<std::streamsize>(b.size()));
    };
    auto expectFormat = [](const std::string& p, const char* field) {
      try {
        VfhModel::load(p);
        QFAIL("no error");
      } catch (const FormatError& e) {
        QCOMPARE(QString::fromStdString(e.source()), QString::fromStdString(p));
        QVERIFY2(e.field() == field || QString::fromStdString(e.field()).startsWith(field), e.what());
      }
    };
    const std::string truncated = test::outputPath("recognition_truncated.vfh");
    write(truncated, bytes.substr(0, bytes.size() / 2));
    expectFormat(truncated, "descriptors");
    std::string flipped = bytes;
    flipped[flipped.size() - 100] ^= 0x5a;
    const std::string corrupt = test::outputPath("recognition_corrupt.vfh");
    write(corrupt, flipped);
    expectFormat(corrupt, "checksum");
    std::string v99 = bytes;
    v99[8] = 99;
    const std::string version = test::outputPath("recognition_version.vfh");
    write(version, v99);
    expectFormat(version, "version");
    const std::string notmodel = test::outputPath("recognition_not_a_model.vfh");
    write(notmodel, "# .PCD v0.7\nhello");
    expectFormat(notmodel, "magic");
    QVERIFY_THROWS_EXCEPTION(IoError, VfhModel::load(test::outputPath("does_not_exist.vfh")));
  }

  /// Format version 1 (before extents) still loads, without the size check.
  void versionOneModelLoads() {
    const VfhModel& m = model_;
    nlohmann::json h;
    h["objects"] = m.objects;
    h["descriptors"] = m.size();
    h["bins"] = kVfhBins;
    h["descriptor"] = {{"leaf", m.descriptor.leaf}, {"normal_k", m.descriptor.normal_k}, {"normal_cell", m.descriptor.normal_cell},
                       {"min_points", m.descriptor.min_points}};
    h["background"] = {{"mu", m.mu}, {"sigma", m.sigma}};
    const std::string header = h.dump();
    std::string b("RASORVFH");
    auto put = [&b](const auto v) { b.append(reinterpret_cast<const char*>(&v), sizeof(v)); };
    put(std::uint32_t(1));
    put(std::uint32_t(header.size()));
    b += header;
    for (std::size_t i = 0; i < m.size(); ++i) {
      const ModelView& v = m.views[i];
      put(std::int32_t(v.object));
      put(v.phi_deg);
      put(v.theta_deg);
      put(v.mu0);
      put(v.sigma0);
      b.append(reinterpret_cast<const char*>(m.histogram(i)), sizeof(float) * kVfhBins);
    }
    put(fnv1a(b.data(), b.size()));  // the checksum documented in model.h
    const std::string path = test::outputPath("recognition_v1.vfh");
    {
      std::ofstream out(path, std::ios::binary | std::ios::trunc);
      out.write(b.data(), static_cast<std::streamsize>(b.size()));
    }
    const VfhModel v1 = VfhModel::load(path);
    QCOMPARE(v1.size(), m.size());
    QCOMPARE(v1.histograms, m.histograms);
    QVERIFY(!v1.views[0].extent.allFinite());
    // Without extents no candidate is size-checked: a scaled-up view is still recognised.
    ClusterDescriptor big = held_[1].desc;
    big.extent *= 2.f;
    const Recognition r = recognizeDescriptor(v1, big, RecognitionParams{});
    QVERIFY(std::isnan(r.size_difference));
    QCOMPARE(r.known, recognizeDescriptor(m, held_[1].desc, RecognitionParams{}).known);
  }

  /// The size check: the same shape at another size is no match; tolerance 0 switches it off.
  void sizeCheckRejectsScaledObjects() {
    int checked = 0, mismatches = 0;
    for (const auto& h : held_) {
      const Recognition same = recognizeDescriptor(model_, h.desc, RecognitionParams{});
      if (!same.known) continue;
      QVERIFY2(same.size_difference <= RecognitionParams{}.size_tolerance, qPrintable(QString::number(same.size_difference)));
      for (const float scale : {0.5f, 1.6f}) {
        ClusterDescriptor scaled = h.desc;
        scaled.extent *= scale;
        const Recognition r = recognizeDescriptor(model_, scaled, RecognitionParams{});
        QVERIFY2(!r.known, h.object.c_str());
        // Either every candidate failed the size check, or the ones of a similar size match badly
        // (by shape, Q < 1, or by colour: the held-out views' colours are compared since model 3).
        QVERIFY2(r.reason == "size mismatch" || r.reason == "Q < 1" || r.reason == "colour mismatch", r.reason.c_str());
        if (r.reason == "size mismatch") QCOMPARE(QString::fromStdString(r.best_name), QString::fromStdString(same.best_name));
        mismatches += r.reason == "size mismatch";
        RecognitionParams off;
        off.size_tolerance = 0.f;
        const Recognition r0 = recognizeDescriptor(model_, scaled, off);
        QVERIFY(r0.known);
        QCOMPARE(QString::fromStdString(r0.name), QString::fromStdString(same.name));
      }
      ++checked;
    }
    QVERIFY(checked >= 10);
    QVERIFY2(mismatches >= checked, qPrintable(QString("%1 size mismatches in %2 x 2 scaled views").arg(mismatches).arg(checked)));
  }

  /// Known answer: a rotated, shifted grid box of 30 x 20 x 10 cm has those principal extents.
  void principalExtentOfABox() {
    const Eigen::Matrix3f R = (Eigen::AngleAxisf(0.7f, Eigen::Vector3f::UnitZ()) * Eigen::AngleAxisf(0.3f, Eigen::Vector3f::UnitX())).toRotationMatrix();
    std::vector<Eigen::Vector3f> pts;
    for (int i = 0; i <= 30; ++i)
      for (int j = 0; j <= 20; ++j)
        for (int k = 0; k <= 10; ++k) pts.push_back(R * Eigen::Vector3f(0.01f * i, 0.01f * j, 0.01f * k) + Eigen::Vector3f(0.2f, -0.1f, 1.5f));
    const Eigen::Vector3f e = principalExtent(pts);
    QVERIFY2((e - Eigen::Vector3f(0.3f, 0.2f, 0.1f)).cwiseAbs().maxCoeff() < 1e-4f, qPrintable(QString("%1 %2 %3").arg(e[0]).arg(e[1]).arg(e[2])));
    QCOMPARE(principalExtent({}), Eigen::Vector3f(Eigen::Vector3f::Zero()));
  }

  /// The per-scan cache returns what recognition computes, and keys on the segment's points.
  void cacheReturnsTheSameRecognitions() {
    const auto o = options();
    const Scan s = synth::renderTurntableView("PFANNER", synth::turntableViews(o)[1], o);
    const auto cluster = trainingCluster(s);
    std::vector<std::uint32_t> labels(s.size(), 0), shrunk(s.size(), 0);
    for (int i : cluster) labels[i] = 7;
    for (std::size_t i = 0; i < cluster.size(); i += 2) shrunk[cluster[i]] = 3;
    RecognitionCache cache;
    const auto plain = recognizeLabels(*s.cloud, labels, model_);
    const auto first = recognizeLabels(*s.cloud, labels, model_, {}, nullptr, &cache);
    QCOMPARE(cache.size(), std::size_t(1));
    QCOMPARE(cache.hits(), std::size_t(0));
    auto relabelled = labels;
    for (auto& l : relabelled) l = l ? 9 : 0;
    const auto again = recognizeLabels(*s.cloud, relabelled, model_, {}, nullptr, &cache);
    QCOMPARE(cache.hits(), std::size_t(1));
    QCOMPARE(again.size(), std::size_t(1));
    QCOMPARE(again[0].label, 9u);
    for (const auto* r : {&first[0], &again[0]}) {
      QCOMPARE(r->name, plain[0].name);
      QCOMPARE(r->q, plain[0].q);
      QCOMPARE(r->voxels, plain[0].voxels);
    }
    // Another point set is another segment.
    recognizeLabels(*s.cloud, shrunk, model_, {}, nullptr, &cache);
    QCOMPARE(cache.size(), std::size_t(2));
    // So are other parameters.
    RecognitionParams p;
    p.k = 5;
    recognizeLabels(*s.cloud, labels, model_, p, nullptr, &cache);
    QCOMPARE(cache.size(), std::size_t(3));
  }

  void smallClusterIsUnknown() {
    Cloud c;
    for (int i = 0; i < 5; ++i) c.push_back(PointT());
    const auto d = describeCluster(c, {0, 1, 2, 3, 4}, DescriptorParams{});
    QVERIFY(!d.valid);
    const auto r = recognizeDescriptor(model_, d, {});
    QVERIFY(!r.known);
    QCOMPARE(QString::fromStdString(r.reason), QString("too small"));
    QVERIFY_THROWS_EXCEPTION(ParameterError, trainModel({}, TrainOptions{}));
  }
};

QTEST_APPLESS_MAIN(TestRecognition)
#include "tst_recognition.moc"
