#include "core/io/label_export.h"

#include <png.h>

#include <cstring>

#include "core/common/atomic_file.h"
#include "core/common/error.h"

namespace rasor {

namespace {

template <typename T>
void put(std::string& out, T v) {
  // PLY binary_little_endian: the in-memory layout of x86-64 / arm64.
  static_assert(sizeof(T) <= 4, "PLY scalar");
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

/// Encodes with libpng's simplified API into memory, then writes atomically: a failed encode
/// leaves no half-written file.
void writePng(const std::string& path, const void* pixels, std::uint32_t width, std::uint32_t height, std::uint32_t format) {
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  image.width = width;
  image.height = height;
  image.format = format;
  png_alloc_size_t size = 0;
  if (!png_image_write_get_memory_size(image, size, 0, pixels, 0, nullptr))
    throw IoError(path, "", std::string("PNG encoding failed: ") + image.message);
  std::string bytes(size, '\0');
  if (!png_image_write_to_memory(&image, bytes.data(), &size, 0, pixels, 0, nullptr))
    throw IoError(path, "", std::string("PNG encoding failed: ") + image.message);
  bytes.resize(size);
  writeFileAtomic(path, bytes);
}

}  // namespace

void saveLabelledPly(const std::string& path, const Cloud& cloud, const std::vector<LabelField>& fields) {
  for (const auto& f : fields)
    if (!f.values || f.values->size() != cloud.size())
      throw Error(path, f.name, "field has " + std::to_string(f.values ? f.values->size() : 0) + " values for " +
                                    std::to_string(cloud.size()) + " points");
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment written by RASOR";
  if (cloud.height > 1)
    out += "; organized " + std::to_string(cloud.width) + "x" + std::to_string(cloud.height) + ", vertex index = pixel";
  out += "\nelement vertex " + std::to_string(cloud.size()) +
         "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
         "property uchar blue\nproperty uchar alpha\n";
  for (const auto& f : fields) out += "property uint " + f.name + "\n";
  out += "end_header\n";
  out.reserve(out.size() + cloud.size() * (16 + 4 * fields.size()));
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud.points[i];
    put(out, p.x);
    put(out, p.y);
    put(out, p.z);
    put(out, p.r);
    put(out, p.g);
    put(out, p.b);
    put(out, p.a);
    for (const auto& f : fields) put(out, (*f.values)[i]);
  }
  writeFileAtomic(path, out);
}

void saveLabelPng(const std::string& path, const std::vector<std::uint32_t>& labels, std::uint32_t width,
                  std::uint32_t height) {
  if (height <= 1 || static_cast<std::size_t>(width) * height != labels.size())
    throw Error(path, "", "a label image needs an organized cloud (got " + std::to_string(width) + "x" +
                              std::to_string(height) + " for " + std::to_string(labels.size()) + " labels)");
  std::vector<std::uint16_t> pixels(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] > 65535) throw Error(path, "", "label " + std::to_string(labels[i]) + " does not fit 16 bits");
    pixels[i] = static_cast<std::uint16_t>(labels[i]);
  }
  writePng(path, pixels.data(), width, height, PNG_FORMAT_LINEAR_Y);  // 16-bit gray, stored as is
}

void saveRgbPng(const std::string& path, const std::vector<std::uint8_t>& rgb, std::uint32_t width, std::uint32_t height) {
  if (width == 0 || height == 0 || static_cast<std::size_t>(width) * height * 3 != rgb.size())
    throw Error(path, "", "an RGB image of " + std::to_string(width) + "x" + std::to_string(height) + " needs " +
                              std::to_string(static_cast<std::size_t>(width) * height * 3) + " bytes, got " + std::to_string(rgb.size()));
  writePng(path, rgb.data(), width, height, PNG_FORMAT_RGB);
}

}  // namespace rasor
