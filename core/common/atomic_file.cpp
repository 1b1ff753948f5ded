#include "core/common/atomic_file.h"

#include <filesystem>
#include <fstream>

#include "core/common/error.h"

namespace rasor {

void writeAtomically(const std::string& path, const std::function<bool(const std::string& tmp)>& write) {
  const std::string tmp = path + ".part";
  bool ok = false;
  try {
    ok = write(tmp);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  if (!ok) {
    std::filesystem::remove(tmp, ec);
    throw IoError(path, "", "cannot write file");
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw IoError(path, "", "cannot move finished file into place: " + ec.message());
  }
}

void writeFileAtomic(const std::string& path, const std::string& text) {
  writeAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError(path, "", "cannot write file");
    out << text;
    out.flush();
    if (!out) throw IoError(path, "", "write failed");
    return true;
  });
}

}  // namespace rasor
