#pragma once
/// Evaluation of segmentation results stored as files against ground-truth scans: pairing of
/// files by name, loading of the label images, per-scan metrics, means over all scans and over
/// mOSD categories. Used by `rasor-cli evaluate`; the GUI and the benchmark can call it directly.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/progress.h"
#include "core/scoring/metrics.h"

namespace rasor {

/// mOSD learn-set category of a file stem: "learn0".."learn16" -> "boxes", 17-24 -> "stacked",
/// 25-32 -> "occluded", 33-44 -> "cylindric"; "" for anything else (other names, learn45+).
std::string mosdCategory(const std::string& file_stem);

/// The category names mosdCategory can return, in report order.
const std::vector<std::string>& mosdCategories();

/// One ground-truth file and the prediction file for it.
struct FilePair {
  std::string name;  ///< common file stem, e.g. "learn0"
  std::string gt, pred;
};

/// Result of pairing two paths.
struct FilePairing {
  std::vector<FilePair> pairs;  ///< in natural name order (learn2 before learn10)
  /// Stems present on one side only (folder inputs); the caller decides whether to warn.
  std::vector<std::string> unpaired_gt, unpaired_pred;
};

/// Pairs files by stem. FILE + FILE -> that pair; DIR + DIR -> every .pcd / .ply stem present in
/// both folders (not recursive); DIR + FILE or FILE + DIR -> the file with the same stem in the
/// folder. Throws IoError when a path does not exist or no pair is found, Error when a folder
/// holds two files with the same stem.
FilePairing pairFiles(const std::string& gt_path, const std::string& pred_path);

/// Object ids of a ground-truth file (mOSD convention via Scan::groundTruthObjects) plus the
/// pixel validity (finite points) used for the variation of information.
struct GroundTruthImage {
  std::vector<std::uint32_t> objects;
  std::vector<std::uint8_t> valid;
  std::uint32_t width = 0, height = 0;
};
/// Throws FormatError when the file has no `label` field.
GroundTruthImage loadGroundTruth(const std::string& path);

/// A uint32 per-point field of a prediction file, taken as-is (0 = no object). `field` may name
/// any integer field of a PCD (e.g. "label" for object candidates, "segment" for all segments).
/// Throws IoError / FormatError naming the file and the field.
std::vector<std::uint32_t> loadPredictionField(const std::string& path, const std::string& field,
                                               std::uint32_t* width = nullptr, std::uint32_t* height = nullptr);

struct ScanEvaluation {
  std::string name, category, gt_path, pred_path;
  SegmentationMetrics metrics;
};

struct CategoryEvaluation {
  std::string category;
  std::size_t scans = 0;
  SegmentationMetrics mean;
};

struct EvaluationReport {
  std::string pred_field;
  std::vector<ScanEvaluation> scans;
  SegmentationMetrics mean;                     ///< plain mean over `scans`
  std::vector<CategoryEvaluation> categories;   ///< mOSD categories present, in mosdCategories() order
  std::vector<std::string> unpaired_gt, unpaired_pred;
};

/// Evaluates one pair. Throws FormatError (naming the prediction) when the sizes differ.
ScanEvaluation evaluateFilePair(const FilePair& pair, const std::string& pred_field = "label");

/// Pairs the paths (see pairFiles) and evaluates every pair; reports progress per scan and honours
/// cancellation between scans.
EvaluationReport evaluatePaths(const std::string& gt_path, const std::string& pred_path,
                               const std::string& pred_field = "label", ProgressSink* progress = nullptr);

nlohmann::json toJson(const SegmentationMetrics& m);
nlohmann::json toJson(const EvaluationReport& r);

/// Fixed-width table: one row per scan, then the mean and the per-category means.
std::string formatTable(const EvaluationReport& r);

}  // namespace rasor
