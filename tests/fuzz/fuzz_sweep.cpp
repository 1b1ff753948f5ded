// libFuzzer harness: sweep (experiment) definitions, including the grid expansion.
#include "core/experiments/definition.h"
#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = rasor::fuzz::inputFile(data, size, "sweep.json");
  return rasor::fuzz::expectOnlyRasorErrors([&] {
    const auto def = rasor::loadExperimentDefinition(path);
    if (def.gridSize() <= 1000) (void)rasor::expandGrid(def);
  });
}
