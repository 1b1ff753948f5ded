#include "core/recognition/recognizer.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <map>

#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/recognition/chi_block.h"

namespace rasor {

const ParameterBinding<RecognitionParams>& recognitionBinding() {
  static const auto binding = [] {
    ParameterBinding<RecognitionParams> b;
    b.group("recognition")
        .number(&RecognitionParams::k, "k", "Nearest descriptors", "descriptors", 1, 1000, 1, 20,
                "Nearest descriptors considered")
        .number(&RecognitionParams::size_tolerance, "size_tolerance", "Size tolerance", "", 0, 100, 0.01, 0.2,
                "Relative size difference at which a model view stops matching (0 = off)");
    return b;
  }();
  return binding;
}

namespace {

/// Keeps `best` the k smallest by (error, index), ascending: a later index never displaces an
/// equal error, so the result does not depend on the scan order.
void offer(std::vector<Neighbour>& best, int k, int view, float e) {
  Neighbour n{view, e};
  const auto before = [](const Neighbour& a, const Neighbour& b) { return a.error < b.error || (a.error == b.error && a.view < b.view); };
  if (static_cast<int>(best.size()) == k && !before(n, best.back())) return;
  best.insert(std::upper_bound(best.begin(), best.end(), n, before), n);
  if (static_cast<int>(best.size()) > k) best.pop_back();
}

}  // namespace

std::vector<Neighbour> nearestDescriptors(const VfhModel& model, const VfhHistogram& hist, int k) {
  std::vector<Neighbour> best;  // sorted ascending, at most k
  if (k <= 0) return best;
  best.reserve(static_cast<std::size_t>(k) + 1);
  const float* q = hist.data();
  auto bound = [&] { return static_cast<int>(best.size()) < k ? INFINITY : best.back().error; };
  if (!model.scanIndexValid()) {
    for (std::size_t i = 0; i < model.size(); ++i) {
      const float b = bound();
      const float e = chiSquareBounded(q, model.histogram(i), b);
      if (e <= b) offer(best, k, static_cast<int>(i), e);
    }
    return best;
  }
  const VfhScanIndex& ix = model.scan_index;
  // Bins that no model descriptor uses: (q - 0)^2 / (q + 0) = q, the same for every row.
  float dead = 0.f;
  std::vector<char> is_live(kVfhBins, 0);
  for (int b : ix.bins) is_live[b] = 1;
  for (int b = 0; b < kVfhBins; ++b)
    if (!is_live[b]) dead += q[b];
  constexpr int kBlock = 16;
  std::vector<float> qc(static_cast<std::size_t>(ix.stride), 0.f);
  for (std::size_t j = 0; j < ix.bins.size(); ++j) qc[j] = q[ix.bins[j]];
  for (std::size_t i = 0; i < ix.rows; ++i) {
    const float b = bound();
    const float* v = ix.values.data() + i * static_cast<std::size_t>(ix.stride);
    float e = dead;
    // Bins in falling order of weight: most rows exceed the bound after a block or two.
    for (int j = 0; j < ix.stride && !(e > b); j += kBlock) e += detail::chiBlock<kBlock>(qc.data() + j, v + j);
    if (!(e > b)) offer(best, k, static_cast<int>(i), e);
  }
  return best;
}

namespace {

/// Cap of log Q per feature: the product of both quotients and their sum over k candidates stay
/// finite (e^300 is far beyond any meaningful evidence).
constexpr double kMaxLogQuotient = 300.0;

/// log of the normal density.
double logNormal(double x, double mu, double sigma) {
  const double z = (x - mu) / sigma;
  return -0.5 * z * z - std::log(sigma) - 0.9189385332046727;  // log(sqrt(2 pi))
}

}  // namespace

double matchQuotient(const VfhModel& model, int view, double error) {
  const ModelView& v = model.views[view];
  // Tail corrections (see the header): the match density is flat below mu_0, the background
  // density flat above mu. In logs: both densities underflow far in the tails, their ratio need not.
  const double lq = logNormal(std::max(error, double(v.mu0)), v.mu0, v.sigma0) -
                    logNormal(std::min(error, double(model.mu)), model.mu, model.sigma);
  return std::exp(std::min(lq, kMaxLogQuotient));
}

double sizeDifference(const VfhModel& model, int view, const Eigen::Vector3f& extent) {
  const Eigen::Vector3f& v = model.views[view].extent;
  if (!v.allFinite() || !extent.allFinite()) return NAN;
  auto differ = [](double a, double b) {
    const double lo = std::min(a, b), hi = std::max(a, b);
    return lo > 0 ? hi / lo - 1.0 : (hi > 0 ? INFINITY : 0.0);
  };
  double worst = std::max(differ(v[0], extent[0]), differ(v[1], extent[1]));
  // The aspect ratio of the two: a round bowl is as large as a flat box, but not as elongated.
  if (v[1] > 0 && extent[1] > 0) worst = std::max(worst, differ(double(v[0]) / v[1], double(extent[0]) / extent[1]));
  return worst;
}

double colourQuotient(const VfhModel& model, int view, double distance) {
  const ModelView& v = model.views[view];
  // The same tail corrections as matchQuotient: a colour closer than any neighbour's is no
  // worse, one farther than typical for other objects no better.
  const double lq = logNormal(std::max(distance, double(v.colour_mu0)), v.colour_mu0, v.colour_sigma0) -
                    logNormal(std::min(distance, double(model.colour_mu)), model.colour_mu, model.colour_sigma);
  return std::exp(std::min(lq, kMaxLogQuotient));
}

Recognition recognizeDescriptor(const VfhModel& model, const ClusterDescriptor& d, const RecognitionParams& params) {
  Recognition r;
  if (!d.valid) {
    r.reason = "too small";
    return r;
  }
  if (model.size() == 0) {
    r.reason = "empty model";
    return r;
  }
  const bool use_colour = params.colour && model.has_colour;
  // A model assembled in memory (tiled, merged) must carry one colour row per view: load() checks
  // files, nothing else would stop a read past the rows.
  if (use_colour && model.colours.size() != model.size() * kColourBins)
    throw Error("recognition model", "colours",
                std::to_string(model.colours.size() / kColourBins) + " colour rows for " + std::to_string(model.size()) + " views");
  const auto nn = nearestDescriptors(model, d.hist, params.k);
  struct Candidate {
    int view = -1;
    float error = 0;
    double q_shape = 0, q_colour = 1, colour = NAN, size = NAN;
    bool size_ok = true, colour_ok = true;
  };
  std::vector<Candidate> cands;
  cands.reserve(nn.size());
  for (const auto& n : nn) {
    Candidate c;
    c.view = n.view;
    c.error = n.error;
    c.q_shape = matchQuotient(model, n.view, n.error);
    c.size = sizeDifference(model, n.view, d.extent);
    c.size_ok = !(params.size_tolerance > 0 && c.size > params.size_tolerance);  // NaN (no extent) passes
    if (use_colour) {
      c.colour = colourDistance(d.colour.data(), model.colour(n.view));
      c.q_colour = colourQuotient(model, n.view, c.colour);
      c.colour_ok = c.q_colour >= 1.0;
    }
    cands.push_back(c);
  }
  auto fill = [&](const Candidate& c) {
    const ModelView& w = model.views[c.view];
    r.model_view = c.view;
    r.error = c.error;
    r.best_name = model.objects[w.object];
    r.phi_deg = w.phi_deg;
    r.theta_deg = w.theta_deg;
    r.size_difference = c.size;
    r.colour_difference = c.colour;
    r.q_shape = c.q_shape;
    r.q_colour = use_colour ? c.q_colour : NAN;
  };
  double sum = 0, best_q = -1;
  int best = -1;
  for (std::size_t i = 0; i < cands.size(); ++i) {
    if (!cands[i].size_ok || !cands[i].colour_ok) continue;
    const double q = cands[i].q_shape * cands[i].q_colour;
    sum += q;
    if (q > best_q) best_q = q, best = int(i);
  }
  if (best < 0 || (best_q <= 0 && !std::all_of(cands.begin(), cands.end(), [](const Candidate& c) { return c.size_ok && c.colour_ok; }))) {
    // Every candidate failed a check: report the best one by shape alone, as rejected, and say
    // which check it failed (size first: a wrong size makes the colour irrelevant).
    const auto it = std::max_element(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) { return a.q_shape < b.q_shape; });
    fill(*it);
    r.q = 0;
    const bool colour_failed = std::any_of(cands.begin(), cands.end(), [](const Candidate& c) { return c.size_ok && !c.colour_ok; });
    r.reason = colour_failed ? "colour mismatch" : "size mismatch";
    return r;
  }
  const Candidate& c = cands[best];
  fill(c);
  r.q = best_q;
  const double pn = sum > 0 ? best_q / sum : 0.0;
  const double nd = static_cast<double>(model.size());
  const double ndo = static_cast<double>(model.countOf(model.views[c.view].object));
  r.confidence = pn + (ndo - 1.0) / nd * (1.0 - pn);
  // Each feature must favour the match on its own: a strong colour must not carry a shape the
  // VFH quotient rejects (a red mug is not the red coffee pot).
  r.known = best_q >= 1.0 && c.q_shape >= 1.0;
  if (r.known)
    r.name = r.best_name;
  else
    r.reason = "Q < 1";
  return r;
}

