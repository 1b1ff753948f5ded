#include "core/experiments/bench.h"

#include "core/common/strings.h"
#include "core/common/memory.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <unistd.h>

#include "core/common/error.h"
#include "core/common/memory.h"
#include "core/common/timer.h"
#include "core/experiments/baselines.h"
#include "core/io/scan.h"
#include "core/recognition/model.h"
#include "core/recognition/recognizer.h"
#include "core/scoring/evaluate.h"
#include "core/segmentation/segmenter.h"

namespace rasor {

namespace fs = std::filesystem;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  const double hi = v[m];
  if (v.size() % 2) return hi;
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + m));
}


/// The key of a "key=value" assignment.
std::string assignmentKey(const std::string& a) { return a.substr(0, a.find('=')); }

std::string scanName(const Scan& s, std::size_t index) {
  if (s.source.empty()) return "scan" + std::to_string(index);
  return fs::path(s.source).stem().string();
}

/// "3.2 ms" style with precision that suits the magnitude.
std::string ms(double v) { return fixed(v, v < 10 ? 2 : v < 1000 ? 1 : 0); }

std::string ratioText(const BenchRatio& r) {
  if (r.speedup <= 0 || !std::isfinite(r.speedup)) return r.algorithm + " vs " + r.baseline + ": n/a";
  const double f = r.speedup >= 1 ? r.speedup : 1.0 / r.speedup;
  const std::string times = fixed(f, f < 10 ? 1 : 0) + "x";
  return r.algorithm + " vs " + r.baseline + ": " + times + (r.speedup >= 1 ? " faster" : " slower") + " (" +
         ms(r.algorithm_ms) + " ms vs " + ms(r.baseline_ms) + " ms median, " + std::to_string(r.scans) + " scan(s))";
}

}  // namespace

bool naturalLess(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      std::size_t ie = i, je = j;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
      const std::string da = a.substr(i, ie - i), db = b.substr(j, je - j);
      const std::size_t za = da.find_first_not_of('0'), zb = db.find_first_not_of('0');
      const std::string na = za == std::string::npos ? "" : da.substr(za), nb = zb == std::string::npos ? "" : db.substr(zb);
      if (na.size() != nb.size()) return na.size() < nb.size();
      if (na != nb) return na < nb;
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

std::vector<std::string> listScanFiles(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw IoError(path, "", "does not exist");
  if (!fs::is_directory(path, ec)) return {path};
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(path, ec)) {
    if (!e.is_regular_file()) continue;
    const std::string ext = lower(e.path().extension().string());
    if (ext == ".pcd" || ext == ".ply") files.push_back(e.path().string());
  }
  if (ec) throw IoError(path, "", "cannot list the folder: " + ec.message());
  if (files.empty()) throw IoError(path, "", "folder holds no .pcd or .ply scan");
  std::sort(files.begin(), files.end(), [](const std::string& a, const std::string& b) {
    return naturalLess(fs::path(a).filename().string(), fs::path(b).filename().string());
  });
  return files;
}

std::vector<std::string> resolveBenchAlgorithms(const std::vector<std::string>& requested) {
  const auto& registry = SegmenterRegistry::instance();
  std::vector<std::string> all = registry.names();
  for (const auto& b : baselineNames()) all.push_back(b);
  if (requested.empty()) return all;
  std::vector<std::string> out;
  for (std::string name : requested) {
    name.erase(0, name.find_first_not_of(" \t"));
    name.erase(name.find_last_not_of(" \t") + 1);
    if (name.empty()) continue;
    if (!registry.find(name) && !isBaseline(name)) {
      std::string known;
      for (const auto& n : all) known += (known.empty() ? "" : ", ") + n;
      throw AlgorithmError("", name, "unknown algorithm; known: " + known);
    }
    if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
  }
  if (out.empty()) throw AlgorithmError("", "--algorithms", "no algorithm given");
  return out;
}

