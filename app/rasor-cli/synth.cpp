// rasor-cli synth: render a scene description with the virtual Kinect into a scene folder.
#include <unistd.h>
#include <cstdio>
#include <algorithm>
#include <iostream>
#include <vector>

#include "app/rasor-cli/commands.h"
#include "core/common/error.h"
#include "core/common/timer.h"
#include "core/io/scene.h"

namespace rasor::cli {

void addSynthCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("synth", "Render a scene description into a scene folder (scene.json + PCDs)");
  static std::string description, out;
  static int scans = 10;
  static long long seed = -1;
  static bool time_only = false;
  cmd->add_option("scene", description, "Scene description JSON (scenes/<group>/<scene>.json)")->required();
  cmd->add_option("-o,--out", out, "Output folder")->required();
  cmd->add_option("-n,--scans", scans, "Number of scans")->check(CLI::Range(1, 100000));
  cmd->add_option("--seed", seed, "Seed (default: the description's)")->check(CLI::Range(0LL, 4294967295LL));
  cmd->add_flag("--time-only", time_only,
                "Benchmark: render the scans without writing them and print the median render time per scan");
  cmd->callback([] {
    Scene scene = openScene(description, scans);
    if (!scene.description) throw FormatError(description, "camera", "not a scene description");
    if (seed >= 0) scene.seed = static_cast<std::uint32_t>(seed);
    if (time_only) {
      std::vector<double> ms;
      for (std::size_t i = 0; i < scene.scanCount(); ++i) {
        Stopwatch one;
        const Scan s = scene.scan(i);
        ms.push_back(one.ms());
        if (s.size() == 0) throw FormatError(description, "camera", "rendered an empty scan");
      }
      std::sort(ms.begin(), ms.end());
      std::cout << scene.name << ": " << ms.size() << " scans rendered, median " << ms[ms.size() / 2] << " ms, min "
                << ms.front() << " ms per 640x480 scan (not written)\n";
      return;
    }
    Stopwatch sw;
    // Progress only on a terminal: a log keeps one line per failure.
    static const bool tty = isatty(fileno(stderr));
    writeScene(scene, out, [](std::size_t i, std::size_t n) {
      if (tty) std::cerr << "\rsynth: " << i << "/" << n << (i == n ? "\n" : "") << std::flush;
    });
    const double ms = sw.ms();
    std::cout << out << ": " << scans << " scans of " << scene.name << " in " << static_cast<int>(ms) << " ms ("
              << static_cast<int>(ms / scans) << " ms per scan, rendering and writing)\n";
  });
}

}  // namespace rasor::cli
