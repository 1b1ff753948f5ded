#pragma once
// Shared part of RASOR's libFuzzer harnesses (tests/fuzz/fuzz_*.cpp). Every loader takes a
// path, so the input is written to a per-process file with the loader's extension. The oracle:
// a loader may throw rasor::Error (one message naming the file) and nothing else; any other
// exception, crash, sanitizer report, hang or memory blow-up is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>

#include "core/common/error.h"

namespace rasor::fuzz {

/// Writes `data` to a file named `name` in a per-process folder and returns its path.
inline std::string inputFile(const std::uint8_t* data, std::size_t size, const std::string& name) {
  static const std::string dir = [] {
    const char* base = std::getenv("TMPDIR");
    std::string d = std::string(base && *base ? base : "/tmp") + "/rasor-fuzz-" + std::to_string(::getpid());
    std::string cmd = "mkdir -p '" + d + "'";
    if (std::system(cmd.c_str()) != 0) std::abort();
    return d;
  }();
  const std::string path = dir + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) std::abort();
  return path;
}

/// Runs `f`; rasor::Error is the expected way to refuse input, everything else aborts.
template <typename F>
int expectOnlyRasorErrors(F&& f) {
  try {
    f();
  } catch (const rasor::Error& e) {
    const std::string msg = e.what();
    if (msg.find('\n') != std::string::npos) {
      std::fprintf(stderr, "multi-line error message: %s\n", msg.c_str());
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "not a rasor::Error (would be an internal error): %s\n", e.what());
    std::abort();
  }
  return 0;
}

}  // namespace rasor::fuzz
