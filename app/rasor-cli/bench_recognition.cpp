// rasor-cli bench-recognition: renders the virtual turntable of the five known objects, trains
// one model on every view and one on the even phi steps only, then reports
//  - time per segment for descriptor + k-NN + confidence against the full model,
//  - top-1 accuracy on the held-out odd phi steps (model of the even steps),
//  - rejection rate of unknown objects (keyboard, mug, bowl) against the full model,
//  - with --negatives DIR: on real scans that contain none of the model's objects (the mOSD learn
//    scans for the default model), the share of each algorithm's object candidates (schema
//    defaults) that get a name, i.e. false recognitions, with and without the colour evidence.
// Rendering dominates the run time (about 0.2-0.4 s per view); --step-deg 6 halves it.
#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/rasor-cli/commands.h"
#include "core/common/error.h"
#include "core/common/timer.h"
#include "core/io/scan.h"
#include "core/recognition/recognizer.h"
#include "core/segmentation/segmenter.h"
#include "core/synth/turntable.h"

namespace rasor::cli {

namespace {
std::vector<float> parseList(const std::string& s, const char* option) {
  std::vector<float> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      out.push_back(std::stof(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw ParameterError(option, item, "is not a number");
    }
  }
  return out;
}

/// CPU time of the calling thread (ms): unlike wall time it does not count the time other
/// processes on a shared machine take the core away.
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

/// False recognitions on scans without any model object: per algorithm (schema defaults) the
/// object candidates, how many got a name with the given parameters and with colour off, and
/// which names.
nlohmann::json falseNames(const std::string& dir, const VfhModel& model, const std::vector<std::string>& algorithms,
                          const RecognitionParams& rp) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw IoError(dir, "", "negatives folder does not exist");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".pcd" || e.path().extension() == ".ply") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw IoError(dir, "", "no scans (.pcd / .ply) in the negatives folder");
  struct Count {
    int candidates = 0, named = 0, named_no_colour = 0;
    std::map<std::string, int> names, names_no_colour;
  };
  std::map<std::string, Count> counts;
  RecognitionParams off = rp;
  off.colour = false;
  std::size_t done = 0;
  for (const auto& f : files) {
    const Scan scan = loadScan(f);
    for (const auto& a : algorithms) {
      const Segmenter& seg = SegmenterRegistry::instance().get(a);
      const auto labels = seg.segment(scan, seg.defaults()).labels;
      Count& c = counts[a];
      const RecognitionParams* both[] = {&rp, &off};
      for (const RecognitionParams* p : both) {
        for (const auto& r : recognizeLabels(*scan.cloud, labels, model, *p)) {
          if (p == &rp) ++c.candidates;
          if (!r.known) continue;
          if (p == &rp) ++c.named, ++c.names[r.name];
          else ++c.named_no_colour, ++c.names_no_colour[r.name];
        }
      }
    }
    std::cerr << "\rbench-recognition: negatives " << ++done << "/" << files.size() << std::flush;
  }
  std::cerr << "\n";
  nlohmann::json out = nlohmann::json::object();
  for (const auto& a : algorithms) {
    const Count& c = counts[a];
    auto share = [&](int n) { return c.candidates ? double(n) / double(c.candidates) : 0.0; };
    out[a] = {{"scans", files.size()},       {"candidates", c.candidates},          {"named", c.named},
              {"named_share", share(c.named)}, {"named_without_colour", c.named_no_colour}, {"named_share_without_colour", share(c.named_no_colour)},
              {"names", c.names},            {"names_without_colour", c.names_no_colour}};
  }
  return out;
}

void printFalseNames(const nlohmann::json& fn, const std::string& dir) {
  std::printf("false recognitions on %s (scans without any model object; schema defaults; target <= 3 %%):\n", dir.c_str());
  for (const auto& [a, c] : fn.items()) {
    std::printf("  %-10s %3d of %3d candidates named = %5.1f %% (without colour %3d = %5.1f %%)", a.c_str(), c["named"].get<int>(),
                c["candidates"].get<int>(), 100 * c["named_share"].get<double>(), c["named_without_colour"].get<int>(),
                100 * c["named_share_without_colour"].get<double>());
    bool first = true;
    for (const auto& [n, k] : c["names"].items()) {
      std::printf("%s%s %d", first ? ": " : ", ", n.c_str(), k.get<int>());
      first = false;
    }
    std::printf("\n");
  }
}

