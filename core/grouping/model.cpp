// Grouping model files and training.
//
// File layout (little-endian):
//   8 bytes  magic "RASORGRP"
//   u32      format version (kModelVersion)
//   u32      feature version (kFeatureVersion)
//   u32      feature count F, then F strings (u32 length + bytes): the feature names
//   string   backend name
//   string   description (what it was trained on)
//   F f64    feature means, F f64 feature scales
//   u64      classifier byte count, then the classifier's own bytes
//   u64      FNV-1a of every byte before it
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>

#include "core/common/atomic_file.h"
#include "core/common/build_info.h"
#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/grouping/grouping.h"

namespace rasor::grouping {
namespace {

void putU32(std::string& s, std::uint32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); }
void putU64(std::string& s, std::uint64_t v) { s.append(reinterpret_cast<const char*>(&v), 8); }
void putF64(std::string& s, double v) { s.append(reinterpret_cast<const char*>(&v), 8); }
void putStr(std::string& s, const std::string& v) {
  putU32(s, static_cast<std::uint32_t>(v.size()));
  s += v;
}

/// Bounds-checked reader: every short read is one FormatError naming the file and the field.
struct Reader {
  const std::string& b;
  const std::string& source;
  std::size_t pos = 0;
  void need(std::size_t n, const char* field) const {
    if (b.size() - pos < n || pos > b.size()) throw FormatError(source, field, "grouping model file is truncated");
  }
  std::uint32_t u32(const char* field) {
    need(4, field);
    std::uint32_t v;
    std::memcpy(&v, b.data() + pos, 4);
    pos += 4;
    return v;
  }
  std::uint64_t u64(const char* field) {
    need(8, field);
    std::uint64_t v;
    std::memcpy(&v, b.data() + pos, 8);
    pos += 8;
    return v;
  }
  double f64(const char* field) {
    need(8, field);
    double v;
    std::memcpy(&v, b.data() + pos, 8);
    pos += 8;
    return v;
  }
  std::string str(const char* field, std::size_t max = 1u << 20) {
    const std::uint32_t n = u32(field);
    if (n > max) throw FormatError(source, field, "grouping model file is damaged (implausible length)");
    need(n, field);
    std::string v = b.substr(pos, n);
    pos += n;
    return v;
  }
};

}  // namespace

std::vector<double> Model::probabilities(const FeatureMatrix& raw) const {
  if (!classifier_) throw AlgorithmError("", "grouping", "no grouping model loaded");
  FeatureMatrix x = raw;
  const int F = x.cols;
  for (int r = 0; r < x.rows; ++r)
    for (int c = 0; c < F && c < static_cast<int>(mean_.size()); ++c) {
      float& v = x.data[static_cast<std::size_t>(r) * F + c];
      v = static_cast<float>((double(v) - mean_[c]) * scale_[c]);
    }
  return classifier_->probabilities(x);
}

std::string Model::serialize() const {
  if (!classifier_) throw AlgorithmError("", "grouping", "no grouping model to save");
  std::string s(kModelMagic, 8);
  putU32(s, kModelVersion);
  putU32(s, kFeatureVersion);
  const auto& names = featureNames();
  putU32(s, static_cast<std::uint32_t>(names.size()));
  for (const auto& n : names) putStr(s, n);
  putStr(s, backend_);
  putStr(s, description_);
  for (double v : mean_) putF64(s, v);
  for (double v : scale_) putF64(s, v);
  const std::string c = classifier_->serialize();
  putU64(s, c.size());
  s += c;
  putU64(s, fnv1a(s.data(), s.size()));
  return s;
}

