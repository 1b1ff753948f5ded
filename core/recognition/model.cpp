#include "core/recognition/model.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/common/atomic_file.h"
#include "core/common/json.h"
#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/preprocess/preprocess.h"
#include "core/segmentation/segmenter.h"

namespace rasor {

namespace fs = std::filesystem;

int VfhModel::countOf(int object) const {
  int n = 0;
  for (const auto& v : views) n += v.object == object;
  return n;
}

// --- model file -----------------------------------------------------------------------------

namespace {

constexpr char kMagic[8] = {'R', 'A', 'S', 'O', 'R', 'V', 'F', 'H'};
constexpr std::size_t kRecordBytesV1 = 4 + 4 * 4 + 4 * kVfhBins;
constexpr std::size_t kRecordBytesV2 = kRecordBytesV1 + 3 * 4;
constexpr std::size_t kRecordBytesV3 = kRecordBytesV2 + 2 * 4 + 4 * kColourBins;

std::size_t recordBytes(std::uint32_t version) { return version >= 3 ? kRecordBytesV3 : version == 2 ? kRecordBytesV2 : kRecordBytesV1; }

template <typename T>
void put(std::string& buf, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  buf.append(b, sizeof(T));
}

template <typename T>
T get(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

bool littleEndian() {
  const std::uint32_t one = 1;
  char c;
  std::memcpy(&c, &one, 1);
  return c == 1;
}

}  // namespace

void VfhModel::save(const std::string& path) const {
  if (!littleEndian()) throw IoError(path, "", "model files are little-endian; this host is not");
  const std::uint32_t version = has_colour ? kModelFormatVersion : 2;
  nlohmann::json h;
  h["objects"] = objects;
  h["descriptors"] = views.size();
  h["bins"] = kVfhBins;
  h["descriptor"] = {{"leaf", descriptor.leaf},
                     {"normal_k", descriptor.normal_k},
                     {"normal_cell", descriptor.normal_cell},
                     {"min_points", descriptor.min_points},
                     {"size_component", descriptor.size_component}};
  h["background"] = {{"mu", mu}, {"sigma", sigma}};
  if (has_colour) h["colour"] = {{"bins", kColourBins}, {"mu", colour_mu}, {"sigma", colour_sigma}};
  h["training"] = training;
  const std::string header = h.dump();
  std::string buf;
  buf.reserve(16 + header.size() + views.size() * recordBytes(version) + 8);
  buf.append(kMagic, 8);
  put<std::uint32_t>(buf, version);
  put<std::uint32_t>(buf, static_cast<std::uint32_t>(header.size()));
  buf += header;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const ModelView& v = views[i];
    put<std::int32_t>(buf, v.object);
    put<float>(buf, v.phi_deg);
    put<float>(buf, v.theta_deg);
    put<float>(buf, v.mu0);
    put<float>(buf, v.sigma0);
    for (int a = 0; a < 3; ++a) put<float>(buf, v.extent[a]);
    if (has_colour) {
      put<float>(buf, v.colour_mu0);
      put<float>(buf, v.colour_sigma0);
      buf.append(reinterpret_cast<const char*>(colour(i)), sizeof(float) * kColourBins);
    }
    buf.append(reinterpret_cast<const char*>(histogram(i)), sizeof(float) * kVfhBins);
  }
  put<std::uint64_t>(buf, fnv1a(buf.data(), buf.size()));
  writeFileAtomic(path, buf);
}

namespace {

/// Range checks of a model file's numbers: each failure is one FormatError naming the file and
/// the field. Bounds are far outside anything training produces but exclude what cannot work
/// (NaN, Inf, non-positive sizes, values whose squares overflow).
struct ModelChecker {
  const std::string& path;
  void finite(float v, const std::string& field, float lo, float hi, bool lo_open = false) const {
    if (!std::isfinite(v) || v > hi || (lo_open ? !(v > lo) : !(v >= lo)))
      throw FormatError(path, field, "is " + number(v) + ", must be a number in " + (lo_open ? "(" : "[") + number(lo) + ", " + number(hi) + "]");
  }
  void integer(long long v, const std::string& field, long long lo, long long hi) const {
    if (v < lo || v > hi) throw FormatError(path, field, "is " + std::to_string(v) + ", must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  static std::string number(float v) {
    std::ostringstream o;
    o << v;
    return o.str();
  }
};

/// Largest chi-square error the file may claim (VFH components sum to 100 each, so real
/// distances stay below 1,000; colour distances below 2).
constexpr float kMaxError = 1e5f;
constexpr float kMaxColourError = 10.f;
/// Smallest sigma a file may claim: training floors sigmas far above it, and a denormal sigma
/// would turn the quotients into overflowing ratios.
constexpr float kMinSigma = 1e-6f;

}  // namespace

VfhModel VfhModel::load(const std::string& path) {
  if (!littleEndian()) throw IoError(path, "", "model files are little-endian; this host is not");
  std::error_code fec;
  if (fs::exists(path, fec) && !fs::is_regular_file(path, fec)) throw IoError(path, "", "is not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "", "cannot open model file");
  std::string buf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (buf.size() < 16 || std::memcmp(buf.data(), kMagic, 8) != 0)
    throw FormatError(path, "magic", "is not a RASOR VFH model file");
  const auto version = get<std::uint32_t>(buf.data() + 8);
  if (version < kModelFormatOldestVersion || version > kModelFormatVersion)
    throw FormatError(path, "version", "model format version " + std::to_string(version) + " is not supported (this build reads versions " +
                                           std::to_string(kModelFormatOldestVersion) + " to " + std::to_string(kModelFormatVersion) + ")");
  const std::size_t record_bytes = recordBytes(version);
  const auto hlen = get<std::uint32_t>(buf.data() + 12);
  if (buf.size() < 16 + std::size_t(hlen) + 8) throw FormatError(path, "header", "file is truncated");
  nlohmann::json h;
  try {
    h = parseJson(buf.substr(16, hlen), path);
  } catch (const FormatError& e) {
    throw FormatError(path, "header", "is " + e.problem());  // "is invalid JSON: <the parser's position>"
  }
  const ModelChecker check{path};
  VfhModel m;
  std::size_t n = 0;
  try {
    if (!h.is_object()) throw FormatError(path, "header", "must be a JSON object");
    if (!h.at("bins").is_number_integer() || h.at("bins").get<long long>() != kVfhBins)
      throw FormatError(path, "bins", "must be " + std::to_string(kVfhBins));
    m.objects = h.at("objects").get<std::vector<std::string>>();
    if (!h.at("descriptors").is_number_unsigned()) throw FormatError(path, "descriptors", "must be a non-negative integer");
    n = h.at("descriptors").get<std::size_t>();
    const auto& d = h.at("descriptor");
    auto num = [&](const nlohmann::json& j, const char* key, const std::string& field) {
      const auto& v = j.at(key);
      if (!v.is_number()) throw FormatError(path, field, "must be a number");
      return v.get<double>();
    };
    auto integer = [&](const nlohmann::json& j, const char* key, const std::string& field) {
      const auto& v = j.at(key);
      if (!v.is_number_integer()) throw FormatError(path, field, "must be an integer");
      return v.get<long long>();
    };
    // Doubles first: a 1e300 must be reported as out of range, not silently become Inf as float.
    const double leaf = num(d, "leaf", "descriptor.leaf"), cell = num(d, "normal_cell", "descriptor.normal_cell");
    check.finite(float(std::min(leaf, 1e30)), "descriptor.leaf", 0.001f, 1.f);
    check.finite(float(std::min(cell, 1e30)), "descriptor.normal_cell", 0.f, 1.f, true);
    m.descriptor.leaf = float(leaf);
    m.descriptor.normal_cell = float(cell);
    const long long k = integer(d, "normal_k", "descriptor.normal_k"), mp = integer(d, "min_points", "descriptor.min_points");
    check.integer(k, "descriptor.normal_k", 3, 1000);
    check.integer(mp, "descriptor.min_points", 1, 1000000);
    m.descriptor.normal_k = int(k);
    m.descriptor.min_points = int(mp);
    if (d.contains("size_component") && !d["size_component"].is_boolean())
      throw FormatError(path, "descriptor.size_component", "must be true or false");
    m.descriptor.size_component = d.value("size_component", false);
    const double mu = num(h.at("background"), "mu", "background.mu"), sigma = num(h.at("background"), "sigma", "background.sigma");
    check.finite(float(std::min(mu, 1e30)), "background.mu", 0.f, kMaxError);
    check.finite(float(std::min(sigma, 1e30)), "background.sigma", kMinSigma, kMaxError);
    m.mu = float(mu);
    m.sigma = float(sigma);
    if (version >= 3) {
      const auto& c = h.at("colour");
      if (integer(c, "bins", "colour.bins") != kColourBins) throw FormatError(path, "colour.bins", "must be " + std::to_string(kColourBins));
      const double cmu = num(c, "mu", "colour.mu"), csigma = num(c, "sigma", "colour.sigma");
      check.finite(float(std::min(cmu, 1e30)), "colour.mu", 0.f, kMaxColourError);
      check.finite(float(std::min(csigma, 1e30)), "colour.sigma", kMinSigma, kMaxColourError);
      m.colour_mu = float(cmu);
      m.colour_sigma = float(csigma);
      m.has_colour = true;
    }
    if (h.contains("training")) m.training = h["training"];
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(path, "header", std::string("missing or wrong field: ") + e.what());
  }
  for (std::size_t o = 0; o < m.objects.size(); ++o)
    if (m.objects[o].empty() || m.objects[o].size() > 200 ||
        std::any_of(m.objects[o].begin(), m.objects[o].end(), [](char c) { return static_cast<unsigned char>(c) < 0x20; }))
      throw FormatError(path, "objects[" + std::to_string(o) + "]", "object names must be 1-200 printable characters");
  if (n > (buf.size() - 16 - hlen) / record_bytes)
    throw FormatError(path, "descriptors", "file is truncated (header promises " + std::to_string(n) + " descriptors)");
  const std::size_t expected = 16 + std::size_t(hlen) + n * record_bytes + 8;
  if (buf.size() < expected)
    throw FormatError(path, "descriptors", "file is truncated (" + std::to_string(buf.size()) + " of " + std::to_string(expected) + " bytes)");
  if (buf.size() > expected) throw FormatError(path, "descriptors", "file has " + std::to_string(buf.size() - expected) + " trailing bytes");
  const auto stored = get<std::uint64_t>(buf.data() + expected - 8);
  if (stored != fnv1a(buf.data(), expected - 8)) throw FormatError(path, "checksum", "does not match: the file is corrupt");
  m.views.resize(n);
  m.histograms.resize(n * kVfhBins);
  if (m.has_colour) m.colours.resize(n * kColourBins);
  const char* p = buf.data() + 16 + hlen;
  for (std::size_t i = 0; i < n; ++i, p += record_bytes) {
    const std::string field = "descriptor " + std::to_string(i);
    ModelView& v = m.views[i];
    v.object = get<std::int32_t>(p);
    v.phi_deg = get<float>(p + 4);
    v.theta_deg = get<float>(p + 8);
    v.mu0 = get<float>(p + 12);
    v.sigma0 = get<float>(p + 16);
    std::size_t at = 20;
    if (v.object < 0 || static_cast<std::size_t>(v.object) >= m.objects.size())
      throw FormatError(path, field, "names object " + std::to_string(v.object) + " which is not listed");
    // Angles are NaN for views without known angles (recorded scans), otherwise in range.
    if (!std::isnan(v.phi_deg)) check.finite(v.phi_deg, field + " phi_deg", -360.f, 720.f);
    if (!std::isnan(v.theta_deg)) check.finite(v.theta_deg, field + " theta_deg", -90.f, 90.f);
    check.finite(v.mu0, field + " mu0", 0.f, kMaxError);
    check.finite(v.sigma0, field + " sigma0", kMinSigma, kMaxError);
    if (version >= 2) {
      for (int a = 0; a < 3; ++a) v.extent[a] = get<float>(p + at + 4 * a);
      at += 12;
      const bool none = v.extent.array().isNaN().all();
      if (!none && !(v.extent.allFinite() && v.extent.minCoeff() >= 0.f && v.extent.maxCoeff() <= 100.f))
        throw FormatError(path, field + " extent", "must be three numbers in [0, 100] m (or all NaN)");
    }
    if (m.has_colour) {
      v.colour_mu0 = get<float>(p + at);
      v.colour_sigma0 = get<float>(p + at + 4);
      check.finite(v.colour_mu0, field + " colour_mu0", 0.f, kMaxColourError);
      check.finite(v.colour_sigma0, field + " colour_sigma0", kMinSigma, kMaxColourError);
      float* c = m.colours.data() + i * kColourBins;
      std::memcpy(c, p + at + 8, sizeof(float) * kColourBins);
      at += 8 + sizeof(float) * kColourBins;
      double sum = 0;
      for (int b = 0; b < kColourBins; ++b) {
        check.finite(c[b], field + " colour[" + std::to_string(b) + "]", 0.f, 1.f);
        sum += c[b];
      }
      if (sum > 1.001) throw FormatError(path, field + " colour", "histogram sums to " + ModelChecker::number(float(sum)) + ", more than 1");
    }
    float* hist = m.histograms.data() + i * kVfhBins;
    std::memcpy(hist, p + at, sizeof(float) * kVfhBins);
    for (int b = 0; b < kVfhBins; ++b)
      if (!std::isfinite(hist[b]) || hist[b] < 0.f || hist[b] > 1000.f)
        check.finite(hist[b], field + " histogram[" + std::to_string(b) + "]", 0.f, 1000.f);
  }
  m.buildScanIndex();
  return m;
}

void VfhModel::buildScanIndex() {
  scan_index = VfhScanIndex{};
  const std::size_t n = size();
  if (histograms.size() != n * kVfhBins) return;
  // Typical contribution of each bin to the distance between two unrelated descriptors: pairs
  // half and a third of the model apart (the views are stored object by object). Deterministic
  // and linear in the model size.
  std::vector<double> weight(kVfhBins, 0.0);
  std::vector<char> live(kVfhBins, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const float* a = histogram(i);
    for (int b = 0; b < kVfhBins; ++b) live[b] |= a[b] != 0.f;
    for (const std::size_t step : {n / 2, n / 3}) {
      if (step == 0) continue;
      const float* c = histogram((i + step) % n);
      for (int b = 0; b < kVfhBins; ++b) {
        const double t = double(a[b]) + c[b], d = double(a[b]) - c[b];
        if (t > 0) weight[b] += d * d / t;
      }
    }
  }
  for (int b = 0; b < kVfhBins; ++b)
    if (live[b]) scan_index.bins.push_back(b);
  std::stable_sort(scan_index.bins.begin(), scan_index.bins.end(), [&](int x, int y) { return weight[x] > weight[y]; });
  const std::size_t w = scan_index.bins.size();
  scan_index.stride = static_cast<int>((w + 15) / 16 * 16);
  const std::size_t stride = static_cast<std::size_t>(scan_index.stride);
  scan_index.values.assign(n * stride, 0.f);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < w; ++j) scan_index.values[i * stride + j] = histogram(i)[scan_index.bins[j]];
  scan_index.rows = n;
  scan_index.source = histograms.data();
}

// --- training -------------------------------------------------------------------------------

std::vector<int> trainingCluster(const Scan& scan, std::uint32_t* gt_object) {
  if (gt_object) *gt_object = 0;
  if (scan.hasGroundTruth()) {
    const auto ids = scan.groundTruthObjects();
    std::map<std::uint32_t, std::size_t> count;
    for (std::size_t i = 0; i < ids.size(); ++i)
      if (ids[i] && isFinite(scan.cloud->points[i])) ++count[ids[i]];
    std::uint32_t best = 0;
    std::size_t best_n = 0;
    for (const auto& [id, c] : count)
      if (c > best_n) best = id, best_n = c;
    std::vector<int> out;
    if (!best) return out;
    for (std::size_t i = 0; i < ids.size(); ++i)
      if (ids[i] == best && isFinite(scan.cloud->points[i])) out.push_back(static_cast<int>(i));
    if (gt_object) *gt_object = best;
    return out;
  }
  const Segmenter& seg = SegmenterRegistry::instance().get("euclidean");
  const Segmentation s = seg.segment(scan, seg.defaults());
  const Segment* best = nullptr;
  for (const auto& sg : s.segments)
    if (sg.isObject() && (!best || sg.indices.size() > best->indices.size())) best = &sg;
  return best ? best->indices : std::vector<int>{};
}

TrainingView makeTrainingView(const Scan& scan, const std::string& object, float phi_deg, float theta_deg, const DescriptorParams& params) {
  const std::string src = scan.source.empty() ? object : scan.source;
  const auto cluster = trainingCluster(scan);
  if (cluster.empty()) throw FormatError(src, "object", "no object cluster found in the training view");
  const ClusterDescriptor d = describeCluster(*scan.cloud, cluster, params);
  if (!d.valid)
    throw FormatError(src, "object", "object cluster is too small for a descriptor (" + std::to_string(cluster.size()) + " points)");
  return TrainingView::of(object, phi_deg, theta_deg, d, src);
}

std::vector<TrainingView> trainingViewsOf(const VfhModel& model, const std::string& source) {
  if (!model.has_colour) throw ParameterError(source, "version", "a model without colour (format 1 or 2) cannot be extended; retrain it");
  std::vector<TrainingView> out(model.size());
  for (std::size_t i = 0; i < model.size(); ++i) {
    TrainingView& t = out[i];
    const ModelView& v = model.views[i];
    t.object = model.objects[v.object];
    t.phi_deg = v.phi_deg;
    t.theta_deg = v.theta_deg;
    t.extent = v.extent;
    std::copy(model.histogram(i), model.histogram(i) + kVfhBins, t.hist.begin());
    std::copy(model.colour(i), model.colour(i) + kColourBins, t.colour.begin());
    t.source = source;
  }
  return out;
}

TrainingView makeSegmentView(const Scan& scan, const std::vector<int>& indices, const std::string& object, const DescriptorParams& params) {
  const std::string src = scan.source.empty() ? object : scan.source;
  const ClusterDescriptor d = describeCluster(*scan.cloud, indices, params);
  if (!d.valid) throw FormatError(src, "indices", "the segment is too small for a descriptor (" + std::to_string(indices.size()) + " points)");
  return TrainingView::of(object, NAN, NAN, d, src);
}

std::vector<int> loadIndexFile(const std::string& path, std::size_t points) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw IoError(path, "", "index file does not exist or is not a regular file");
  std::ifstream in(path);
  if (!in) throw IoError(path, "", "cannot open index file");
  std::vector<int> out;
  std::string tok;
  while (in >> tok) {
    std::size_t used = 0;
    long long v = -1;
    try {
      v = std::stoll(tok, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != tok.size() || v < 0 || static_cast<unsigned long long>(v) >= points)
      throw FormatError(path, "index " + std::to_string(out.size()),
                        "'" + tok.substr(0, 40) + "' is not a point index in [0, " + std::to_string(points) + ")");
    out.push_back(static_cast<int>(v));
  }
  if (out.empty()) throw FormatError(path, "indices", "holds no index");
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<TrainingView> loadTrainingFolder(const std::string& folder, const DescriptorParams& params, const std::string& object,
                                             ProgressSink* progress) {
  if (!fs::is_directory(folder)) throw IoError(folder, "", "training folder does not exist");
  struct Item {
    std::string file;
    float phi = NAN, theta = NAN;
  };
  std::vector<Item> items;
  std::string name = object;
  const fs::path index = fs::path(folder) / "views.json";
  if (fs::exists(index)) {
    nlohmann::json j;
    try {
      j = readJsonFile(index.string());
      if (name.empty()) name = fs::path(j.at("object").get<std::string>()).stem().string();
      for (const auto& v : j.at("views"))
        items.push_back({(fs::path(folder) / v.at("file").get<std::string>()).string(), v.at("phi_deg").get<float>(),
                         v.at("theta_deg").get<float>()});
    } catch (const nlohmann::json::exception& e) {
      throw FormatError(index.string(), "views", e.what());
    }
  } else {
    for (const auto& e : fs::directory_iterator(folder)) {
      const auto ext = e.path().extension().string();
      if (ext == ".pcd" || ext == ".ply") items.push_back({e.path().string()});
    }
    std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.file < b.file; });
  }
  if (items.empty()) throw IoError(folder, "", "no training views (.pcd / .ply) in the folder");
  std::vector<TrainingView> out;
  out.reserve(items.size());
  for (std::size_t i = 0; i < items.size(); ++i) {
    checkCancel(progress);
    const Scan s = loadScan(items[i].file);
    std::string n = name;
    if (n.empty()) {
      std::uint32_t id = 0;
      trainingCluster(s, &id);
      const auto it = s.object_names.find(id);
      n = it != s.object_names.end() ? it->second : fs::path(folder).filename().string();
    }
    out.push_back(makeTrainingView(s, n, items[i].phi, items[i].theta, params));
    if (progress) progress->report(double(i + 1) / double(items.size()), "descriptors " + fs::path(folder).filename().string());
  }
  return out;
}

namespace {

/// Smallest positive difference between distinct values (circular with `period` if > 0); 0 if none.
float smallestStep(std::vector<float> values, float period) {
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end(), [](float a, float b) { return std::fabs(a - b) < 1e-3f; }), values.end());
  if (values.size() < 2) return 0.f;
  float step = INFINITY;
  for (std::size_t i = 1; i < values.size(); ++i) step = std::min(step, values[i] - values[i - 1]);
  if (period > 0.f) step = std::min(step, values.front() + period - values.back());
  return step;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

float circularDiff(float a, float b) {
  float d = std::fmod(std::fabs(a - b), 360.f);
  return std::min(d, 360.f - d);
}

}  // namespace

