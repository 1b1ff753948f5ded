#include "core/recognition/model.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>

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
  h["training"] = training;
  const std::string header = h.dump();
  std::string buf;
  buf.reserve(16 + header.size() + views.size() * kRecordBytesV2 + 8);
  buf.append(kMagic, 8);
  put<std::uint32_t>(buf, kModelFormatVersion);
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
    buf.append(reinterpret_cast<const char*>(histogram(i)), sizeof(float) * kVfhBins);
  }
  put<std::uint64_t>(buf, fnv1a(buf.data(), buf.size()));
  writeFileAtomic(path, buf);
}

VfhModel VfhModel::load(const std::string& path) {
  if (!littleEndian()) throw IoError(path, "", "model files are little-endian; this host is not");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "", "cannot open model file");
  std::string buf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (buf.size() < 16 || std::memcmp(buf.data(), kMagic, 8) != 0)
    throw FormatError(path, "magic", "is not a RASOR VFH model file");
  const auto version = get<std::uint32_t>(buf.data() + 8);
  if (version < kModelFormatOldestVersion || version > kModelFormatVersion)
    throw FormatError(path, "version", "model format version " + std::to_string(version) + " is not supported (this build reads versions " +
                                           std::to_string(kModelFormatOldestVersion) + " to " + std::to_string(kModelFormatVersion) + ")");
  const std::size_t record_bytes = version >= 2 ? kRecordBytesV2 : kRecordBytesV1;
  const auto hlen = get<std::uint32_t>(buf.data() + 12);
  if (buf.size() < 16 + std::size_t(hlen) + 8) throw FormatError(path, "header", "file is truncated");
  nlohmann::json h;
  try {
    h = nlohmann::json::parse(buf.begin() + 16, buf.begin() + 16 + hlen);
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(path, "header", std::string("is not valid JSON: ") + e.what());
  }
  VfhModel m;
  std::size_t n = 0;
  try {
    if (h.at("bins").get<int>() != kVfhBins) throw FormatError(path, "bins", "must be " + std::to_string(kVfhBins));
    m.objects = h.at("objects").get<std::vector<std::string>>();
    n = h.at("descriptors").get<std::size_t>();
    const auto& d = h.at("descriptor");
    m.descriptor.leaf = d.at("leaf").get<float>();
    m.descriptor.normal_k = d.at("normal_k").get<int>();
    m.descriptor.normal_cell = d.at("normal_cell").get<float>();
    m.descriptor.min_points = d.at("min_points").get<int>();
    m.descriptor.size_component = d.value("size_component", false);
    m.mu = h.at("background").at("mu").get<float>();
    m.sigma = h.at("background").at("sigma").get<float>();
    if (h.contains("training")) m.training = h["training"];
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(path, "header", std::string("missing or wrong field: ") + e.what());
  }
  if (n > (buf.size() - 16 - hlen) / record_bytes)
    throw FormatError(path, "descriptors", "file is truncated (header promises " + std::to_string(n) + " descriptors)");
  const std::size_t expected = 16 + std::size_t(hlen) + n * record_bytes + 8;
  if (buf.size() < expected)
    throw FormatError(path, "descriptors", "file is truncated (" + std::to_string(buf.size()) + " of " + std::to_string(expected) + " bytes)");
  if (buf.size() > expected) throw FormatError(path, "descriptors", "file has " + std::to_string(buf.size() - expected) + " trailing bytes");
  const auto stored = get<std::uint64_t>(buf.data() + expected - 8);
  if (stored != fnv1a(buf.data(), expected - 8)) throw FormatError(path, "checksum", "does not match: the file is corrupt");
  if (!(m.sigma > 0.f) || !(m.mu >= 0.f)) throw FormatError(path, "background", "mu must be >= 0 and sigma > 0");
  m.views.resize(n);
  m.histograms.resize(n * kVfhBins);
  const char* p = buf.data() + 16 + hlen;
  for (std::size_t i = 0; i < n; ++i, p += record_bytes) {
    ModelView& v = m.views[i];
    v.object = get<std::int32_t>(p);
    v.phi_deg = get<float>(p + 4);
    v.theta_deg = get<float>(p + 8);
    v.mu0 = get<float>(p + 12);
    v.sigma0 = get<float>(p + 16);
    std::size_t hist_at = 20;
    if (version >= 2) {
      for (int a = 0; a < 3; ++a) v.extent[a] = get<float>(p + 20 + 4 * a);
      hist_at += 12;
      if (v.extent.allFinite() && (v.extent.minCoeff() < 0.f || v.extent.maxCoeff() > 100.f))
        throw FormatError(path, "descriptor " + std::to_string(i), "extent must be in [0, 100] m");
    }
    if (v.object < 0 || static_cast<std::size_t>(v.object) >= m.objects.size())
      throw FormatError(path, "descriptor " + std::to_string(i), "names object " + std::to_string(v.object) + " which is not listed");
    if (!(v.sigma0 > 0.f)) throw FormatError(path, "descriptor " + std::to_string(i), "sigma0 must be > 0");
    std::memcpy(m.histograms.data() + i * kVfhBins, p + hist_at, sizeof(float) * kVfhBins);
  }
  return m;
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
  std::vector<std::vector<int>> members(m.objects.size());
  for (std::size_t i = 0; i < input.size(); ++i) {
    ModelView& mv = m.views[i];
    mv.object = ids[input[i].object];
    mv.phi_deg = input[i].phi_deg;
    mv.theta_deg = input[i].theta_deg;
    mv.extent = input[i].extent;
    std::copy(input[i].hist.begin(), input[i].hist.end(), m.histograms.begin() + i * kVfhBins);
    members[mv.object].push_back(static_cast<int>(i));
  }

  std::vector<double> pooled;
  nlohmann::json ranges = nlohmann::json::object();
  for (std::size_t o = 0; o < m.objects.size(); ++o) {
    checkCancel(progress);
    const auto& mem = members[o];
    if (mem.size() < 2) throw ParameterError("training", m.objects[o], "needs at least two views for an error model");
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
      std::vector<double> errs;
      const bool angles = std::isfinite(vi.phi_deg) && std::isfinite(vi.theta_deg);
      if (angles)
        for (int j : mem) {
          const ModelView& vj = m.views[j];
          if (j == i || !std::isfinite(vj.phi_deg) || !std::isfinite(vj.theta_deg)) continue;
          if (circularDiff(vi.phi_deg, vj.phi_deg) <= phi_range && std::fabs(vi.theta_deg - vj.theta_deg) <= theta_range)
            errs.push_back(chiSquare(m.histogram(i), m.histogram(j)));
        }
      if (errs.empty()) {
        // No angles (or an isolated view): the nearest descriptors of the same object stand in.
        std::vector<double> all;
        for (int j : mem)
          if (j != i) all.push_back(chiSquare(m.histogram(i), m.histogram(j)));
        std::sort(all.begin(), all.end());
        all.resize(std::min<std::size_t>(all.size(), std::size_t(std::max(1, options.fallback_neighbours))));
        errs = all;
      }
      // Median and MAD: with 2-8 neighbours one odd view (a box face turning edge-on) would
      // otherwise inflate mu_0 and sigma_0 and let this descriptor accept almost any error.
      const double med = median(errs);
      std::vector<double> dev;
      for (double e : errs) dev.push_back(std::fabs(e - med));
      const double mad = 1.4826 * median(dev);
      vi.mu0 = static_cast<float>(med);
      vi.sigma0 = static_cast<float>(std::max({mad, double(options.min_relative_sigma) * med, 1e-3}));
      pooled.insert(pooled.end(), errs.begin(), errs.end());
    }
    if (progress) progress->report(double(o + 1) / double(m.objects.size()), "error model");
  }
  double mean = 0, var = 0;
  for (double e : pooled) mean += e;
  mean /= double(pooled.size());
  for (double e : pooled) var += (e - mean) * (e - mean);
  var = pooled.size() > 1 ? var / double(pooled.size() - 1) : 0.0;
  m.mu = static_cast<float>(mean);
  m.sigma = static_cast<float>(std::max(std::sqrt(var), 1e-3));
  m.training = {{"views", input.size()},
                {"ranges", ranges},
                {"fallback_neighbours", options.fallback_neighbours},
                {"min_relative_sigma", options.min_relative_sigma}};
  return m;
}

}  // namespace rasor