Model Model::deserialize(const std::string& bytes, const std::string& source) {
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kModelMagic, 8) != 0)
    throw FormatError(source, "magic", "not a RASOR grouping model file");
  if (bytes.size() < 8 + 8 + 8) throw FormatError(source, "header", "grouping model file is truncated");
  // Checksum first: a flipped bit anywhere is reported as damage, not as whatever field it hit.
  std::uint64_t stored;
  std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
  Reader r{bytes, source, 8};
  const std::uint32_t version = r.u32("version");
  if (version != kModelVersion)
    throw FormatError(source, "version",
                      "grouping model format version " + std::to_string(version) + ", this build reads version " +
                          std::to_string(kModelVersion) + " (retrain with rasor-cli train-grouping)");
  if (fnv1a(bytes.data(), bytes.size() - 8) != stored)
    throw FormatError(source, "checksum", "grouping model file is damaged or truncated (FNV-1a checksum mismatch)");
  const std::uint32_t fversion = r.u32("feature_version");
  if (fversion != kFeatureVersion)
    throw FormatError(source, "feature_version",
                      "grouping model uses feature version " + std::to_string(fversion) + ", this build computes version " +
                          std::to_string(kFeatureVersion) + " (retrain with rasor-cli train-grouping)");
  const std::uint32_t F = r.u32("features");
  const auto& names = featureNames();
  if (F != names.size()) throw FormatError(source, "features", "grouping model has " + std::to_string(F) + " features, expected " + std::to_string(names.size()));
  for (std::uint32_t k = 0; k < F; ++k)
    if (r.str("features") != names[k]) throw FormatError(source, "features", "grouping model feature " + std::to_string(k) + " is not " + names[k]);
  Model m;
  m.backend_ = r.str("backend", 64);
  m.description_ = r.str("description");
  m.mean_.resize(F);
  m.scale_.resize(F);
  for (auto& v : m.mean_) v = r.f64("mean");
  for (auto& v : m.scale_) v = r.f64("scale");
  const std::uint64_t n = r.u64("classifier");
  if (n != bytes.size() - 8 - r.pos) throw FormatError(source, "classifier", "grouping model file is truncated");
  std::unique_ptr<PairClassifier> c;
  try {
    c = makeClassifier(m.backend_);
  } catch (const AlgorithmError&) {
    throw FormatError(source, "backend", "unknown grouping classifier backend '" + m.backend_ + "'");
  }
  c->deserialize(bytes.substr(r.pos, n), source);
  m.classifier_ = std::move(c);
  return m;
}

Model loadModel(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "", "cannot read grouping model file");
  std::stringstream ss;
  ss << in.rdbuf();
  return Model::deserialize(ss.str(), path);
}

void save(const Model& model, const std::string& path) { writeFileAtomic(path, model.serialize()); }

std::string defaultModelPath() { return resourceRoot() + "/resources/models/grouping-default.rgm"; }

const Model& defaultModel() {
  static std::mutex mutex;
  // Never destroyed: at exit XGBoost's own statics may already be gone, and freeing a booster
  // then crashes. The process ends anyway.
  static Model* model = nullptr;
  std::lock_guard<std::mutex> lock(mutex);
  if (!model) model = new Model(loadModel(defaultModelPath()));
  return *model;
}

namespace {

/// Labelled pair rows gathered scan by scan (so training from files holds one scan at a time).
struct PairSet {
  FeatureMatrix x;
  std::vector<int> y;
  int scans = 0;
};

void collectPairs(const Scan& scan, const PatchParams& pp, double min_purity, PairSet& set) {
  if (!scan.hasGroundTruth()) return;
  const int F = static_cast<int>(featureNames().size());
  set.x.cols = F;
  ++set.scans;
  const PatchGraph g = buildPatchGraph(scan, pp);
  std::vector<std::uint32_t> obj;
  std::vector<float> purity;
  patchGroundTruth(scan, g, obj, purity);
  for (std::size_t k = 0; k < g.pairs.size(); ++k) {
    const int a = g.pairs[k].a, b = g.pairs[k].b;
    if (purity[a] < min_purity || purity[b] < min_purity) continue;
    if (obj[a] == 0 && obj[b] == 0) continue;  // both background: no object decision to learn
    set.x.data.insert(set.x.data.end(), g.features.row(static_cast<int>(k)), g.features.row(static_cast<int>(k)) + F);
    set.y.push_back(obj[a] == obj[b] ? 1 : 0);
    ++set.x.rows;
  }
}

ParameterSet trainingParams(const TrainOptions& options) {
  return options.params.values().empty() ? ParameterSet("grouping", groupingSchema()) : options.params;
}

}  // namespace