BenchReport runBench(const std::vector<Scan>& scans, const BenchOptions& options, ProgressSink* progress) {
  BenchReport report;
  report.repeat = std::max(1, options.repeat);
  report.baseline_limit = std::max(0, options.baseline_limit);
  for (std::size_t i = 0; i < scans.size(); ++i) report.inputs.push_back(scans[i].source.empty() ? scanName(scans[i], i) : scans[i].source);
  const auto names = resolveBenchAlgorithms(options.algorithms);

  // Parameter sets first, so a broken file stops the run before minutes of measuring.
  struct Job {
    std::string name;
    const Segmenter* segmenter = nullptr;
    ParameterSet params;
    std::string params_source = "defaults";
    std::size_t scans = 0;
  };
  std::vector<Job> jobs;
  std::size_t total_runs = 0;
  for (const auto& name : names) {
    Job job;
    job.name = name;
    job.segmenter = SegmenterRegistry::instance().find(name);
    if (job.segmenter) {
      job.params = job.segmenter->defaults();
      if (!options.params_dir.empty()) {
        const fs::path file = fs::path(options.params_dir) / (name + ".json");
        std::error_code ec;
        if (fs::exists(file, ec)) {
          job.params = ParameterSet::load(file.string(), name, job.segmenter->schema());
          job.params_source = file.string();
        }
      }
      for (const std::string& a : options.assignments) {
        if (job.segmenter->schema().find(assignmentKey(a))) {
          job.params.assign(job.segmenter->schema(), a, "bench --set");
          job.params_source += " + " + a;
        }
      }
      job.scans = scans.size();
    } else {
      job.scans = report.baseline_limit > 0 ? std::min<std::size_t>(scans.size(), report.baseline_limit) : scans.size();
    }
    total_runs += job.scans * static_cast<std::size_t>(report.repeat);
    jobs.push_back(std::move(job));
  }

  for (const std::string& a : options.assignments) {
    const std::string key = assignmentKey(a);
    bool used = false;
    for (const auto& job : jobs) used = used || (job.segmenter && job.segmenter->schema().find(key));
    if (!used) throw ParameterError("bench --set", key, "no requested algorithm has this parameter");
  }

  std::vector<std::string> scan_names;
  std::vector<std::vector<std::uint8_t>> valid(scans.size());
  for (std::size_t i = 0; i < scans.size(); ++i) {
    scan_names.push_back(scanName(scans[i], i));
    if (scans[i].hasGroundTruth()) {
      valid[i].resize(scans[i].size());
      for (std::size_t k = 0; k < scans[i].size(); ++k) valid[i][k] = std::isfinite(scans[i].cloud->points[k].z) ? 1 : 0;
    }
  }

  std::size_t done = 0;
  for (const auto& job : jobs) {
    AlgorithmBench a;
    a.name = job.name;
    a.baseline = job.segmenter == nullptr;
    a.params = a.baseline ? "built-in" : job.params_source;
    const std::size_t n = job.scans;
    // samples[scan][repeat] wall ms; stage samples by name.
    std::vector<std::vector<double>> samples(n), recognition_samples(n), pipeline_samples(n), candidate_samples(n);
    const bool recognise = options.model && !a.baseline;
    std::vector<std::string> stage_order;
    std::map<std::string, std::vector<std::vector<double>>> stage_samples;
    a.scan_quality.resize(n);
    std::vector<char> has_quality(n, 0);
    a.peak_reset = resetPeakRss();
    const std::size_t rss_before = currentRssBytes();
    // Repeats outside the scan loop: consecutive runs on the same cloud would find it in cache.
    for (int rep = 0; rep < report.repeat; ++rep) {
      for (std::size_t i = 0; i < n; ++i) {
        checkCancel(progress);
        if (progress)
          progress->report(static_cast<double>(done) / static_cast<double>(std::max<std::size_t>(1, total_runs)),
                           job.name + " " + scan_names[i]);
        Stopwatch sw;
        const Segmentation seg = a.baseline ? runBaseline(job.name, scans[i]) : job.segmenter->segment(scans[i], job.params, nullptr);
        const double wall = sw.ms();
        samples[i].push_back(wall);
        if (recognise) {
          Stopwatch rw;
          const auto recognitions = recognizeSegmentation(scans[i], seg, *options.model);
          const double rec = rw.ms();
          recognition_samples[i].push_back(rec);
          pipeline_samples[i].push_back(wall + rec);
          candidate_samples[i].push_back(static_cast<double>(recognitions.size()));
        }
        for (const auto& t : seg.timings) {
          auto& per_scan = stage_samples[t.stage];
          if (per_scan.empty()) {
            per_scan.resize(n);
            stage_order.push_back(t.stage);
          }
          per_scan[i].push_back(t.ms);
        }
        if (rep == 0 && scans[i].hasGroundTruth()) {
          a.scan_quality[i] = evaluateSegmentation(scans[i].groundTruthObjects(), seg.labels, seg.width, seg.height, valid[i]);
          a.scan_quality[i].matches.clear();
          has_quality[i] = 1;
        }
        ++done;
      }
    }

    const std::size_t peak = peakRssBytes();
    a.peak_mb = peak > rss_before ? double(peak - rss_before) / (1024.0 * 1024.0) : 0.0;
    a.min_ms = INFINITY;
    for (std::size_t i = 0; i < n; ++i) {
      a.scans.push_back(scan_names[i]);
      a.scan_median_ms.push_back(median(samples[i]));
      a.scan_min_ms.push_back(*std::min_element(samples[i].begin(), samples[i].end()));
      a.min_ms = std::min(a.min_ms, a.scan_min_ms.back());
    }
    if (n == 0) a.min_ms = 0;
    a.median_ms = median(a.scan_median_ms);
    if (recognise && n > 0) {
      std::vector<double> rec, pipe, cand;
      for (std::size_t i = 0; i < n; ++i) {
        rec.push_back(median(recognition_samples[i]));
        pipe.push_back(median(pipeline_samples[i]));
        cand.push_back(median(candidate_samples[i]));
      }
      a.recognition_median_ms = median(rec);
      a.pipeline_median_ms = median(pipe);
      a.candidates_median = median(cand);
    }
    for (double v : a.scan_median_ms) a.mean_ms += v / static_cast<double>(std::max<std::size_t>(1, n));
    for (const auto& st : stage_order) {
      std::vector<double> per_scan_median;
      double lo = INFINITY;
      for (const auto& v : stage_samples[st]) {
        if (v.empty()) continue;
        per_scan_median.push_back(median(v));
        lo = std::min(lo, *std::min_element(v.begin(), v.end()));
      }
      a.stages.push_back({st, median(per_scan_median), std::isfinite(lo) ? lo : 0});
    }
    std::vector<SegmentationMetrics> q;
    std::map<std::string, std::vector<std::size_t>> by_category;
    for (std::size_t i = 0; i < n; ++i) {
      if (!has_quality[i]) continue;
      q.push_back(a.scan_quality[i]);
      const std::string cat = mosdCategory(scan_names[i]);
      if (!cat.empty()) by_category[cat].push_back(i);
    }
    a.quality_scans = q.size();
    if (!q.empty()) a.quality = meanMetrics(q);
    for (const auto& cat : mosdCategories()) {
      const auto it = by_category.find(cat);
      if (it == by_category.end()) continue;
      CategoryStats c;
      c.category = cat;
      c.scans = it->second.size();
      std::vector<SegmentationMetrics> m;
      std::vector<double> t;
      for (std::size_t i : it->second) {
        m.push_back(a.scan_quality[i]);
        t.push_back(a.scan_median_ms[i]);
      }
      const auto mean = meanMetrics(m);
      c.overlap_f = mean.overlap_f;
      c.percent75 = mean.percent75;
      c.median_ms = median(t);
      a.categories.push_back(c);
    }
    report.algorithms.push_back(std::move(a));
  }
  if (progress) progress->report(1.0, "done");

  for (const auto& a : report.algorithms) {
    if (a.baseline) continue;
    for (const auto& b : report.algorithms) {
      if (!b.baseline) continue;
      // Baselines may have run on a prefix of the scans: compare on exactly those.
      const std::size_t common = std::min(a.scan_median_ms.size(), b.scan_median_ms.size());
      if (common == 0) continue;
      BenchRatio r;
      r.algorithm = a.name;
      r.baseline = b.name;
      r.scans = common;
      r.algorithm_ms = median(std::vector<double>(a.scan_median_ms.begin(), a.scan_median_ms.begin() + common));
      r.baseline_ms = median(std::vector<double>(b.scan_median_ms.begin(), b.scan_median_ms.begin() + common));
      r.speedup = r.algorithm_ms > 0 ? r.baseline_ms / r.algorithm_ms : 0;
      report.ratios.push_back(r);
    }
  }
  return report;
}