struct Sample {
  Cloud cluster;  ///< the view's object points (kept for timing)
  ClusterDescriptor desc;
  float phi_deg = 0.f, theta_deg = 0.f;  ///< true view angles
};
}  // namespace

void addBenchRecognitionCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("bench-recognition", "Benchmark VFH recognition on the virtual turntable (timing, accuracy, rejection)");
  static std::string known = "PRINGLES,PFANNER,KAFFEEKANNE,KAFFEEMASCHINE,CHOCLAIT-CHIPS", unknown = "KEYBOARD,MUG,BOWL";
  static std::string elevations = "20,25,30,35,40,45";
  static float step = 3.f, unknown_step = 30.f;
  static bool as_json = false;
  static std::string save_model;
  static int timing_descriptors = 3600;
  static bool size_component = false;
  static float min_relative_sigma = TrainOptions{}.min_relative_sigma;
  static RecognitionParams rp;
  static std::string tolerance_table;
  static std::string negatives, negatives_model, algorithms;
  static bool negatives_only = false;
  cmd->add_option("--known", known, "Known objects (comma separated)")->capture_default_str();
  cmd->add_option("--unknown", unknown, "Unknown objects (comma separated)")->capture_default_str();
  cmd->add_option("--step-deg", step, "Turntable step of the known objects (deg)")->capture_default_str();
  cmd->add_option("--unknown-step-deg", unknown_step, "Turntable step of the unknown objects (deg)")->capture_default_str();
  cmd->add_option("--elevations", elevations, "Sensor elevations (deg)")->capture_default_str();
  cmd->add_option("--timing-descriptors", timing_descriptors,
                 "Descriptors of the model the timing runs against; a smaller full model is tiled (its real descriptors repeated) up to this size")
      ->capture_default_str();
  cmd->add_option("--save-model", save_model, "Also write the full model to this file");
  cmd->add_flag("--size-component", size_component, "Fill VFH's size component (default off)");
  cmd->add_option("--min-relative-sigma", min_relative_sigma, "Lower bound of sigma_0 relative to mu_0")->capture_default_str();
  addRecognitionOptions(cmd, rp);
  cmd->add_option("--tolerance-table", tolerance_table, "Also report held-out top-1 and unknown rejection for these size tolerances (comma separated)");
  cmd->add_option("--negatives", negatives, "Folder of real scans that contain none of the model's objects: report the share of object candidates named")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--model", negatives_model, "Model for --negatives (default: the full turntable model this benchmark trains)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--algorithms", algorithms, "Algorithms for --negatives, comma separated (default: all, schema defaults)");
  cmd->add_flag("--negatives-only", negatives_only, "Only the --negatives measure (needs --model; no turntable)");
  cmd->add_flag("--json", as_json, "Print JSON");
  cmd->callback([] {
    Stopwatch total;
    const std::vector<std::string> algs = algorithms.empty() ? SegmenterRegistry::instance().names() : splitNames(algorithms);
    for (const auto& a : algs) SegmenterRegistry::instance().get(a);  // unknown names fail before any work
    if (negatives_only) {
      if (negatives.empty() || negatives_model.empty()) throw ParameterError("bench-recognition", "--negatives-only", "needs --negatives and --model");
      const nlohmann::json fn = falseNames(negatives, VfhModel::load(negatives_model), algs, rp);
      if (as_json)
        std::cout << nlohmann::json{{"negatives", negatives}, {"model", negatives_model}, {"false_names", fn}}.dump(2) << "\n";
      else
        printFalseNames(fn, negatives);
      return;
    }
    synth::TurntableOptions o;
    o.step_deg = step;
    o.elevations_deg = parseList(elevations, "--elevations");
    const auto views = synth::turntableViews(o);
    DescriptorParams dp;
    dp.size_component = size_component;
    std::vector<TrainingView> all, even;
    std::vector<std::pair<std::string, Sample>> held;
    double render_ms = 0;
    std::size_t done = 0;
    const auto objects = splitNames(known);
    for (const auto& obj : objects)
      for (const auto& v : views) {
        Stopwatch sw;
        const Scan s = synth::renderTurntableView(obj, v, o);
        render_ms += sw.ms();
        const auto idx = trainingCluster(s);
        Sample smp;
        smp.desc = describeCluster(*s.cloud, idx, dp);
        std::cerr << "\rbench-recognition: rendered " << ++done << "/" << objects.size() * views.size() << std::flush;
        if (!smp.desc.valid) continue;
        const TrainingView t = TrainingView::of(obj, v.phi_deg, v.theta_deg, smp.desc);
        all.push_back(t);
        if (std::lround(v.phi_deg / step) % 2 == 0) {
          even.push_back(t);
        } else {
          for (int i : idx) smp.cluster.push_back(s.cloud->points[i]);
          smp.phi_deg = v.phi_deg;
          smp.theta_deg = v.theta_deg;
          held.emplace_back(obj, std::move(smp));
        }
      }
    std::cerr << "\n";
    Stopwatch tsw;
    TrainOptions to;
    to.descriptor = dp;
    to.min_relative_sigma = min_relative_sigma;
    const VfhModel full = trainModel(all, to);
    const VfhModel half = trainModel(even, to);
    const double train_ms = tsw.ms();
    if (!save_model.empty()) full.save(save_model);
    // Timing model: k-NN cost grows with the descriptor count, so a reduced turntable is tiled
    // to the size of a full model (5 objects x 720 views by default).
    VfhModel timing = full;
    while (static_cast<int>(timing.size()) < timing_descriptors) {
      const std::size_t n = std::min(full.size(), std::size_t(timing_descriptors) - timing.size());
      timing.views.insert(timing.views.end(), full.views.begin(), full.views.begin() + n);
      timing.histograms.insert(timing.histograms.end(), full.histograms.begin(), full.histograms.begin() + n * kVfhBins);
      if (full.has_colour)
        timing.colours.insert(timing.colours.end(), full.colours.begin(), full.colours.begin() + n * kColourBins);
    }
    timing.buildScanIndex();

    // Held-out accuracy (model of the even steps) and timing (full model, whole pipeline).
    int correct = 0, rejected_known = 0;
    std::vector<double> times, times_small, cpu_small, theta_err;
    std::map<std::string, std::vector<double>> pose_err, pose_err_180;
    std::vector<int> all_idx;
    for (const auto& [obj, smp] : held) {
      const Recognition r = recognizeDescriptor(half, smp.desc, rp);
      correct += r.known && r.name == obj;
      if (r.known && r.name == obj) {
        // Coarse pose: the matched view's rotation against the true one. Symmetric objects (the
        // cylinders) have no defined phi, so the error is reported per object.
        float d = std::fmod(std::fabs(r.phi_deg - smp.phi_deg), 360.f);
        d = std::min(d, 360.f - d);
        pose_err[obj].push_back(d);
        // VFH sees geometry only: a box is the same box turned by 180 deg.
        pose_err_180[obj].push_back(std::min(d, 180.f - d));
        theta_err.push_back(std::fabs(r.theta_deg - smp.theta_deg));
      }
      rejected_known += !r.known;
      all_idx.resize(smp.cluster.size());
      for (std::size_t i = 0; i < all_idx.size(); ++i) all_idx[i] = int(i);
      Stopwatch sw;
      const double cpu0 = threadCpuMs();
      const ClusterDescriptor d = describeCluster(smp.cluster, all_idx, timing.descriptor);
      const Recognition rf = recognizeDescriptor(timing, d, rp);
      const double ms = sw.ms(), cpu = threadCpuMs() - cpu0;
      (void)rf;
      times.push_back(ms);
      if (d.voxels >= 300 && d.voxels <= 500) times_small.push_back(ms), cpu_small.push_back(cpu);
    }

    // Unknown objects against the full model.
    synth::TurntableOptions ou = o;
    ou.step_deg = unknown_step;
    int rejected = 0, unknown_total = 0;
    std::vector<std::pair<std::string, ClusterDescriptor>> unknown_desc;
    for (const auto& obj : splitNames(unknown))
      for (const auto& v : synth::turntableViews(ou)) {
        const Scan s = synth::renderTurntableView(obj, v, ou);
        const ClusterDescriptor d = describeCluster(*s.cloud, trainingCluster(s), dp);
        if (!d.valid) continue;
        rejected += !recognizeDescriptor(full, d, rp).known;
        ++unknown_total;
        unknown_desc.emplace_back(obj, d);
      }
    // The same without the colour evidence (what recognition did before it).
    int correct_nc = 0, rejected_nc = 0;
    {
      RecognitionParams p = rp;
      p.colour = false;
      for (const auto& [obj, smp] : held) {
        const Recognition r = recognizeDescriptor(half, smp.desc, p);
        correct_nc += r.known && r.name == obj;
      }
      for (const auto& [obj, d] : unknown_desc) rejected_nc += !recognizeDescriptor(full, d, p).known;
    }
    // The trade-off of the size check: accuracy and rejection over a range of tolerances.
    nlohmann::json table = nlohmann::json::array();
    for (const float tol : tolerance_table.empty() ? std::vector<float>{} : parseList(tolerance_table, "--tolerance-table")) {
      RecognitionParams p = rp;
      p.size_tolerance = tol;
      int ok = 0, rej = 0;
      for (const auto& [obj, smp] : held) {
        const Recognition r = recognizeDescriptor(half, smp.desc, p);
        ok += r.known && r.name == obj;
      }
      std::map<std::string, std::pair<int, int>> per_object;
      for (const auto& [obj, d] : unknown_desc) {
        const bool rj = !recognizeDescriptor(full, d, p).known;
        rej += rj;
        per_object[obj].first += rj;
        per_object[obj].second += 1;
      }
      nlohmann::json po = nlohmann::json::object();
      for (const auto& [obj, c] : per_object) po[obj] = double(c.first) / double(c.second);
      table.push_back({{"size_tolerance", tol},
                       {"heldout_top1", held.empty() ? 0.0 : double(ok) / double(held.size())},
                       {"unknown_rejection", unknown_desc.empty() ? 0.0 : double(rej) / double(unknown_desc.size())},
                       {"unknown_rejection_per_object", po}});
    }
    // Medians: on a shared machine a few preempted runs would dominate a mean.
    auto median = [](std::vector<double> v) {
      if (v.empty()) return 0.0;
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    };
    double t_sum = 0;
    for (double t : times) t_sum += t;
    const double acc = held.empty() ? 0.0 : double(correct) / double(held.size());
    const double rej = unknown_total ? double(rejected) / double(unknown_total) : 0.0;
    nlohmann::json pose = nlohmann::json::object(), pose180 = nlohmann::json::object();
    for (const auto& [obj, e] : pose_err) pose[obj] = median(e);
    for (const auto& [obj, e] : pose_err_180) pose180[obj] = median(e);
    nlohmann::json j = {{"model_descriptors", full.size()},
                        {"heldout_phi_error_deg_median", pose},
                        {"heldout_phi_error_mod180_deg_median", pose180},
                        {"timing_model_descriptors", timing.size()},
                        {"heldout_model_descriptors", half.size()},
                        {"render_ms_per_view", done ? render_ms / double(done) : 0.0},
                        {"train_ms", train_ms},
                        {"ms_per_segment_mean", times.empty() ? 0.0 : t_sum / double(times.size())},
                        {"ms_per_segment_median", median(times)},
                        {"ms_per_segment_300_500_voxels_median", median(times_small)},
                        {"cpu_ms_per_segment_300_500_voxels_median", median(cpu_small)},
                        {"segments_300_500_voxels", times_small.size()},
                        {"heldout_views", held.size()},
                        {"heldout_top1", acc},
                        {"heldout_rejected", rejected_known},
                        {"heldout_theta_error_deg_median", median(theta_err)},
                        {"unknown_views", unknown_total},
                        {"unknown_rejection", rej},
                        {"size_component", size_component},
                        {"size_tolerance", rp.size_tolerance},
                        {"colour", rp.colour},
                        {"heldout_top1_without_colour", held.empty() ? 0.0 : double(correct_nc) / double(held.size())},
                        {"unknown_rejection_without_colour", unknown_total ? double(rejected_nc) / double(unknown_total) : 0.0},
                        {"tolerance_table", table},
                        {"total_s", total.ms() / 1000.0}};
    if (!negatives.empty()) {
      j["negatives"] = negatives;
      j["negatives_model"] = negatives_model.empty() ? "(turntable model)" : negatives_model;
      j["false_names"] = falseNames(negatives, negatives_model.empty() ? full : VfhModel::load(negatives_model), algs, rp);
    }
    j["total_s"] = total.ms() / 1000.0;
    if (as_json) {
      std::cout << j.dump(2) << "\n";
      return;
    }
    std::printf("model: %zu descriptors (%zu objects, size component %s); held-out model %zu; training %.0f ms; render %.0f ms/view\n", full.size(),
                full.objects.size(), size_component ? "on" : "off", half.size(), train_ms, j["render_ms_per_view"].get<double>());
    std::printf("timing model: %zu descriptors%s\n", timing.size(), timing.size() > full.size() ? " (full model tiled)" : "");
    std::printf("time per segment (descriptor + %d-NN + confidence): median %.3f ms, mean %.3f ms; median %.3f ms for %zu segments of 300-500 voxels (target <= 2 ms)\n",
                rp.k, j["ms_per_segment_median"].get<double>(), j["ms_per_segment_mean"].get<double>(),
                j["ms_per_segment_300_500_voxels_median"].get<double>(), times_small.size());
    std::printf("  thread CPU time, median for 300-500 voxels: %.3f ms\n", j["cpu_ms_per_segment_300_500_voxels_median"].get<double>());
    std::printf("held-out top-1: %d / %zu = %.1f %% (%d rejected) (target >= 95 %%)\n", correct, held.size(), 100 * acc, rejected_known);
    std::printf("  coarse pose of correct matches: median elevation error %.1f deg; median rotation error", median(theta_err));
    for (const auto& [obj, e] : pose_err) std::printf(" %s %.0f deg", obj.c_str(), median(e));
    std::printf("; modulo 180 deg");
    for (const auto& [obj, e] : pose_err_180) std::printf(" %s %.0f", obj.c_str(), median(e));
    std::printf(" (training step %.0f deg)\n", 2 * step);
    std::printf("unknown rejected: %d / %d = %.1f %% (target >= 90 %%), size tolerance %.2f, colour %s\n", rejected, unknown_total, 100 * rej,
                rp.size_tolerance, rp.colour ? "on" : "off");
    std::printf("  without colour: held-out top-1 %.1f %%, unknown rejected %.1f %%\n", 100 * j["heldout_top1_without_colour"].get<double>(),
                100 * j["unknown_rejection_without_colour"].get<double>());
    for (const auto& t : table) {
      std::printf("  size tolerance %.2f: held-out top-1 %.1f %%, unknown rejected %.1f %% (", t["size_tolerance"].get<double>(),
                  100 * t["heldout_top1"].get<double>(), 100 * t["unknown_rejection"].get<double>());
      bool first = true;
      for (const auto& [obj, r] : t["unknown_rejection_per_object"].items()) {
        std::printf("%s%s %.0f %%", first ? "" : ", ", obj.c_str(), 100 * r.get<double>());
        first = false;
      }
      std::printf(")\n");
    }
    if (j.contains("false_names")) printFalseNames(j["false_names"], negatives);
  });
}

}  // namespace rasor::cli
