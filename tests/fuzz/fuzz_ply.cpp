// libFuzzer harness: PLY files (ascii and binary).
#include "core/io/scan.h"
#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = rasor::fuzz::inputFile(data, size, "input.ply");
  return rasor::fuzz::expectOnlyRasorErrors([&] { (void)rasor::loadScan(path); });
}