IoBench measureIo(const std::vector<Scan>& scans, const std::vector<double>& load_ms) {
  IoBench io;
  io.scans = load_ms.size();
  auto median = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  io.load_median_ms = median(load_ms);
  std::vector<std::size_t> sizes;
  for (const auto& s : scans) sizes.push_back(s.size());
  if (!sizes.empty()) {
    std::nth_element(sizes.begin(), sizes.begin() + sizes.size() / 2, sizes.end());
    io.median_points = sizes[sizes.size() / 2];
  }
  const std::string tmp = (std::filesystem::temp_directory_path() /
                           ("rasor-bench-io-" + std::to_string(::getpid()) + ".pcd")).string();
  std::vector<double> save_ms;
  for (std::size_t i = 0; i < scans.size() && i < kIoBenchSaves; ++i) {
    const Scan& s = scans[i];
    std::vector<LabelField> fields;
    if (s.hasGroundTruth()) fields.push_back({"label", &s.gt_labels});
    Stopwatch watch;
    saveLabelledPcd(tmp, *s.cloud, fields);
    save_ms.push_back(watch.ms());
  }
  std::error_code ec;
  std::filesystem::remove(tmp, ec);
  io.saves = save_ms.size();
  io.save_median_ms = median(save_ms);
  return io;
}