bool RecognitionCache::find(std::uint64_t key, Recognition& out) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = map_.find(key);
  if (it == map_.end()) return false;
  out = it->second;
  ++hits_;
  return true;
}

void RecognitionCache::insert(std::uint64_t key, const Recognition& r) {
  std::lock_guard<std::mutex> lock(mutex_);
  map_.emplace(key, r);
}

std::size_t RecognitionCache::hits() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return hits_;
}

std::size_t RecognitionCache::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return map_.size();
}

namespace {

/// FNV-1a over the segment's indices, the model's identity and the parameters.
std::uint64_t segmentKey(const std::vector<int>& idx, const VfhModel& model, const RecognitionParams& params) {
  const void* m = &model;
  const std::size_t n = idx.size();
  std::uint64_t h = fnv1a(&m, sizeof(m));
  h = fnv1a(&params.k, sizeof(params.k), h);
  h = fnv1a(&params.size_tolerance, sizeof(params.size_tolerance), h);
  h = fnv1a(&params.colour, sizeof(params.colour), h);
  h = fnv1a(&n, sizeof(n), h);
  return fnv1a(idx.data(), n * sizeof(int), h);
}

}  // namespace

std::vector<Recognition> recognizeLabels(const Cloud& cloud, const std::vector<std::uint32_t>& labels, const VfhModel& model,
                                         const RecognitionParams& params, ProgressSink* progress, RecognitionCache* cache) {
  if (labels.size() != cloud.size())
    throw ParameterError("labels", "size", std::to_string(labels.size()) + " labels for " + std::to_string(cloud.size()) + " points");
  std::map<std::uint32_t, std::vector<int>> segs;
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i]) segs[labels[i]].push_back(static_cast<int>(i));
  std::vector<Recognition> out;
  out.reserve(segs.size());
  std::size_t done = 0;
  for (const auto& [label, idx] : segs) {
    checkCancel(progress);
    const std::uint64_t key = cache ? segmentKey(idx, model, params) : 0;
    Recognition cached;
    if (cache && cache->find(key, cached)) {
      cached.label = label;
      out.push_back(std::move(cached));
      if (progress) progress->report(double(++done) / double(segs.size()), "recognition");
      continue;
    }
    const ClusterDescriptor d = describeCluster(cloud, idx, model.descriptor);
    Recognition r = recognizeDescriptor(model, d, params);
    r.label = label;
    r.points = static_cast<int>(idx.size());
    r.voxels = d.voxels;
    if (d.valid) {
      r.centroid = d.centroid;
    } else {
      Eigen::Vector3f s = Eigen::Vector3f::Zero();
      int n = 0;
      for (int i : idx)
        if (std::isfinite(cloud.points[i].x) && std::isfinite(cloud.points[i].y) && std::isfinite(cloud.points[i].z)) {
          s += cloud.points[i].getVector3fMap();
          ++n;
        }
      if (n) r.centroid = s / float(n);
    }
    if (cache) cache->insert(key, r);
    out.push_back(std::move(r));
    if (progress) progress->report(double(++done) / double(segs.size()), "recognition");
  }
  // Left to right as the sensor sees it: image column order, i.e. the azimuth x / z.
  auto azimuth = [](const Recognition& r) { return r.centroid.z() > 1e-6f ? r.centroid.x() / r.centroid.z() : r.centroid.x() * 1e6f; };
  std::stable_sort(out.begin(), out.end(), [&](const Recognition& a, const Recognition& b) { return azimuth(a) < azimuth(b); });
  return out;
}

