#include "core/common/atomic_file.h"

#include <filesystem>
#include <fstream>

#include "core/common/error.h"

namespace rasor {

void writeFileAtomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".part";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw IoError(path, "", "cannot write file");
    out << text;
    out.flush();
    if (!out) throw IoError(path, "", "write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw IoError(path, "", "cannot move finished file into place: " + ec.message());
}

}  // namespace rasor