std::string formatBenchTable(const BenchReport& r) {
  std::ostringstream os;
  os << "bench: " << r.inputs.size() << " scan(s), " << r.repeat << " run(s) per scan and algorithm";
  if (r.baseline_limit > 0) os << "; baselines on the first " << r.baseline_limit << " scan(s) only";
  os << "\n\n";
  os << pad("algorithm", 16) << pad("scans", 6, true) << pad("median ms", 12, true) << pad("min ms", 10, true)
     << pad("overlap F", 11, true) << pad("%75", 8, true) << pad("peak MB", 9, true) << "\n";
  for (const auto& a : r.algorithms) {
    os << pad(a.name + (a.baseline ? " *" : ""), 16) << pad(std::to_string(a.scans.size()), 6, true)
       << pad(ms(a.median_ms), 12, true) << pad(ms(a.min_ms), 10, true);
    if (a.quality_scans)
      os << pad(fixed(a.quality.overlap_f, 3), 11, true) << pad(fixed(a.quality.percent75, 3), 8, true);
    else
      os << pad("-", 11, true) << pad("-", 8, true);
    os << pad(fixed(a.peak_mb, 1), 9, true) << "\n";
  }
  os << "(* PCL baseline, same process, same clouds; quality = UOIS overlap metrics vs ground truth;\n"
        " peak MB = peak resident memory while the algorithm ran, above what the loaded scans hold)\n";

  if (!r.ratios.empty()) {
    os << "\nspeed, median vs median on the same scans:\n";
    for (const auto& x : r.ratios) os << "  " << ratioText(x) << "\n";
  }

  if (r.io.scans > 0)
    os << "\nio, median per scan (" << r.io.median_points << " points): loadScan " << ms(r.io.load_median_ms) << " ms ("
       << r.io.scans << " scans), saveLabelledPcd " << ms(r.io.save_median_ms) << " ms (" << r.io.saves
       << " scans, binary_compressed, fsync included)\n";

  bool live = false;
  for (const auto& a : r.algorithms) live |= a.pipeline_median_ms >= 0;
  if (live) {
    os << "\nlive pipeline, median per scan: segment + recognise every object candidate (ms):\n";
    for (const auto& a : r.algorithms)
      if (a.pipeline_median_ms >= 0)
        os << "  " << pad(a.name, 15) << ms(a.median_ms) << " + " << ms(a.recognition_median_ms) << " = "
           << ms(a.pipeline_median_ms) << "  (" << a.candidates_median << " candidates)\n";
  }

  os << "\nper-stage medians (ms):\n";
  for (const auto& a : r.algorithms) {
    os << "  " << pad(a.name, 15);
    for (std::size_t s = 0; s < a.stages.size(); ++s)
      os << (s ? " | " : "") << a.stages[s].stage << " " << ms(a.stages[s].median_ms);
    os << "\n";
  }

  bool any_category = false;
  for (const auto& a : r.algorithms) any_category |= !a.categories.empty();
  if (any_category) {
    os << "\nper mOSD category (overlap F / %75 / median ms):\n";
    os << "  " << pad("algorithm", 15);
    for (const auto& c : mosdCategories()) os << pad(c, 28);
    os << "\n";
    for (const auto& a : r.algorithms) {
      os << "  " << pad(a.name, 15);
      for (const auto& cat : mosdCategories()) {
        std::string cell = "-";
        for (const auto& c : a.categories)
          if (c.category == cat)
            cell = fixed(c.overlap_f, 3) + " / " + fixed(c.percent75, 3) + " / " + ms(c.median_ms) + " (" +
                   std::to_string(c.scans) + ")";
        os << pad(cell, 28);
      }
      os << "\n";
    }
  }
  return os.str();
}

