#include "core/scoring/metrics.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>

#include "core/common/error.h"
#include "core/scoring/hungarian.h"

namespace rasor {
namespace {

/// Maps arbitrary non-zero ids to 0..n-1 (ascending id order); -1 for id 0.
struct CompactIds {
  std::vector<std::uint32_t> ids;  ///< compact index -> original id
  std::vector<int> index;          ///< per pixel

  explicit CompactIds(const std::vector<std::uint32_t>& labels) : index(labels.size(), -1) {
    std::unordered_map<std::uint32_t, int> map;
    std::uint32_t prev = 0;
    for (std::uint32_t v : labels)
      if (v != 0 && v != prev) map.emplace(v, 0), prev = v;
    ids.reserve(map.size());
    for (const auto& kv : map) ids.push_back(kv.first);
    std::sort(ids.begin(), ids.end());
    for (std::size_t k = 0; k < ids.size(); ++k) map[ids[k]] = static_cast<int>(k);
    // Neighbouring pixels mostly share an id, so remember the last lookup.
    std::uint32_t last = 0;
    int last_index = -1;
    for (std::size_t i = 0; i < labels.size(); ++i) {
      const std::uint32_t v = labels[i];
      if (v == 0) continue;
      if (v != last) {
        last = v;
        last_index = map[v];
      }
      index[i] = last_index;
    }
  }
  std::size_t size() const { return ids.size(); }
};

/// Boundary pixels of every object: pixels whose in-image 4-neighbour belongs elsewhere.
std::vector<std::vector<std::size_t>> boundaryPixels(const CompactIds& c, std::uint32_t w, std::uint32_t h) {
  std::vector<std::vector<std::size_t>> out(c.size());
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const int k = c.index[i];
      if (k < 0) continue;
      const bool edge = (x > 0 && c.index[i - 1] != k) || (x + 1 < w && c.index[i + 1] != k) ||
                        (y > 0 && c.index[i - w] != k) || (y + 1 < h && c.index[i + w] != k);
      if (edge) out[static_cast<std::size_t>(k)].push_back(i);
    }
  return out;
}

/// Counts the pixels of `probe` that have a pixel of `target` within the dilation disk.
/// `scratch` is an all-zero w*h image on entry and on return.
std::size_t boundaryHits(const std::vector<std::size_t>& probe, const std::vector<std::size_t>& target,
                         std::uint32_t w, std::uint32_t h, std::vector<std::uint8_t>& scratch) {
  static const std::vector<std::pair<int, int>> disk = [] {
    std::vector<std::pair<int, int>> d;
    const int r = kBoundaryDilationPx;
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx)
        if (dx * dx + dy * dy <= r * r) d.emplace_back(dx, dy);
    return d;
  }();
  for (std::size_t i : target) scratch[i] = 1;
  std::size_t hits = 0;
  for (std::size_t i : probe) {
    const int x = static_cast<int>(i % w), y = static_cast<int>(i / w);
    for (const auto& [dx, dy] : disk) {
      const int xx = x + dx, yy = y + dy;
      if (xx < 0 || yy < 0 || xx >= static_cast<int>(w) || yy >= static_cast<int>(h)) continue;
      if (scratch[static_cast<std::size_t>(yy) * w + xx]) {
        ++hits;
        break;
      }
    }
  }
  for (std::size_t i : target) scratch[i] = 0;
  return hits;
}

double harmonic(double p, double r) { return p + r > 0 ? 2 * p * r / (p + r) : 0.0; }

/// Variation of information from a joint count table (rows x cols, background included).
double variationOfInformation(const std::vector<std::size_t>& joint, std::size_t rows, std::size_t cols) {
  std::vector<double> row_sum(rows, 0), col_sum(cols, 0);
  double n = 0;
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < cols; ++c) {
      const double v = static_cast<double>(joint[r * cols + c]);
      row_sum[r] += v;
      col_sum[c] += v;
      n += v;
    }
  if (n == 0) return 0.0;
  // VI = -sum p_rc [log(p_rc / p_r) + log(p_rc / p_c)]
  double vi = 0;
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < cols; ++c) {
      const double v = static_cast<double>(joint[r * cols + c]);
      if (v == 0) continue;
      vi -= v / n * (std::log(v / row_sum[r]) + std::log(v / col_sum[c]));
    }
  return std::max(0.0, vi);  // rounding can leave -1e-17 for identical partitions
}

}  // namespace

