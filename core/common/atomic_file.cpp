#include "core/common/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include "core/common/error.h"

namespace rasor {

namespace {

/// errno as text, e.g. "No space left on device".
std::string why(int err) { return std::strerror(err); }

/// Removes the temporary file and throws IoError naming the target: a failed write never
/// leaves a `.part` behind and never reports success.
[[noreturn]] void fail(const std::string& path, const std::string& tmp, int fd, const std::string& what, int err) {
  if (fd >= 0) ::close(fd);
  if (!tmp.empty()) ::unlink(tmp.c_str());
  throw IoError(path, "", what + ": " + why(err));
}

/// Writes all of `text` to `fd`; false with errno set on failure.
bool writeAll(int fd, const std::string& text) {
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    if (n == 0) {
      errno = EIO;
      return false;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return true;
}

/// Opens an unnamed file in the target's folder (O_TMPFILE): a writer killed with SIGKILL while
/// writing leaves nothing behind, since the file gets a name only once it is complete. -1 when
/// the file system does not support it (the named temporary is used then).
int openUnnamed(const std::string& path) {
  auto parent = std::filesystem::path(path).parent_path();
  if (parent.empty()) parent = ".";
  return ::open(parent.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0644);
}

}  // namespace

void writeFileAtomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".part";
  int fd = openUnnamed(path);
  bool unnamed = fd >= 0;
  if (!unnamed) {
    // O_EXCL is not used: a `.part` left by a killed writer is simply replaced.
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  }
  if (fd < 0) {
    const int err = errno;
    std::error_code ec;
    const auto parent = std::filesystem::path(path).parent_path();
    if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
      throw IoError(path, "", "cannot write file: folder " + parent.string() + " does not exist");
    throw IoError(path, "", "cannot write file: " + why(err));
  }
  if (!writeAll(fd, text)) fail(path, unnamed ? "" : tmp, fd, "write failed", errno);
  // Delayed allocation can report ENOSPC / EIO only here: the data must be on disk before the
  // rename makes it visible, or a crash could leave an empty file under the final name.
  if (::fsync(fd) != 0) fail(path, unnamed ? "" : tmp, fd, "cannot flush file to disk", errno);
  if (unnamed) {
    // A new file is linked under its final name at once, so it is never named before it is
    // complete. An existing one is replaced by rename (linkat cannot replace a file), through a
    // `.part` named only for the instant between that link and the rename.
    const std::string self = "/proc/self/fd/" + std::to_string(fd);
    if (::linkat(AT_FDCWD, self.c_str(), AT_FDCWD, path.c_str(), AT_SYMLINK_FOLLOW) == 0) {
      if (::close(fd) != 0) throw IoError(path, "", "cannot close file: " + why(errno));
      return;
    }
    int err = errno;
    if (err == EEXIST) {
      ::unlink(tmp.c_str());  // a `.part` of a writer killed in that instant
      err = ::linkat(AT_FDCWD, self.c_str(), AT_FDCWD, tmp.c_str(), AT_SYMLINK_FOLLOW) == 0 ? 0 : errno;
    }
    if (err != 0) {
      if (err != ENOENT) fail(path, "", fd, "cannot name finished file", err);
      // No /proc: write the named temporary after all.
      ::close(fd);
      fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      if (fd < 0) throw IoError(path, "", "cannot write file: " + why(errno));
      if (!writeAll(fd, text)) fail(path, tmp, fd, "write failed", errno);
      if (::fsync(fd) != 0) fail(path, tmp, fd, "cannot flush file to disk", errno);
    }
  }
  if (::close(fd) != 0) fail(path, tmp, -1, "cannot close file", errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail(path, tmp, -1, "cannot move finished file into place", errno);
}

}  // namespace rasor
