#pragma once
/// Segmentation results in the formats other tools read: PLY with per-vertex label fields
/// (CloudCompare, MeshLab, Open3D) and a 16-bit label image (UOIS / mOSD style ground-truth PNGs).
#include <cstdint>
#include <string>
#include <vector>

#include "core/io/scan.h"

namespace rasor {

/// Writes binary little-endian PLY: x y z (float), red green blue alpha (uchar) and every
/// LabelField as a uint vertex property; NaN points stay (organized row-major order, so the
/// vertex index is the pixel index). Atomic; IoError naming the file.
void saveLabelledPly(const std::string& path, const Cloud& cloud, const std::vector<LabelField>& fields);

/// Writes `labels` (one per pixel of an organized `width` x `height` cloud, row-major) as a
/// 16-bit grayscale PNG whose pixel values are the label ids (0 = none). Atomic; Error when the
/// cloud is not organized or an id exceeds 65535; IoError naming the file.
void saveLabelPng(const std::string& path, const std::vector<std::uint32_t>& labels, std::uint32_t width,
                  std::uint32_t height);

/// Writes an 8-bit RGB image (`rgb` row-major from the top row, 3 bytes per pixel) as PNG.
/// Atomic; Error when the size does not match; IoError naming the file.
void saveRgbPng(const std::string& path, const std::vector<std::uint8_t>& rgb, std::uint32_t width, std::uint32_t height);

}  // namespace rasor