SegmentationMetrics evaluateSegmentation(const std::vector<std::uint32_t>& gt, const std::vector<std::uint32_t>& pred,
                                         std::uint32_t width, std::uint32_t height,
                                         const std::vector<std::uint8_t>& valid) {
  const std::size_t n_px = static_cast<std::size_t>(width) * height;
  if (gt.size() != n_px)
    throw Error("", "ground truth", "has " + std::to_string(gt.size()) + " labels for a " + std::to_string(width) +
                                        " x " + std::to_string(height) + " image");
  if (pred.size() != n_px)
    throw Error("", "prediction", "has " + std::to_string(pred.size()) + " labels, the ground truth has " +
                                      std::to_string(n_px));
  if (!valid.empty() && valid.size() != n_px)
    throw Error("", "valid mask", "has " + std::to_string(valid.size()) + " entries for " + std::to_string(n_px) + " pixels");

  const CompactIds g(gt), p(pred);
  const std::size_t ng = g.size(), np = p.size();

  // One pass: object sizes, pair intersections, and the VI joint table (index 0 = background).
  std::vector<std::size_t> joint((ng + 1) * (np + 1), 0);
  std::vector<std::size_t> inter(ng * np, 0), gsize(ng, 0), psize(np, 0);
  for (std::size_t i = 0; i < n_px; ++i) {
    const int a = g.index[i], b = p.index[i];
    if (a >= 0) ++gsize[static_cast<std::size_t>(a)];
    if (b >= 0) ++psize[static_cast<std::size_t>(b)];
    if (a >= 0 && b >= 0) ++inter[static_cast<std::size_t>(a) * np + static_cast<std::size_t>(b)];
    if (valid.empty() || valid[i]) ++joint[static_cast<std::size_t>(a + 1) * (np + 1) + static_cast<std::size_t>(b + 1)];
  }

  SegmentationMetrics m;
  m.gt_objects = static_cast<double>(ng);
  m.predicted_objects = static_cast<double>(np);
  m.boundary_available = height > 1;
  m.variation_of_information = variationOfInformation(joint, ng + 1, np + 1);

  // Over- / under-segmentation from the same intersection table.
  auto piece = [](std::size_t overlap, std::size_t own, std::size_t whole) {
    return overlap > 0 && overlap >= kPieceOwnFraction * own && overlap >= kPieceMinFraction * whole;
  };
  std::vector<int> gt_pieces_of_pred(np, 0);
  for (std::size_t a = 0; a < ng; ++a) {
    int pieces = 0;
    for (std::size_t b = 0; b < np; ++b) {
      const std::size_t o = inter[a * np + b];
      if (piece(o, psize[b], gsize[a])) ++pieces;
      if (piece(o, gsize[a], psize[b])) ++gt_pieces_of_pred[b];
    }
    if (pieces >= 2) m.over_segmented += 1;
  }
  for (std::size_t a = 0; a < ng; ++a) {
    bool merged = false;
    for (std::size_t b = 0; b < np && !merged; ++b)
      merged = gt_pieces_of_pred[b] >= 2 && piece(inter[a * np + b], gsize[a], psize[b]);
    if (merged) m.under_segmented += 1;
  }

  // Edge cases exactly as UOIS returns them.
  auto setAll = [&](double f, double prec, double rec, double p75) {
    m.overlap_f = f, m.overlap_precision = prec, m.overlap_recall = rec;
    if (m.boundary_available) m.boundary_f = f, m.boundary_precision = prec, m.boundary_recall = rec;
    m.percent75 = p75;
  };
  if (ng == 0 && np == 0) {
    setAll(1, 1, 1, 1);
    return m;
  }
  if (np == 0) {
    setAll(0, 1, 0, 0);
    return m;
  }
  if (ng == 0) {
    setAll(0, 0, 1, 0);
    return m;
  }

  std::vector<double> f(ng * np, 0.0);
  for (std::size_t a = 0; a < ng; ++a)
    for (std::size_t b = 0; b < np; ++b)
      f[a * np + b] = 2.0 * static_cast<double>(inter[a * np + b]) / static_cast<double>(gsize[a] + psize[b]);
  const std::vector<int> col = maxWeightAssignment(f, ng, np);

  std::size_t tp = 0, gt_px = 0, pred_px = 0;
  for (std::size_t a = 0; a < ng; ++a) gt_px += gsize[a];
  for (std::size_t b = 0; b < np; ++b) pred_px += psize[b];
  for (std::size_t a = 0; a < ng; ++a) {
    if (col[a] < 0) continue;
    const auto b = static_cast<std::size_t>(col[a]);
    const std::size_t o = inter[a * np + b];
    if (o == 0) continue;  // a padding pair of the assignment, not a match
    tp += o;
    m.matches.push_back({g.ids[a], p.ids[b], f[a * np + b], o});
    if (f[a * np + b] > kDetectedPairF) m.detected75 += 1;
  }
  m.overlap_precision = static_cast<double>(tp) / static_cast<double>(pred_px);
  m.overlap_recall = static_cast<double>(tp) / static_cast<double>(gt_px);
  m.overlap_f = harmonic(m.overlap_precision, m.overlap_recall);
  m.percent75 = m.detected75 / m.gt_objects;

  if (m.boundary_available) {
    const auto gb = boundaryPixels(g, width, height);
    const auto pb = boundaryPixels(p, width, height);
    std::size_t gb_total = 0, pb_total = 0;
    for (const auto& v : gb) gb_total += v.size();
    for (const auto& v : pb) pb_total += v.size();
    std::vector<std::uint8_t> scratch(n_px, 0);
    std::size_t prec_tp = 0, rec_tp = 0;
    for (const auto& match : m.matches) {
      const auto a = static_cast<std::size_t>(std::lower_bound(g.ids.begin(), g.ids.end(), match.gt_id) - g.ids.begin());
      const auto b = static_cast<std::size_t>(std::lower_bound(p.ids.begin(), p.ids.end(), match.pred_id) - p.ids.begin());
      prec_tp += boundaryHits(pb[b], gb[a], width, height, scratch);
      rec_tp += boundaryHits(gb[a], pb[b], width, height, scratch);
    }
    // Zero denominators only arise when one object fills the whole image (no boundary at all).
    m.boundary_precision = pb_total ? static_cast<double>(prec_tp) / static_cast<double>(pb_total) : 0.0;
    m.boundary_recall = gb_total ? static_cast<double>(rec_tp) / static_cast<double>(gb_total) : 0.0;
    m.boundary_f = harmonic(m.boundary_precision, m.boundary_recall);
  }
  return m;
}

