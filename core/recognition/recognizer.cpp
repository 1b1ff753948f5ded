#include "core/recognition/recognizer.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/common/error.h"

namespace rasor {

std::vector<Neighbour> nearestDescriptors(const VfhModel& model, const VfhHistogram& hist, int k) {
  std::vector<Neighbour> best;  // sorted ascending, at most k
  if (k <= 0) return best;
  best.reserve(static_cast<std::size_t>(k) + 1);
  const float* q = hist.data();
  for (std::size_t i = 0; i < model.size(); ++i) {
    const float bound = static_cast<int>(best.size()) < k ? INFINITY : best.back().error;
    const float e = chiSquareBounded(q, model.histogram(i), bound);
    if (static_cast<int>(best.size()) == k && !(e < bound)) continue;
    Neighbour n{static_cast<int>(i), e};
    auto it = std::upper_bound(best.begin(), best.end(), n, [](const Neighbour& a, const Neighbour& b) { return a.error < b.error; });
    best.insert(it, n);
    if (static_cast<int>(best.size()) > k) best.pop_back();
  }
  return best;
}

namespace {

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
  return std::exp(std::min(lq, 700.0));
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
  const auto nn = nearestDescriptors(model, d.hist, params.k);
  double sum = 0, best_q = -1;
  int best = -1;
  for (const auto& n : nn) {
    const double q = matchQuotient(model, n.view, n.error);
    sum += q;
    if (q > best_q) best_q = q, best = n.view, r.error = n.error;
  }
  const ModelView& w = model.views[best];
  r.model_view = best;
  r.q = best_q;
  r.best_name = model.objects[w.object];
  r.phi_deg = w.phi_deg;
  r.theta_deg = w.theta_deg;
  const double pn = sum > 0 ? best_q / sum : 0.0;
  const double nd = static_cast<double>(model.size());
  const double ndo = static_cast<double>(model.countOf(w.object));
  r.confidence = pn + (ndo - 1.0) / nd * (1.0 - pn);
  r.known = best_q >= 1.0;
  if (r.known)
    r.name = r.best_name;
  else
    r.reason = "Q < 1";
  return r;
}

std::vector<Recognition> recognizeLabels(const Cloud& cloud, const std::vector<std::uint32_t>& labels, const VfhModel& model,
                                         const RecognitionParams& params, ProgressSink* progress) {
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
    out.push_back(std::move(r));
    if (progress) progress->report(double(++done) / double(segs.size()), "recognition");
  }
  // Left to right as the sensor sees it: image column order, i.e. the azimuth x / z.
  auto azimuth = [](const Recognition& r) { return r.centroid.z() > 1e-6f ? r.centroid.x() / r.centroid.z() : r.centroid.x() * 1e6f; };
  std::stable_sort(out.begin(), out.end(), [&](const Recognition& a, const Recognition& b) { return azimuth(a) < azimuth(b); });
  return out;
}

std::vector<Recognition> recognizeSegmentation(const Scan& scan, const Segmentation& segmentation, const VfhModel& model,
                                               const RecognitionParams& params, ProgressSink* progress) {
  return recognizeLabels(*scan.cloud, segmentation.labels, model, params, progress);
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
          {"reason", r.reason}};
}

nlohmann::json toJson(const AnnotationScore& s) {
  nlohmann::json m = nlohmann::json::array();
  for (const auto& a : s.matches)
    m.push_back({{"annotation", a.annotation_indices}, {"recognition", a.recognition_indices}, {"score", a.score}});
  return {{"score", s.score}, {"annotated", s.annotated}, {"matched", s.matched}, {"matches", m}};
}

}  // namespace rasor
