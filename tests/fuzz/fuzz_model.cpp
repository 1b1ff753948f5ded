// libFuzzer harness: recognition model files (.vfh). The checksum makes random mutations fail
// early; the seeds include checksum-valid files and libFuzzer's CMP tracing finds the rest.
#include "core/recognition/model.h"
#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = rasor::fuzz::inputFile(data, size, "model.vfh");
  return rasor::fuzz::expectOnlyRasorErrors([&] { (void)rasor::VfhModel::load(path); });
}
