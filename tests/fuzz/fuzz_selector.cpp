// libFuzzer harness: selector files; a loaded selector must also choose without reading out of
// bounds for a scene description of this build's length.
#include "core/selection/selector.h"
#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = rasor::fuzz::inputFile(data, size, "selector.json");
  return rasor::fuzz::expectOnlyRasorErrors([&] {
    const auto sel = rasor::AlgorithmSelector::load(path);
    rasor::SceneFeatures f;
    f.values.assign(rasor::SceneFeatures::names().size(), 0.5);
    (void)sel.choose(f);
  });
}
