#include "core/scoring/evaluate.h"


#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <map>
#include <sstream>

#include "core/common/strings.h"
#include "core/common/error.h"
#include "core/io/scan.h"
#include "core/io/scan_check.h"

namespace fs = std::filesystem;

namespace rasor {

const std::vector<std::string>& mosdCategories() {
  static const std::vector<std::string> names{"boxes", "stacked", "occluded", "cylindric"};
  return names;
}

std::string mosdCategory(const std::string& file_stem) {
  const std::string prefix = "learn";
  if (file_stem.size() <= prefix.size() || file_stem.compare(0, prefix.size(), prefix) != 0) return "";
  const std::string digits = file_stem.substr(prefix.size());
  if (digits.size() > 3 || !std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c); }))
    return "";
  const int n = std::stoi(digits);
  if (n <= 16) return "boxes";
  if (n <= 24) return "stacked";
  if (n <= 32) return "occluded";
  if (n <= 44) return "cylindric";
  return "";
}

namespace {

/// Natural order: digit runs compare by value, so learn2 < learn10.
bool naturalLess(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      std::size_t i2 = i, j2 = j;
      while (i2 < a.size() && std::isdigit(static_cast<unsigned char>(a[i2]))) ++i2;
      while (j2 < b.size() && std::isdigit(static_cast<unsigned char>(b[j2]))) ++j2;
      std::string na = a.substr(i, i2 - i), nb = b.substr(j, j2 - j);
      na.erase(0, std::min(na.find_first_not_of('0'), na.size()));
      nb.erase(0, std::min(nb.find_first_not_of('0'), nb.size()));
      if (na.size() != nb.size()) return na.size() < nb.size();
      if (na != nb) return na < nb;
      i = i2, j = j2;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i, ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

/// Scan files of a folder by stem. Throws when two files share a stem.
std::map<std::string, std::string> scanFiles(const std::string& dir) {
  std::map<std::string, std::string> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file()) continue;
    const std::string ext = lower(entry.path().extension().string());
    if (ext != ".pcd" && ext != ".ply") continue;
    const std::string stem = entry.path().stem().string();
    const auto [it, inserted] = out.emplace(stem, entry.path().string());
    if (!inserted)
      throw Error(dir, stem, "two scan files share this name (" + fs::path(it->second).filename().string() + ", " +
                                 entry.path().filename().string() + "); keep one");
  }
  if (ec) throw IoError(dir, "", "cannot list folder: " + ec.message());
  return out;
}

void requireExists(const std::string& path, const char* what) {
  if (!fs::exists(path)) throw IoError(path, "", std::string(what) + " does not exist");
}

}  // namespace

FilePairing pairFiles(const std::string& gt_path, const std::string& pred_path) {
  requireExists(gt_path, "ground truth");
  requireExists(pred_path, "prediction");
  const bool gt_dir = fs::is_directory(gt_path), pred_dir = fs::is_directory(pred_path);
  FilePairing out;
  if (!gt_dir && !pred_dir) {
    out.pairs.push_back({fs::path(gt_path).stem().string(), gt_path, pred_path});
    return out;
  }
  if (gt_dir && pred_dir) {
    const auto gts = scanFiles(gt_path), preds = scanFiles(pred_path);
    for (const auto& [stem, path] : gts) {
      auto it = preds.find(stem);
      if (it == preds.end()) out.unpaired_gt.push_back(stem);
      else out.pairs.push_back({stem, path, it->second});
    }
    for (const auto& [stem, path] : preds)
      if (!gts.count(stem)) out.unpaired_pred.push_back(stem);
    if (out.pairs.empty())
      throw IoError(pred_path, "", "no prediction file has the name of a ground-truth file in " + gt_path);
  } else {
    const std::string& dir = gt_dir ? gt_path : pred_path;
    const std::string& file = gt_dir ? pred_path : gt_path;
    const std::string stem = fs::path(file).stem().string();
    const auto files = scanFiles(dir);
    auto it = files.find(stem);
    if (it == files.end())
      throw IoError(dir, "", "no " + std::string(gt_dir ? "ground-truth" : "prediction") + " file named " + stem +
                                 ".pcd or " + stem + ".ply for " + file);
    if (gt_dir) out.pairs.push_back({stem, it->second, file});
    else out.pairs.push_back({stem, file, it->second});
  }
  auto by_name = [](const std::string& a, const std::string& b) { return naturalLess(a, b); };
  std::sort(out.pairs.begin(), out.pairs.end(), [&](const FilePair& a, const FilePair& b) { return by_name(a.name, b.name); });
  std::sort(out.unpaired_gt.begin(), out.unpaired_gt.end(), by_name);
  std::sort(out.unpaired_pred.begin(), out.unpaired_pred.end(), by_name);
  return out;
}