SegmentationMetrics meanMetrics(const std::vector<SegmentationMetrics>& per_scan) {
  SegmentationMetrics mean;
  if (per_scan.empty()) return mean;
  mean.boundary_available = true;
  for (const auto& s : per_scan) {
    mean.overlap_precision += s.overlap_precision;
    mean.overlap_recall += s.overlap_recall;
    mean.overlap_f += s.overlap_f;
    mean.boundary_precision += s.boundary_precision;
    mean.boundary_recall += s.boundary_recall;
    mean.boundary_f += s.boundary_f;
    mean.boundary_available = mean.boundary_available && s.boundary_available;
    mean.percent75 += s.percent75;
    mean.detected75 += s.detected75;
    mean.gt_objects += s.gt_objects;
    mean.predicted_objects += s.predicted_objects;
    mean.over_segmented += s.over_segmented;
    mean.under_segmented += s.under_segmented;
    mean.variation_of_information += s.variation_of_information;
  }
  const double n = static_cast<double>(per_scan.size());
  for (double* v : {&mean.overlap_precision, &mean.overlap_recall, &mean.overlap_f, &mean.boundary_precision,
                    &mean.boundary_recall, &mean.boundary_f, &mean.percent75, &mean.detected75, &mean.gt_objects,
                    &mean.predicted_objects, &mean.over_segmented, &mean.under_segmented,
                    &mean.variation_of_information})
    *v /= n;
  return mean;
}

}  // namespace rasor
