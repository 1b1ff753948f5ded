// libFuzzer harness: parameter-set files (any algorithm the file names).
#include "core/segmentation/segmenter.h"
#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = rasor::fuzz::inputFile(data, size, "params.json");
  return rasor::fuzz::expectOnlyRasorErrors([&] { (void)rasor::loadParameterSetFile(path); });
}
