#include "core/selection/aslib.h"

#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/common/timer.h"
#include "core/io/scene.h"
#include "core/selection/scene_features.h"

namespace rasor {

namespace {

namespace fs = std::filesystem;

/// ARFF string literal.
std::string arffString(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'' || c == '\\') out += '\\';
    out += c;
  }
  return out + "'";
}

/// ARFF attribute name: letters, digits and underscores.
std::string attribute(const std::string& name) {
  std::string out;
  for (char c : name) {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '_') out += c;
    else if (c == ' ' || c == '-' || c == '/') out += '_';
    else if (c == '(') break;  // "(unit)" suffixes
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out.empty() ? "feature" : out;
}

std::string number(double v) {
  if (!std::isfinite(v)) return "?";
  std::ostringstream o;
  o.precision(10);
  o << v;
  return o.str();
}

Scan loadSource(const std::string& source) {
  const auto hash = source.rfind('#');
  if (hash != std::string::npos && source.find_first_not_of("0123456789", hash + 1) == std::string::npos &&
      hash + 1 < source.size())
    return openScene(source.substr(0, hash)).scan(std::stoul(source.substr(hash + 1)));
  return openScene(source).scan(0);
}

std::string list(const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s + "]";
}

}  // namespace

AslibSummary exportAslib(const std::vector<StoredSweep>& sweeps, const std::string& score, const std::string& out_dir,
                         const std::string& scenario_id, ProgressSink* progress) {
  if (sweeps.empty()) throw Error(out_dir, "", "no sweep to export");
  const std::string measure = attribute(score);
  // Instances: every scan of every sweep by its source, in first-seen order; folds by scene group.
  struct Instance {
    std::string id, source, group;
  };
  std::vector<Instance> instances;
  std::map<std::string, std::size_t> by_source;
  std::set<std::string> ids;
  std::vector<std::string> algorithms;
  std::ostringstream runs;
  std::size_t n_runs = 0;
  for (const auto& sw : sweeps) {
    std::size_t score_index = sw.score_names.size();
    for (std::size_t i = 0; i < sw.score_names.size(); ++i)
      if (sw.score_names[i] == score) score_index = i;
    if (score_index == sw.score_names.size())
      throw Error(sw.folder, "scores", "this sweep has no score '" + score + "'");
    for (const auto& scan : sw.scans) {
      if (by_source.count(scan.source)) continue;
      const auto& scene = sw.scenes.at(scan.scene);
      std::string id = scene.name + "#" + std::to_string(scan.scan_index);
      while (ids.count(id)) id += "'";
      ids.insert(id);
      by_source[scan.source] = instances.size();
      instances.push_back({id, scan.source, scene.group.empty() ? scene.name : scene.group});
    }
    std::vector<std::string> names;
    for (const auto& set : sw.sets) {
      names.push_back(sw.algorithm + "/" + set.name());
      algorithms.push_back(names.back());
    }
    for (const auto& r : sw.results) {
      const auto& inst = instances[by_source.at(sw.scans.at(r.scan).source)];
      const bool ok = r.error.empty() && r.set < names.size() && std::isfinite(r.scores.at(score_index));
      runs << arffString(inst.id) << ",1," << arffString(names.at(r.set)) << ","
           << (ok ? number(r.scores[score_index]) : "?") << "," << (ok ? number(r.total_ms) : "?") << ","
           << (ok ? "ok" : "crash") << "\n";
      ++n_runs;
    }
  }
  if (std::set<std::string>(algorithms.begin(), algorithms.end()).size() != algorithms.size())
    throw Error(out_dir, "", "two sweeps share an algorithm and set name; export them separately");

  // Features of every instance, with their cost.
  const auto& fnames = SceneFeatures::names();
  std::vector<std::string> features;
  for (const auto& n : fnames) features.push_back(attribute(n));
  std::ostringstream fv, fs_, fc, cv;
  std::map<std::string, int> fold_of;
  for (std::size_t i = 0; i < instances.size(); ++i) {
    if (progress) {
      progress->check();
      progress->report(static_cast<double>(i) / instances.size(), "features of " + instances[i].id);
    }
    Stopwatch sw;
    const SceneFeatures f = describeScene(loadSource(instances[i].source));
    const double ms = sw.ms();
    fv << arffString(instances[i].id) << ",1";
    for (double v : f.values) fv << "," << number(v);
    fv << "\n";
    fs_ << arffString(instances[i].id) << ",1,ok\n";
    fc << arffString(instances[i].id) << ",1," << number(ms) << "\n";
    const auto it = fold_of.emplace(instances[i].group, static_cast<int>(fold_of.size()) + 1).first;
    cv << arffString(instances[i].id) << ",1," << it->second << "\n";
  }

  fs::create_directories(out_dir);
  const fs::path dir(out_dir);
  const std::string status = "{ok, timeout, memout, not_applicable, crash, other}";
  writeFileAtomic((dir / "algorithm_runs.arff").string(),
                  "@RELATION ALGORITHM_RUNS_" + attribute(scenario_id) + "\n\n@ATTRIBUTE instance_id STRING\n"
                  "@ATTRIBUTE repetition NUMERIC\n@ATTRIBUTE algorithm STRING\n@ATTRIBUTE " + measure +
                  " NUMERIC\n@ATTRIBUTE runtime NUMERIC\n@ATTRIBUTE runstatus " + status + "\n\n@DATA\n" + runs.str());
  std::string head = "@RELATION FEATURES_" + attribute(scenario_id) +
                     "\n\n@ATTRIBUTE instance_id STRING\n@ATTRIBUTE repetition NUMERIC\n";
  std::string values_head = head;
  for (const auto& f : features) values_head += "@ATTRIBUTE " + f + " NUMERIC\n";
  writeFileAtomic((dir / "feature_values.arff").string(), values_head + "\n@DATA\n" + fv.str());
  writeFileAtomic((dir / "feature_runstatus.arff").string(),
                  head + "@ATTRIBUTE scene_description {ok, timeout, memout, presolved, crash, other}\n\n@DATA\n" + fs_.str());
  writeFileAtomic((dir / "feature_costs.arff").string(), head + "@ATTRIBUTE scene_description NUMERIC\n\n@DATA\n" + fc.str());
  writeFileAtomic((dir / "cv.arff").string(), "@RELATION CV_" + attribute(scenario_id) +
                                                  "\n\n@ATTRIBUTE instance_id STRING\n@ATTRIBUTE repetition NUMERIC\n"
                                                  "@ATTRIBUTE fold NUMERIC\n\n@DATA\n" + cv.str());
  std::vector<std::string> quoted_algorithms;
  for (const auto& a : algorithms) quoted_algorithms.push_back("'" + a + "'");
  writeFileAtomic((dir / "description.txt").string(),
                  "scenario_id: " + scenario_id + "\nperformance_measures: [" + measure + ", runtime]\n"
                  "maximize: [true, false]\nperformance_type: [solution_quality, runtime]\n"
                  "algorithm_cutoff_time: ?\nalgorithm_cutoff_memory: ?\nfeatures_cutoff_time: ?\n"
                  "features_cutoff_memory: ?\nfeatures_deterministic: " + list(features) +
                  "\nfeatures_stochastic: []\nalgorithms_deterministic: " + list(quoted_algorithms) +
                  "\nalgorithms_stochastic: []\nnumber_of_feature_steps: 1\nfeature_steps:\n  scene_description:\n"
                  "    provides: " + list(features) + "\ndefault_steps: [scene_description]\n");
  AslibSummary s;
  s.algorithms = algorithms.size();
  s.instances = instances.size();
  s.runs = n_runs;
  s.folds = fold_of.size();
  return s;
}

}  // namespace rasor