VfhModel trainModel(const std::vector<TrainingView>& input, const TrainOptions& options, ProgressSink* progress) {
  if (input.empty()) throw ParameterError("training", "views", "no training views");
  VfhModel m;
  m.descriptor = options.descriptor;
  std::map<std::string, int> ids;
  for (const auto& v : input)
    if (!ids.count(v.object)) {
      ids[v.object] = static_cast<int>(m.objects.size());
      m.objects.push_back(v.object);
    }
  m.views.resize(input.size());
  m.histograms.resize(input.size() * kVfhBins);
  m.colours.resize(input.size() * kColourBins);
  m.has_colour = true;
  std::vector<std::vector<int>> members(m.objects.size());
  for (std::size_t i = 0; i < input.size(); ++i) {
    ModelView& mv = m.views[i];
    mv.object = ids[input[i].object];
    mv.phi_deg = input[i].phi_deg;
    mv.theta_deg = input[i].theta_deg;
    mv.extent = input[i].extent;
    std::copy(input[i].hist.begin(), input[i].hist.end(), m.histograms.begin() + i * kVfhBins);
    std::copy(input[i].colour.begin(), input[i].colour.end(), m.colours.begin() + i * kColourBins);
    members[mv.object].push_back(static_cast<int>(i));
  }

  std::vector<double> pooled;
  nlohmann::json ranges = nlohmann::json::object();
  std::vector<int> single;  // objects recorded in one view only
  for (std::size_t o = 0; o < m.objects.size(); ++o) {
    checkCancel(progress);
    const auto& mem = members[o];
    if (mem.size() < 2) {
      single.push_back(int(o));
      continue;
    }
    std::vector<float> phis, thetas;
    for (int i : mem)
      if (std::isfinite(m.views[i].phi_deg) && std::isfinite(m.views[i].theta_deg)) {
        phis.push_back(m.views[i].phi_deg);
        thetas.push_back(m.views[i].theta_deg);
      }
    const float phi_range = (options.phi_range_deg > 0.f ? options.phi_range_deg : smallestStep(phis, 360.f)) + 1e-3f;
    const float theta_range = (options.theta_range_deg > 0.f ? options.theta_range_deg : smallestStep(thetas, 0.f)) + 1e-3f;
    ranges[m.objects[o]] = {{"phi_range_deg", phi_range}, {"theta_range_deg", theta_range}};
    for (int i : mem) {
      ModelView& vi = m.views[i];
      // The neighbours whose errors a correct match to view i makes: the views inside the
      // angle range, or (no angles, or an isolated view) the nearest descriptors of the object.
      std::vector<int> nb;
      const bool angles = std::isfinite(vi.phi_deg) && std::isfinite(vi.theta_deg);
      if (angles)
        for (int j : mem) {
          const ModelView& vj = m.views[j];
          if (j == i || !std::isfinite(vj.phi_deg) || !std::isfinite(vj.theta_deg)) continue;
          if (circularDiff(vi.phi_deg, vj.phi_deg) <= phi_range && std::fabs(vi.theta_deg - vj.theta_deg) <= theta_range) nb.push_back(j);
        }
      if (nb.empty()) {
        std::vector<std::pair<float, int>> all;
        for (int j : mem)
          if (j != i) all.emplace_back(chiSquare(m.histogram(i), m.histogram(j)), j);
        std::sort(all.begin(), all.end());
        all.resize(std::min<std::size_t>(all.size(), std::size_t(std::max(1, options.fallback_neighbours))));
        for (const auto& a : all) nb.push_back(a.second);
      }
      std::vector<double> errs, cerrs;
      for (int j : nb) {
        errs.push_back(chiSquare(m.histogram(i), m.histogram(j)));
        cerrs.push_back(colourDistance(m.colour(i), m.colour(j)));
      }
      // Median and MAD: with 2-8 neighbours one odd view (a box face turning edge-on) would
      // otherwise inflate mu_0 and sigma_0 and let this descriptor accept almost any error.
      auto robust = [](const std::vector<double>& e, double min_relative, double floor, float& mu0, float& sigma0) {
        const double med = median(e);
        std::vector<double> dev;
        for (double x : e) dev.push_back(std::fabs(x - med));
        const double mad = 1.4826 * median(dev);
        mu0 = static_cast<float>(med);
        sigma0 = static_cast<float>(std::max({mad, min_relative * med, floor}));
      };
      robust(errs, options.min_relative_sigma, 1e-3, vi.mu0, vi.sigma0);
      robust(cerrs, options.min_relative_sigma, std::max(1e-4, double(options.min_colour_sigma)), vi.colour_mu0, vi.colour_sigma0);
      pooled.insert(pooled.end(), errs.begin(), errs.end());
    }
    if (progress) progress->report(double(o + 1) / double(m.objects.size()), "error model");
  }
  // A single recorded view has no neighbours to learn its errors from: it borrows the typical
  // (median) error model of the other objects' views, the best guess of how far a correct match
  // strays. A model made of single views only has nothing to borrow from.
  if (!single.empty()) {
    std::vector<double> mu0, sigma0, cmu0, csigma0;
    for (std::size_t i = 0; i < m.size(); ++i)
      if (members[m.views[i].object].size() >= 2) {
        mu0.push_back(m.views[i].mu0);
        sigma0.push_back(m.views[i].sigma0);
        cmu0.push_back(m.views[i].colour_mu0);
        csigma0.push_back(m.views[i].colour_sigma0);
      }
    if (mu0.empty()) throw ParameterError("training", m.objects[single.front()], "needs at least two views for an error model (or other objects with two)");
    for (int o : single) {
      ModelView& v = m.views[members[o].front()];
      v.mu0 = float(median(mu0));
      v.sigma0 = float(median(sigma0));
      v.colour_mu0 = float(median(cmu0));
      v.colour_sigma0 = float(median(csigma0));
      ranges[m.objects[o]] = {{"borrowed_error_model", true}};
    }
  }
  // The pooled background of each feature: mean and standard deviation of every neighbour error.
  auto background = [](const std::vector<double>& e, double floor, float& mu, float& sigma) {
    double mean = 0, var = 0;
    for (double x : e) mean += x;
    mean /= double(e.size());
    for (double x : e) var += (x - mean) * (x - mean);
    var = e.size() > 1 ? var / double(e.size() - 1) : 0.0;
    mu = static_cast<float>(mean);
    sigma = static_cast<float>(std::max(std::sqrt(var), floor));
  };
  background(pooled, 1e-3, m.mu, m.sigma);
  // Colour background: the distances between views of different objects, i.e. how far apart
  // the colours of two objects that are not the same object are. (The VFH background pools the
  // neighbour errors, as the thesis does; for colour that would put the background where the
  // matches are, since neighbouring views of one object have nearly the same colours.) A model
  // of one object has no such pairs; then two unrelated histograms' typical distance stands in.
  std::vector<double> between;
  for (std::size_t i = 0; i < m.size(); ++i)
    for (std::size_t j = i + 1; j < m.size(); ++j)
      if (m.views[i].object != m.views[j].object) between.push_back(colourDistance(m.colour(i), m.colour(j)));
  if (between.size() >= 2) {
    // Floored: with two objects of steady colours the spread of "another object's colour" would
    // be estimated as tiny, and every colour between them would count as a match.
    background(between, std::max(0.25, double(options.min_colour_sigma)), m.colour_mu, m.colour_sigma);
  } else {
    m.colour_mu = 1.f;
    m.colour_sigma = 0.5f;
  }
  m.training = {{"views", input.size()},
                {"ranges", ranges},
                {"fallback_neighbours", options.fallback_neighbours},
                {"min_relative_sigma", options.min_relative_sigma},
                {"min_colour_sigma", options.min_colour_sigma}};
  m.buildScanIndex();
  return m;
}

}  // namespace rasor
