#include "core/common/input_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/common/error.h"

namespace fs = std::filesystem;

namespace rasor {

std::uintmax_t requireRegularFile(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec) {
    if (ec == std::errc::no_such_file_or_directory) throw IoError(path, "", "file does not exist");
    if (ec == std::errc::too_many_symbolic_link_levels) throw IoError(path, "", "symbolic link loop");
    throw IoError(path, "", "cannot access file: " + ec.message());
  }
  switch (st.type()) {
    case fs::file_type::regular: break;
    case fs::file_type::not_found: throw IoError(path, "", "file does not exist");
    case fs::file_type::directory: throw IoError(path, "", "is a folder, expected a file");
    case fs::file_type::fifo: throw IoError(path, "", "is a FIFO (named pipe), expected a regular file");
    case fs::file_type::socket: throw IoError(path, "", "is a socket, expected a regular file");
    case fs::file_type::block:
    case fs::file_type::character: throw IoError(path, "", "is a device, expected a regular file");
    default: throw IoError(path, "", "is not a regular file");
  }
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw IoError(path, "", "cannot read file size: " + ec.message());
  return size;
}

std::string readFileLimited(const std::string& path, std::uintmax_t max_bytes) {
  const std::uintmax_t size = requireRegularFile(path);
  if (size > max_bytes)
    throw FormatError(path, "", "file is " + std::to_string(size) + " bytes, more than the " + std::to_string(max_bytes) + " this reader accepts");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "", std::string("cannot open file: ") + std::strerror(errno));
  std::string text(static_cast<std::size_t>(size), '\0');
  if (size && !in.read(text.data(), static_cast<std::streamsize>(size)))
    throw IoError(path, "", "cannot read file");
  return text;
}

}  // namespace rasor
