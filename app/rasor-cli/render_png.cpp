// rasor-cli render-png: one scan of a scene as a colour PNG (README pictures). Invalid depth is
// drawn black, so the Kinect's shadows and dropouts show. libpng through core/io, so the CLI
// loads no VTK for it.
#include <cmath>
#include <cstdint>
#include <iostream>
#include <vector>

#include "app/rasor-cli/commands.h"
#include "core/common/error.h"
#include "core/io/label_export.h"
#include "core/io/scene.h"

namespace rasor::cli {

void addRenderPngCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("render-png", "Write one scan of a scene (description or folder) as a colour PNG");
  static std::string scene_path, out;
  static int index = 0;
  cmd->add_option("scene", scene_path, "Scene description JSON, scene folder or scan file")->required();
  cmd->add_option("-o,--out", out, "PNG file")->required();
  cmd->add_option("--scan", index, "Scan index")->check(CLI::NonNegativeNumber);
  cmd->callback([] {
    const Scene scene = openScene(scene_path, index + 1);
    if (std::size_t(index) >= scene.scanCount()) throw ParameterError(scene_path, "--scan", "index beyond the scene's scans");
    const Scan s = scene.scan(std::size_t(index));
    if (!s.organized()) throw FormatError(s.source.empty() ? scene_path : s.source, "", "scan is not organized: no image to write");
    const int w = int(s.cloud->width), h = int(s.cloud->height);
    std::vector<std::uint8_t> rgb(std::size_t(w) * std::size_t(h) * 3);
    for (std::size_t i = 0; i < s.cloud->size(); ++i) {
      const PointT& p = (*s.cloud)[i];
      const bool ok = std::isfinite(p.z);
      rgb[3 * i] = ok ? p.r : 0;
      rgb[3 * i + 1] = ok ? p.g : 0;
      rgb[3 * i + 2] = ok ? p.b : 0;
    }
    saveRgbPng(out, rgb, std::uint32_t(w), std::uint32_t(h));
    std::cout << out << ": " << w << "x" << h << " scan " << index << " of " << scene.name << "\n";
  });
}

}  // namespace rasor::cli
