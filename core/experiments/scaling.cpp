#include "core/experiments/scaling.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "core/common/error.h"
#include "core/common/strings.h"
#include "core/preprocess/preprocess.h"
#include "core/segmentation/segmenter.h"
#include "core/synth/scene_description.h"
#include "core/synth/virtual_kinect.h"

namespace rasor {

namespace {

/// The scene seen by a sensor with a `width` x 3/4 width image: focal lengths, principal point,
/// border and the pixel-sized noise terms scale with the image, so only the sampling changes.
synth::SceneDescription atWidth(const synth::SceneDescription& base, int width) {
  synth::SceneDescription d = base;
  synth::SensorModel& s = d.sensor;
  const float k = static_cast<float>(width) / static_cast<float>(base.sensor.width);
  s.width = width;
  s.height = static_cast<int>(std::lround(base.sensor.height * k));
  s.fx *= k;
  s.fy *= k;
  s.cx = (base.sensor.cx + 0.5f) * k - 0.5f;
  s.cy = (base.sensor.cy + 0.5f) * k - 0.5f;
  s.disparity_focal *= k;
  s.correlation_px *= k;
  s.lateral_sigma_px *= k;
  for (int& b : s.border) b = static_cast<int>(std::lround(b * k));
  return d;
}

/// Shortest "%g" text of `v` with up to `digits` significant digits (setting names, assignments).
std::string general(double v, int digits = 6) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

/// Mean valid points and voxels of `scans` preprocessed with the default crop and `leaf`.
std::pair<double, double> sizesOf(const std::vector<Scan>& scans, float leaf) {
  double points = 0, voxels = 0;
  PreprocessParams p;
  p.leaf = leaf;
  for (const Scan& s : scans) {
    points += static_cast<double>(s.validCount());
    voxels += static_cast<double>(preprocessUncached(*s.cloud, p).cloud->size());
  }
  const double n = scans.empty() ? 1.0 : static_cast<double>(scans.size());
  return {points / n, voxels / n};
}

/// Forwards cancellation and reports the setting as the stage, with the inner run's fraction
/// mapped into this setting's share of the whole.
class SettingProgress : public ProgressSink {
 public:
  SettingProgress(ProgressSink* outer, double from, double to, std::string setting)
      : outer_(outer), from_(from), to_(to), setting_(std::move(setting)) {}
  void report(double fraction, const std::string& stage) override {
    if (outer_) outer_->report(from_ + (to_ - from_) * fraction, setting_ + ": " + stage);
  }
  bool cancelled() const override { return outer_ && outer_->cancelled(); }

 private:
  ProgressSink* outer_;
  double from_, to_;
  std::string setting_;
};

}  // namespace

double fittedExponent(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (!(x[i] > 0) || !(y[i] > 0)) continue;
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
    ++n;
  }
  const double den = n * sxx - sx * sx;
  if (n < 2 || std::abs(den) < 1e-12) return 0;
  return (n * sxy - sx * sy) / den;
}

