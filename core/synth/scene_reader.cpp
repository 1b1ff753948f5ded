// Lets core/io's openScene open scene descriptions: io sits below synth and knows only the
// SceneRenderer interface and the reader registered here (core/io/scene.h).
#include <memory>
#include <nlohmann/json.hpp>

#include "core/io/scene.h"
#include "core/synth/virtual_kinect.h"

namespace rasor::synth {

namespace {

class DescriptionRenderer : public SceneRenderer {
 public:
  explicit DescriptionRenderer(std::shared_ptr<const SceneDescription> d) : d_(std::move(d)) {}
  Scan render(int index, std::uint32_t seed) const override { return renderScan(*d_, index, seed); }

 private:
  std::shared_ptr<const SceneDescription> d_;
};

bool readSceneDescription(const nlohmann::json& j, const std::string& path, Scene& s) {
  if (!isSceneDescription(j)) return false;
  const std::shared_ptr<const SceneDescription> d = parseSceneDescription(j, path);
  s.name = sceneName(*d);
  s.group = sceneGroup(*d);
  s.annotation = sceneAnnotation(*d);
  s.seed = sceneSeed(*d);
  s.description = std::make_shared<DescriptionRenderer>(d);
  return true;
}

const bool registered = (registerSceneDescriptionReader(&readSceneDescription), true);

}  // namespace

}  // namespace rasor::synth

/// Keeps this object (and so the registration) in every link of rasor_synth (core/CMakeLists.txt).
extern "C" void rasor_link_scene_description_reader() {}
