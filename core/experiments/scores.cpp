#include "core/experiments/scores.h"

#include <cmath>
#include <functional>

#include "core/common/error.h"
#include "core/common/input_file.h"
#include "core/recognition/model.h"
#include "core/recognition/recognizer.h"

#include <filesystem>

namespace rasor {

ScanTruth ScanTruth::of(const Scan& scan) {
  ScanTruth t;
  if (scan.hasGroundTruth()) t.objects = scan.groundTruthObjects();
  t.valid.resize(scan.size());
  for (std::size_t i = 0; i < scan.size(); ++i) t.valid[i] = std::isfinite(scan.cloud->points[i].z) ? 1 : 0;
  return t;
}

const SegmentationMetrics& ScoreInput::groundTruthMetrics() const {
  if (!gt_) {
    if (!scan.hasGroundTruth())
      throw FormatError(scan.source, "label", "ground-truth score needs a scan with a label field");
    std::optional<ScanTruth> own;
    if (!truth_) own = ScanTruth::of(scan);
    const ScanTruth& t = truth_ ? *truth_ : *own;
    gt_ = evaluateSegmentation(t.objects, segmentation.labels, segmentation.width, segmentation.height, t.valid);
  }
  return *gt_;
}

namespace {

/// A score that reads one field of the ground-truth metrics.
class GroundTruthScore : public SweepScore {
 public:
  GroundTruthScore(std::string name, std::string label, double SegmentationMetrics::*field)
      : name_(std::move(name)), label_(std::move(label)), field_(field) {}
  std::string name() const override { return name_; }
  std::string label() const override { return label_; }
  double compute(const ScoreInput& in) const override { return in.groundTruthMetrics().*field_; }

 private:
  std::string name_, label_;
  double SegmentationMetrics::*field_;
};

/// The thesis' recognition-based score S (chapter 3): the candidates are recognised with a VFH
/// model and the recognised names matched against the scene's left-to-right annotation; S is at
/// most the number of annotated objects. The model is loaded once, when the definition is read.
class RecognitionScore : public SweepScore {
 public:
  RecognitionScore(std::shared_ptr<const VfhModel> model, RecognitionParams params) : model_(std::move(model)), params_(params) {}
  std::string name() const override { return "recognition"; }
  std::string label() const override { return "recognition score S (0 to annotated objects)"; }
  double compute(const ScoreInput& in) const override {
    if (in.scene.annotation.empty())
      throw FormatError(in.scan.source, "annotation", "the recognition score needs a scene with an annotation");
    return scoreRecognitions(in.scene.annotation, recognizeSegmentation(in.scan, in.segmentation, *model_, params_, nullptr, in.recognitionCache())).score;
  }

 private:
  std::shared_ptr<const VfhModel> model_;
  RecognitionParams params_;
};

std::unique_ptr<SweepScore> makeRecognitionScore(const nlohmann::json& options, const std::string& source) {
  if (!options.contains("model") || !options["model"].is_string())
    throw ParameterError(source, "scores", "the recognition score needs {\"name\": \"recognition\", \"model\": \"FILE.vfh\"}");
  RecognitionParams params;
  for (const auto& [key, value] : options.items()) {
    if (key == "name" || key == "model") continue;
    if (key == "k") {
      if (!value.is_number_integer() || value.get<int>() < 1 || value.get<int>() > 1000)
        throw ParameterError(source, "scores.recognition.k", "must be an integer in [1, 1000]");
      params.k = value.get<int>();
    } else if (key == "size_tolerance") {
      if (!value.is_number() || value.get<double>() < 0 || value.get<double>() > 100)
        throw ParameterError(source, "scores.recognition.size_tolerance", "must be a number in [0, 100] (0 = off)");
      params.size_tolerance = value.get<float>();
    } else {
      throw ParameterError(source, "scores.recognition." + key, "unknown option (known: model, k, size_tolerance)");
    }
  }
  std::filesystem::path path = options["model"].get<std::string>();
  // Relative to the definition file, like its scene paths.
  if (path.is_relative() && !source.empty()) path = std::filesystem::path(source).parent_path() / path;
  // Errors name the definition and key first, then the model file and its problem.
  try {
    requireRegularFile(path.string());  // a FIFO would block the model reader
    return std::make_unique<RecognitionScore>(std::make_shared<const VfhModel>(VfhModel::load(path.string())), params);
  } catch (const IoError& e) {
    throw IoError(source, "scores.recognition.model", e.what());
  } catch (const Error& e) {
    throw FormatError(source, "scores.recognition.model", e.what());
  }
}

struct ScoreEntry {
  const char* name;
  const char* label;
  std::function<std::unique_ptr<SweepScore>(const nlohmann::json& options, const std::string& source)> make;
};

const std::vector<ScoreEntry>& table() {
  static const std::vector<ScoreEntry> t = {
      {"overlap_f", "overlap F (0-1)",
       [](const nlohmann::json&, const std::string&) {
         return std::make_unique<GroundTruthScore>("overlap_f", "overlap F (0-1)", &SegmentationMetrics::overlap_f);
       }},
      {"percent75", "objects with F > 0.75 (fraction)",
       [](const nlohmann::json&, const std::string&) {
         return std::make_unique<GroundTruthScore>("percent75", "objects with F > 0.75 (fraction)",
                                                   &SegmentationMetrics::percent75);
       }},
      {"boundary_f", "boundary F (0-1)",
       [](const nlohmann::json&, const std::string&) {
         return std::make_unique<GroundTruthScore>("boundary_f", "boundary F (0-1)", &SegmentationMetrics::boundary_f);
       }},
      {"recognition", "recognition score S (0 to annotated objects)", makeRecognitionScore},
  };
  return t;
}

}  // namespace

std::unique_ptr<SweepScore> makeScore(const nlohmann::json& spec, const std::string& source) {
  std::string name;
  if (spec.is_string()) name = spec.get<std::string>();
  else if (spec.is_object() && spec.contains("name") && spec["name"].is_string()) name = spec["name"].get<std::string>();
  else throw FormatError(source, "scores", "each score is a name or an object with a \"name\"");
  for (const auto& e : table())
    if (name == e.name) return e.make(spec.is_object() ? spec : nlohmann::json::object(), source);
  std::string known;
  for (const auto& e : table()) known += (known.empty() ? "" : ", ") + std::string(e.name);
  throw ParameterError(source, "scores", "unknown score '" + name + "'; known scores: " + known);
}

std::vector<std::string> scoreNames() {
  std::vector<std::string> out;
  for (const auto& e : table()) out.push_back(e.name);
  return out;
}

std::string scoreLabel(const std::string& name) {
  for (const auto& e : table())
    if (name == e.name) return e.label;
  return name;
}

}  // namespace rasor
