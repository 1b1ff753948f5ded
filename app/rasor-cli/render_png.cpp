// rasor-cli render-png: one scan of a scene as a colour PNG (README pictures). Invalid depth is
// drawn black, so the Kinect's shadows and dropouts show. Uses VTK's PNG writer (core has none).
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>

#include <cmath>
#include <iostream>

#include "app/rasor-cli/commands.h"
#include "core/common/error.h"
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
    vtkNew<vtkImageData> img;
    img->SetDimensions(w, h, 1);
    img->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
    auto* px = static_cast<unsigned char*>(img->GetScalarPointer());
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const PointT& p = (*s.cloud)[std::size_t(v) * std::size_t(w) + std::size_t(u)];
        // VTK images start at the bottom row.
        unsigned char* q = px + 3 * (std::size_t(h - 1 - v) * std::size_t(w) + std::size_t(u));
        const bool ok = std::isfinite(p.z);
        q[0] = ok ? p.r : 0;
        q[1] = ok ? p.g : 0;
        q[2] = ok ? p.b : 0;
      }
    vtkNew<vtkPNGWriter> writer;
    writer->SetFileName(out.c_str());
    writer->SetInputData(img);
    writer->Write();
    if (writer->GetErrorCode() != 0) throw IoError(out, "", "cannot write PNG");
    std::cout << out << ": " << w << "x" << h << " scan " << index << " of " << scene.name << "\n";
  });
}

}  // namespace rasor::cli
