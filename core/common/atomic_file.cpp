#include "core/common/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/common/error.h"

namespace rasor {

namespace {

/// errno as text, e.g. "No space left on device".
std::string why(int err) { return std::strerror(err); }

/// Removes the temporary file and throws IoError naming the target: a failed write never
/// leaves a `.part` behind and never reports success.
[[noreturn]] void fail(const std::string& path, const std::string& tmp, int fd, const std::string& what, int err) {
  if (fd >= 0) ::close(fd);
  ::unlink(tmp.c_str());
  throw IoError(path, "", what + ": " + why(err));
}

}  // namespace

void writeFileAtomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".part";
  // O_EXCL is not used: a `.part` left by a killed writer is simply replaced.
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    std::error_code ec;
    const auto parent = std::filesystem::path(path).parent_path();
    if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
      throw IoError(path, "", "cannot write file: folder " + parent.string() + " does not exist");
    throw IoError(path, "", "cannot write file: " + why(err));
  }
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(path, tmp, fd, "write failed", errno);
    }
    if (n == 0) fail(path, tmp, fd, "write failed", EIO);
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  // Delayed allocation can report ENOSPC / EIO only here: the data must be on disk before the
  // rename makes it visible, or a crash could leave an empty file under the final name.
  if (::fsync(fd) != 0) fail(path, tmp, fd, "cannot flush file to disk", errno);
  if (::close(fd) != 0) fail(path, tmp, -1, "cannot close file", errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail(path, tmp, -1, "cannot move finished file into place", errno);
}

}  // namespace rasor
