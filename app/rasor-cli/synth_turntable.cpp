// rasor-cli synth-turntable: labelled views of one object model on the virtual turntable.
#include <iostream>
#include <sstream>

#include "app/rasor-cli/commands.h"
#include "core/common/error.h"
#include "core/synth/turntable.h"

namespace rasor::cli {

void addSynthTurntableCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("synth-turntable", "Render turntable views of an object model (PCDs + views.json)");
  static std::string object, out, elevations = "20,25,30,35,40,45";
  static synth::TurntableOptions opt;
  static long long seed = 1;
  cmd->add_option("object", object, "Object model name (resources/objects/NAME.json) or model file")->required();
  cmd->add_option("-o,--out", out, "Output folder")->required();
  cmd->add_option("--step-deg", opt.step_deg, "Rotation step (deg), must divide 360")->capture_default_str();
  cmd->add_option("--elevations", elevations, "Sensor elevations (deg), comma separated")->capture_default_str();
  cmd->add_option("--distance", opt.distance, "Sensor distance to the turntable centre (m)")->capture_default_str();
  cmd->add_option("--seed", seed, "Noise seed")->check(CLI::Range(0LL, 4294967295LL))->capture_default_str();
  cmd->callback([] {
    opt.seed = static_cast<std::uint32_t>(seed);
    opt.elevations_deg.clear();
    std::stringstream ss(elevations);
    std::string item;
    while (std::getline(ss, item, ',')) {
      try {
        std::size_t used = 0;
        opt.elevations_deg.push_back(std::stof(item, &used));
        if (used != item.size()) throw std::invalid_argument(item);
      } catch (const std::exception&) {
        throw ParameterError("--elevations", item, "is not a number");
      }
    }
    const auto views = synth::writeTurntable(object, out, opt, [](std::size_t i, std::size_t n) { std::cerr << "\rsynth-turntable: " << i << "/" << n << std::flush; });
    std::cerr << "\n";
    std::cout << out << ": " << views.size() << " views of " << object << "\n";
  });
}

}  // namespace rasor::cli
