// libFuzzer harness: a scene folder's scene.json (name, up vector, annotation, object names,
// scan list), read through openScene like every command does.
#include "core/io/scene.h"
#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = rasor::fuzz::inputFile(data, size, "scene.json");
  return rasor::fuzz::expectOnlyRasorErrors([&] {
    const rasor::Scene s = rasor::openScene(path);
    for (std::size_t i = 0; i < s.scanCount() && i < 4; ++i) (void)s.scanPath(i);
  });
}
