// libFuzzer harness: PCD files (ascii, binary and binary_compressed; seeded with all three).
#include "core/io/scan.h"
#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = rasor::fuzz::inputFile(data, size, "input.pcd");
  return rasor::fuzz::expectOnlyRasorErrors([&] { (void)rasor::loadScan(path); });
}