std::vector<Recognition> recognizeSegmentation(const Scan& scan, const Segmentation& segmentation, const VfhModel& model,
                                               const RecognitionParams& params, ProgressSink* progress, RecognitionCache* cache) {
  return recognizeLabels(*scan.cloud, segmentation.labels, model, params, progress, cache);
}

std::vector<RecognisedName> recognisedSequence(const std::vector<Recognition>& recognitions) {
  std::vector<RecognisedName> out;
  for (const auto& r : recognitions)
    if (r.known) out.push_back({r.name, r.q});
  return out;
}

AnnotationScore scoreRecognitions(const std::vector<std::string>& annotation, const std::vector<Recognition>& recognitions) {
  return scoreAnnotation(annotation, recognisedSequence(recognitions));
}

nlohmann::json toJson(const Recognition& r) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"label", r.label},
          {"name", r.known ? nlohmann::json(r.name) : nlohmann::json(nullptr)},
          {"best_name", r.best_name},
          {"known", r.known},
          {"q", num(r.q)},
          {"confidence", num(r.confidence)},
          {"error", num(r.error)},
          {"centroid", {r.centroid.x(), r.centroid.y(), r.centroid.z()}},
          {"phi_deg", num(r.phi_deg)},
          {"theta_deg", num(r.theta_deg)},
          {"points", r.points},
          {"voxels", r.voxels},
          {"size_difference", num(r.size_difference)},
          {"colour_difference", num(r.colour_difference)},
          {"q_shape", num(r.q_shape)},
          {"q_colour", num(r.q_colour)},
          {"reason", r.reason}};
}

nlohmann::json toJson(const AnnotationScore& s) {
  nlohmann::json m = nlohmann::json::array();
  for (const auto& a : s.matches)
    m.push_back({{"annotation", a.annotation_indices}, {"recognition", a.recognition_indices}, {"score", a.score}});
  return {{"score", s.score}, {"annotated", s.annotated}, {"matched", s.matched}, {"matches", m}};
}

}  // namespace rasor