ScalingReport runScaling(const ScalingOptions& options, ProgressSink* progress) {
  for (int w : options.widths)
    if (w < 16 || w > 4096) throw ParameterError("bench --scaling", "widths", "image width " + std::to_string(w) + " is outside 16..4096");
  const ParameterSchema preprocess_schema = preprocessBinding().schema();  // find() points into it
  for (double l : options.leaves) {
    // Checked before minutes of rendering; 0 (no voxel grid) is no point on the voxel axis.
    if (!(l > 0)) throw ParameterError("bench --scaling", "leaf_size", general(l) + " m: the voxel axis needs sizes above 0");
    preprocess_schema.validate(*preprocess_schema.find("leaf_size"), l, "bench --scaling");
  }
  if (options.scans < 1) throw ParameterError("bench --scaling", "scans", "at least one scan per setting");
  const auto names = resolveBenchAlgorithms(options.algorithms);
  const auto base = synth::loadSceneDescription(options.scene);

  struct Setting {
    std::string axis, name;
    int width;
    double leaf;  // 0: the algorithms' own
  };
  std::vector<Setting> settings;
  for (int w : options.widths) {
    const int h = static_cast<int>(std::lround(base->sensor.height * double(w) / base->sensor.width));
    settings.push_back({"pixels", std::to_string(w) + "x" + std::to_string(h), w, 0});
  }
  for (double l : options.leaves) settings.push_back({"leaf", "leaf " + general(l) + " m", base->sensor.width, l});

  ScalingReport report;
  report.scene = options.scene;
  report.repeat = std::max(1, options.repeat);
  report.scans = options.scans;
  std::map<std::pair<std::string, std::string>, ScalingSeries> series;  // (axis, algorithm)
  const PreprocessParams defaults;
  for (std::size_t k = 0; k < settings.size(); ++k) {
    const Setting& st = settings[k];
    checkCancel(progress);
    const synth::SceneDescription d = atWidth(*base, st.width);
    std::vector<Scan> scans;
    for (int i = 0; i < options.scans; ++i) {
      scans.push_back(synth::renderScan(d, i, options.seed));
      scans.back().source = base->name + "-" + st.name + "-" + std::to_string(i);
    }
    BenchOptions bo;
    bo.repeat = report.repeat;
    if (st.leaf > 0) {
      // The PCL baselines have their own fixed voxel grids: the voxel axis is RASOR's only.
      for (const auto& n : names)
        if (SegmenterRegistry::instance().find(n)) bo.algorithms.push_back(n);
      if (bo.algorithms.empty()) continue;
      bo.assignments.push_back("leaf_size=" + general(st.leaf, 17));
    } else {
      bo.algorithms = names;
    }
    SettingProgress sub(progress, double(k) / settings.size(), double(k + 1) / settings.size(), st.name);
    const BenchReport br = runBench(scans, bo, &sub);
    const auto [points, voxels] = sizesOf(scans, st.leaf > 0 ? static_cast<float>(st.leaf) : defaults.leaf);
    for (const AlgorithmBench& a : br.algorithms) {
      ScalingSeries& s = series[{st.axis, a.name}];
      s.algorithm = a.name;
      s.axis = st.axis;
      s.points.push_back({st.name, points, voxels, a.median_ms, a.peak_mb, a.stages});
    }
  }
  if (progress) progress->report(1.0, "done");

  for (const std::string axis : {"pixels", "leaf"})
    for (const auto& name : names) {
      const auto it = series.find({axis, name});
      if (it == series.end()) continue;
      ScalingSeries s = it->second;
      std::vector<double> size, ms;
      for (const auto& p : s.points) {
        size.push_back(axis == std::string("pixels") ? p.points : p.voxels);
        ms.push_back(p.median_ms);
      }
      s.exponent = fittedExponent(size, ms);
      // Stages in the first setting's order that every setting reports.
      if (!s.points.empty())
        for (const auto& stage : s.points.front().stages) {
          std::vector<double> t;
          for (const auto& p : s.points)
            for (const auto& q : p.stages)
              if (q.stage == stage.stage) t.push_back(q.median_ms);
          if (t.size() == s.points.size()) s.stage_exponents.emplace_back(stage.stage, fittedExponent(size, t));
        }
      report.series.push_back(std::move(s));
    }
  return report;
}

std::string formatScalingTable(const ScalingReport& r) {
  std::ostringstream os;
  os << "bench --scaling: " << r.scene << ", " << r.scans << " scan(s) per setting, " << r.repeat
     << " run(s) each; exponent b of time ~ size^b (size: valid input points for image sizes, voxels for voxel sizes)\n";
  for (const std::string axis : {"pixels", "leaf"}) {
    bool header = false;
    for (const auto& s : r.series) {
      if (s.axis != axis) continue;
      if (!header) {
        os << "\n"
           << pad("algorithm", 16) << pad("setting", 16) << pad("points", 9, true) << pad("voxels", 9, true)
           << pad("median ms", 11, true) << pad("peak MB", 9, true) << "\n";
        header = true;
      }
      for (const auto& p : s.points)
        os << pad(s.algorithm, 16) << pad(p.setting, 16) << pad(fixed(p.points, 0), 9, true)
           << pad(fixed(p.voxels, 0), 9, true) << pad(fixed(p.median_ms, 2), 11, true)
           << pad(fixed(p.peak_mb, 1), 9, true) << "\n";
    }
    if (!header) continue;
    os << "\nexponents over " << (axis == std::string("pixels") ? "input points (image sizes)" : "voxels (voxel sizes)")
       << ":\n";
    for (const auto& s : r.series) {
      if (s.axis != axis) continue;
      os << "  " << pad(s.algorithm, 16) << "total " << fixed(s.exponent, 2);
      for (const auto& [stage, b] : s.stage_exponents) os << " | " << stage << " " << fixed(b, 2);
      os << "\n";
    }
  }
  return os.str();
}

nlohmann::json toJson(const ScalingReport& r) {
  nlohmann::json series = nlohmann::json::array();
  for (const auto& s : r.series) {
    nlohmann::json pts = nlohmann::json::array();
    for (const auto& p : s.points) {
      nlohmann::json stages = nlohmann::json::array();
      for (const auto& st : p.stages) stages.push_back({{"stage", st.stage}, {"median_ms", st.median_ms}});
      pts.push_back({{"setting", p.setting}, {"points", p.points}, {"voxels", p.voxels}, {"median_ms", p.median_ms},
                     {"peak_mb", p.peak_mb}, {"stages", stages}});
    }
    nlohmann::json ex = nlohmann::json::object();
    for (const auto& [stage, b] : s.stage_exponents) ex[stage] = b;
    series.push_back({{"algorithm", s.algorithm}, {"axis", s.axis}, {"exponent", s.exponent}, {"stage_exponents", ex},
                      {"points", pts}});
  }
  return {{"scene", r.scene}, {"repeat", r.repeat}, {"scans", r.scans}, {"series", series}};
}

}  // namespace rasor