GroundTruthImage loadGroundTruth(const std::string& path) {
  const Scan scan = loadScan(path);
  if (!scan.hasGroundTruth()) throw FormatError(path, "label", "no label field: not a ground-truth scan");
  GroundTruthImage gt;
  gt.objects = scan.groundTruthObjects();
  gt.width = scan.cloud->width;
  gt.height = scan.cloud->height;
  gt.valid.resize(scan.size());
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const auto& p = scan.cloud->points[i];
    gt.valid[i] = std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
  }
  return gt;
}

std::vector<std::uint32_t> loadPredictionField(const std::string& path, const std::string& field, std::uint32_t* width,
                                               std::uint32_t* height) {
  Scan scan = loadScan(path);  // validates the file and reads `label`
  if (width) *width = scan.cloud->width;
  if (height) *height = scan.cloud->height;
  if (field == "label") {
    if (!scan.hasGroundTruth()) throw FormatError(path, "label", "prediction has no label field");
    return std::move(scan.gt_labels);
  }
  if (lower(fs::path(path).extension().string()) != ".pcd")
    throw FormatError(path, field, "prediction fields other than 'label' can only be read from PCD files");
  const PcdHeader header = checkPcdHeader(path);
  const int fi = header.index(field);
  if (fi < 0) throw FormatError(path, field, "prediction has no such field");
  const PcdField& f = header.fields[static_cast<std::size_t>(fi)];
  if (f.count != 1 || !((f.size == 4 && (f.type == 'U' || f.type == 'I' || f.type == 'F')) || (f.size == 2 && f.type == 'U')))
    throw FormatError(path, field, "field must hold one integer per point");
  const PcdBody body = decodePcdBody(path, header);
  const PcdFieldView v = body.views[static_cast<std::size_t>(fi)];
  const std::size_t n = header.points;
  std::vector<std::uint32_t> out(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto* ptr = v.at(i);
    if (f.size == 2) {
      std::uint16_t u; std::memcpy(&u, ptr, 2); out[i] = u;
    } else if (f.type == 'F') {
      float u; std::memcpy(&u, ptr, 4); out[i] = std::isfinite(u) && u > 0 ? static_cast<std::uint32_t>(u) : 0;
    } else if (f.type == 'I') {
      std::int32_t u; std::memcpy(&u, ptr, 4); out[i] = u > 0 ? static_cast<std::uint32_t>(u) : 0;
    } else {
      std::memcpy(&out[i], ptr, 4);
    }
  }
  return out;
}

ScanEvaluation evaluateFilePair(const FilePair& pair, const std::string& pred_field) {
  const GroundTruthImage gt = loadGroundTruth(pair.gt);
  std::uint32_t w = 0, h = 0;
  const auto pred = loadPredictionField(pair.pred, pred_field, &w, &h);
  if (w != gt.width || h != gt.height)
    throw FormatError(pair.pred, pred_field, "prediction is " + std::to_string(w) + " x " + std::to_string(h) +
                                                 " points, ground truth " + pair.gt + " is " + std::to_string(gt.width) +
                                                 " x " + std::to_string(gt.height));
  ScanEvaluation e;
  e.name = pair.name;
  e.category = mosdCategory(pair.name);
  e.gt_path = pair.gt;
  e.pred_path = pair.pred;
  e.metrics = evaluateSegmentation(gt.objects, pred, gt.width, gt.height, gt.valid);
  return e;
}

EvaluationReport evaluatePaths(const std::string& gt_path, const std::string& pred_path, const std::string& pred_field,
                               ProgressSink* progress) {
  const FilePairing pairing = pairFiles(gt_path, pred_path);
  EvaluationReport r;
  r.pred_field = pred_field;
  r.unpaired_gt = pairing.unpaired_gt;
  r.unpaired_pred = pairing.unpaired_pred;
  for (std::size_t k = 0; k < pairing.pairs.size(); ++k) {
    checkCancel(progress);
    if (progress) progress->report(static_cast<double>(k) / pairing.pairs.size(), pairing.pairs[k].name);
    r.scans.push_back(evaluateFilePair(pairing.pairs[k], pred_field));
  }
  if (progress) progress->report(1.0, "done");
  std::vector<SegmentationMetrics> all;
  for (const auto& s : r.scans) all.push_back(s.metrics);
  r.mean = meanMetrics(all);
  for (const auto& cat : mosdCategories()) {
    std::vector<SegmentationMetrics> in;
    for (const auto& s : r.scans)
      if (s.category == cat) in.push_back(s.metrics);
    if (!in.empty()) r.categories.push_back({cat, in.size(), meanMetrics(in)});
  }
  return r;
}