nlohmann::json toJson(const BenchReport& r) {
  using nlohmann::json;
  json algorithms = json::array();
  for (const auto& a : r.algorithms) {
    json stages = json::array();
    for (const auto& s : a.stages) stages.push_back({{"stage", s.stage}, {"median_ms", s.median_ms}, {"min_ms", s.min_ms}});
    json per_scan = json::array();
    for (std::size_t i = 0; i < a.scans.size(); ++i) {
      json s = {{"scan", a.scans[i]}, {"median_ms", a.scan_median_ms[i]}, {"min_ms", a.scan_min_ms[i]}};
      if (a.quality_scans) {
        s["overlap_f"] = a.scan_quality[i].overlap_f;
        s["percent75"] = a.scan_quality[i].percent75;
      }
      per_scan.push_back(s);
    }
    json categories = json::array();
    for (const auto& c : a.categories)
      categories.push_back({{"category", c.category},
                            {"scans", c.scans},
                            {"overlap_f", c.overlap_f},
                            {"percent75", c.percent75},
                            {"median_ms", c.median_ms}});
    json j = {{"name", a.name},
              {"baseline", a.baseline},
              {"params", a.params},
              {"scans", a.scans.size()},
              {"median_ms", a.median_ms},
              {"min_ms", a.min_ms},
              {"mean_ms", a.mean_ms},
              {"peak_mb", a.peak_mb},
              {"peak_reset", a.peak_reset},
              {"stages", stages},
              {"quality_scans", a.quality_scans},
              {"quality", a.quality_scans ? toJson(a.quality) : json(nullptr)},
              {"categories", categories},
              {"per_scan", per_scan}};
    if (a.pipeline_median_ms >= 0)
      j["live_pipeline"] = {{"recognition_median_ms", a.recognition_median_ms},
                            {"pipeline_median_ms", a.pipeline_median_ms},
                            {"candidates_median", a.candidates_median}};
    algorithms.push_back(j);
  }
  json ratios = json::array();
  for (const auto& x : r.ratios)
    ratios.push_back({{"algorithm", x.algorithm},
                      {"baseline", x.baseline},
                      {"scans", x.scans},
                      {"algorithm_median_ms", x.algorithm_ms},
                      {"baseline_median_ms", x.baseline_ms},
                      {"speedup", x.speedup},
                      {"text", ratioText(x)}});
  json baselines = json::array();
  for (const auto& a : r.algorithms)
    if (a.baseline) baselines.push_back(a.name);
  return {{"inputs", r.inputs},
          {"repeat", r.repeat},
          {"baseline_limit", r.baseline_limit},
          {"load_ms", r.load_ms},
          {"io", {{"scans", r.io.scans},
                  {"saves", r.io.saves},
                  {"median_points", r.io.median_points},
                  {"load_median_ms", r.io.load_median_ms},
                  {"save_median_ms", r.io.save_median_ms}}},
          {"baselines", baselines},
          {"algorithms", algorithms},
          {"ratios", ratios}};
}

}  // namespace rasor
