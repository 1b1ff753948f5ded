// libFuzzer harness: virtual-Kinect scene descriptions (parsing and validation; rendering is
// covered by the unit tests, it takes ~100 ms per scan).
#include "core/synth/virtual_kinect.h"
#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = rasor::fuzz::inputFile(data, size, "scene-description.json");
  return rasor::fuzz::expectOnlyRasorErrors([&] { (void)rasor::synth::loadSceneDescription(path); });
}