nlohmann::json toJson(const SegmentationMetrics& m) {
  nlohmann::json j = {{"overlap_precision", m.overlap_precision},
                      {"overlap_recall", m.overlap_recall},
                      {"overlap_f", m.overlap_f},
                      {"boundary_available", m.boundary_available},
                      {"boundary_precision", m.boundary_precision},
                      {"boundary_recall", m.boundary_recall},
                      {"boundary_f", m.boundary_f},
                      {"percent75", m.percent75},
                      {"detected75", m.detected75},
                      {"gt_objects", m.gt_objects},
                      {"predicted_objects", m.predicted_objects},
                      {"over_segmented", m.over_segmented},
                      {"under_segmented", m.under_segmented},
                      {"variation_of_information", m.variation_of_information}};
  if (!m.matches.empty()) {
    nlohmann::json ms = nlohmann::json::array();
    for (const auto& p : m.matches)
      ms.push_back({{"gt", p.gt_id}, {"pred", p.pred_id}, {"f", p.f}, {"true_positives", p.true_positives}});
    j["matches"] = ms;
  }
  return j;
}

nlohmann::json toJson(const EvaluationReport& r) {
  nlohmann::json scans = nlohmann::json::array();
  for (const auto& s : r.scans)
    scans.push_back({{"name", s.name}, {"category", s.category}, {"gt", s.gt_path}, {"pred", s.pred_path},
                     {"metrics", toJson(s.metrics)}});
  nlohmann::json cats = nlohmann::json::object();
  for (const auto& c : r.categories) cats[c.category] = {{"scans", c.scans}, {"metrics", toJson(c.mean)}};
  return {{"pred_field", r.pred_field}, {"scans", scans}, {"mean", toJson(r.mean)}, {"scan_count", r.scans.size()},
          {"categories", cats}, {"unpaired_gt", r.unpaired_gt}, {"unpaired_pred", r.unpaired_pred}};
}

std::string formatTable(const EvaluationReport& r) {
  std::size_t name_w = 4;
  for (const auto& s : r.scans) name_w = std::max(name_w, s.name.size());
  name_w = std::max<std::size_t>(name_w, 15);
  std::ostringstream os;
  os << std::fixed;
  auto row = [&](const std::string& name, const std::string& cat, const SegmentationMetrics& m, bool counts_are_means) {
    os << std::left << std::setw(static_cast<int>(name_w)) << name << "  " << std::setw(9) << cat << std::right;
    os << std::setprecision(counts_are_means ? 1 : 0) << std::setw(5) << m.gt_objects << std::setw(6) << m.predicted_objects;
    os << std::setprecision(3);
    for (double v : {m.overlap_precision, m.overlap_recall, m.overlap_f}) os << std::setw(7) << v;
    if (m.boundary_available)
      for (double v : {m.boundary_precision, m.boundary_recall, m.boundary_f}) os << std::setw(7) << v;
    else
      os << std::setw(7) << "-" << std::setw(7) << "-" << std::setw(7) << "-";
    os << std::setw(7) << m.percent75;
    os << std::setprecision(counts_are_means ? 1 : 0) << std::setw(6) << m.over_segmented << std::setw(6) << m.under_segmented;
    os << std::setprecision(3) << std::setw(7) << m.variation_of_information << "\n";
  };
  os << std::left << std::setw(static_cast<int>(name_w)) << "scan" << "  " << std::setw(9) << "category" << std::right
     << std::setw(5) << "gt" << std::setw(6) << "pred" << std::setw(7) << "P" << std::setw(7) << "R" << std::setw(7) << "F"
     << std::setw(7) << "BP" << std::setw(7) << "BR" << std::setw(7) << "BF" << std::setw(7) << "%75" << std::setw(6)
     << "over" << std::setw(6) << "under" << std::setw(7) << "VI" << "\n";
  for (const auto& s : r.scans) row(s.name, s.category.empty() ? "-" : s.category, s.metrics, false);
  if (r.scans.size() > 1) {  // one scan: its row already is the mean
    os << std::string(name_w + 2 + 9 + 5 + 6 + 7 * 8 + 6 * 2, '-') << "\n";
    row("mean (" + std::to_string(r.scans.size()) + ")", "all", r.mean, true);
    for (const auto& c : r.categories) row("mean (" + std::to_string(c.scans) + ")", c.category, c.mean, true);
  }
  return os.str();
}

}  // namespace rasor