Model train(const std::vector<Scan>& scans, const TrainOptions& options, ProgressSink* progress) {
  const PatchParams pp = patchParams(trainingParams(options));
  PairSet set;
  for (std::size_t s = 0; s < scans.size(); ++s) {
    checkCancel(progress);
    if (progress) progress->report(double(s) / double(scans.size() + 1), "relations of scan " + std::to_string(s + 1));
    collectPairs(scans[s], pp, options.min_purity, set);
  }
  return fitModel({&set.x, &set.y, set.scans}, options, progress);
}

Model trainFiles(const std::vector<std::string>& paths, const TrainOptions& options, ProgressSink* progress) {
  const PatchParams pp = patchParams(trainingParams(options));
  PairSet set;
  for (std::size_t s = 0; s < paths.size(); ++s) {
    checkCancel(progress);
    if (progress) progress->report(double(s) / double(paths.size() + 1), "relations of " + paths[s]);
    collectPairs(loadScan(paths[s]), pp, options.min_purity, set);
  }
  return fitModel({&set.x, &set.y, set.scans}, options, progress);
}

Model fitModel(const PairSetRef& ref, const TrainOptions& options, ProgressSink* progress) {
  const FeatureMatrix& x = *ref.x;
  const std::vector<int>& y = *ref.y;
  const int used = ref.scans;
  const int F = static_cast<int>(featureNames().size());
  if (used == 0) throw AlgorithmError("", "train-grouping", "none of the scans has ground truth");
  Model m;
  m.backend_ = options.backend;
  m.mean_.assign(F, 0);
  m.scale_.assign(F, 1);
  for (int c = 0; c < F; ++c) {
    double s = 0, s2 = 0;
    for (int r = 0; r < x.rows; ++r) s += x.data[std::size_t(r) * F + c];
    const double mean = x.rows ? s / x.rows : 0;
    for (int r = 0; r < x.rows; ++r) {
      const double d = x.data[std::size_t(r) * F + c] - mean;
      s2 += d * d;
    }
    const double sd = x.rows > 1 ? std::sqrt(s2 / (x.rows - 1)) : 0;
    m.mean_[c] = mean;
    m.scale_[c] = sd > 1e-9 ? 1 / sd : 1;
  }
  FeatureMatrix z = x;
  z.cols = F;
  for (int r = 0; r < z.rows; ++r)
    for (int c = 0; c < F; ++c) {
      float& v = z.data[std::size_t(r) * F + c];
      v = static_cast<float>((double(v) - m.mean_[c]) * m.scale_[c]);
    }
  if (progress) progress->report(0.99, "training " + options.backend);
  // Pairs of one object outnumber pairs of two objects about 13 : 1 on mOSD (most patches touch
  // only patches of their own object). Rows of the rarer kind are repeated round-robin until both
  // kinds weigh the same, so P(same) = 0.5 is the balanced decision and the stopping probability
  // means the same whatever the data's mix.
  std::vector<int> yb = y;
  {
    std::vector<int> pos, neg;
    for (int r = 0; r < z.rows; ++r) (y[r] ? pos : neg).push_back(r);
    const std::vector<int>& rare = pos.size() < neg.size() ? pos : neg;
    const std::size_t deficit = std::max(pos.size(), neg.size()) - rare.size();
    z.data.reserve(z.data.size() + deficit * F);  // the copies below read from z.data itself
    if (!rare.empty())
      for (std::size_t k = 0; k < deficit; ++k) {
        const int r = rare[k % rare.size()];
        z.data.insert(z.data.end(), z.data.begin() + std::size_t(r) * F, z.data.begin() + std::size_t(r + 1) * F);
        yb.push_back(y[r]);
        ++z.rows;
      }
  }
  auto c = makeClassifier(options.backend);
  c->train(z, yb, options.seed);
  const long positives = std::count(y.begin(), y.end(), 1);
  m.description_ = std::to_string(used) + " scans, " + std::to_string(x.rows) + " pairs (" + std::to_string(positives) +
                   " same object), backend " + options.backend + ", seed " + std::to_string(options.seed);
  // The model in memory is the one the file holds: restore the classifier from its own bytes.
  auto restored = makeClassifier(options.backend);
  restored->deserialize(c->serialize(), "trained " + options.backend + " classifier");
  m.classifier_ = std::move(restored);
  return m;
}

}  // namespace rasor::grouping
