#include "core/io/scan.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/common/atomic_file.h"
#include "core/common/strings.h"
#include "core/common/error.h"

namespace fs = std::filesystem;

namespace rasor {

std::size_t Scan::validCount() const {
  std::size_t n = 0;
  for (const auto& p : cloud->points)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) ++n;
  return n;
}

std::vector<std::uint32_t> Scan::groundTruthObjects() const {
  std::vector<std::uint32_t> ids(gt_labels.size());
  for (std::size_t i = 0; i < gt_labels.size(); ++i) ids[i] = objectIdFromLabel(gt_labels[i]);
  return ids;
}

namespace {

std::vector<std::string> tokens(const std::string& line) {
  std::istringstream is(line);
  std::vector<std::string> out;
  std::string t;
  while (is >> t) out.push_back(t);
  return out;
}

long long toInt(const std::string& path, const std::string& field, const std::string& s) {
  try {
    std::size_t used = 0;
    const long long v = std::stoll(s, &used);
    if (used != s.size()) throw std::invalid_argument(s);
    return v;
  } catch (const std::exception&) {
    throw FormatError(path, field, "'" + s + "' is not an integer");
  }
}

/// Checks a PCD header against the bytes that follow it, so PCL never reads past the end of a
/// truncated file or trusts a lying POINTS count.
void validatePcd(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "", "cannot open file");
  in.seekg(0, std::ios::end);
  const auto file_size = static_cast<long long>(in.tellg());
  in.seekg(0);
  if (file_size == 0) throw FormatError(path, "", "file is empty");

  std::vector<std::string> fields, types;
  std::vector<long long> sizes, counts;
  long long width = -1, height = -1, points = -1;
  std::string data;
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) {
    if (++lines > 64) throw FormatError(path, "header", "no DATA line in the first 64 lines: not a PCD file");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    auto t = tokens(line);
    if (t.empty()) continue;
    const std::string key = t[0];
    t.erase(t.begin());
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS") fields = t;
    else if (key == "TYPE") types = t;
    else if (key == "SIZE") for (auto& s : t) sizes.push_back(toInt(path, "SIZE", s));
    else if (key == "COUNT") for (auto& s : t) counts.push_back(toInt(path, "COUNT", s));
    else if (key == "WIDTH" && t.size() == 1) width = toInt(path, "WIDTH", t[0]);
    else if (key == "HEIGHT" && t.size() == 1) height = toInt(path, "HEIGHT", t[0]);
    else if (key == "POINTS" && t.size() == 1) points = toInt(path, "POINTS", t[0]);
    else if (key == "DATA" && t.size() == 1) { data = t[0]; break; }
    else throw FormatError(path, "header", "unexpected header line '" + line.substr(0, 60) + "'");
  }
  if (data.empty()) throw FormatError(path, "DATA", "header has no DATA line: not a PCD file or truncated header");
  if (fields.empty()) throw FormatError(path, "FIELDS", "header has no FIELDS");
  if (sizes.size() != fields.size()) throw FormatError(path, "SIZE", "SIZE has " + std::to_string(sizes.size()) + " entries for " + std::to_string(fields.size()) + " FIELDS");
  if (types.size() != fields.size()) throw FormatError(path, "TYPE", "TYPE has " + std::to_string(types.size()) + " entries for " + std::to_string(fields.size()) + " FIELDS");
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (counts.size() != fields.size()) throw FormatError(path, "COUNT", "COUNT has " + std::to_string(counts.size()) + " entries for " + std::to_string(fields.size()) + " FIELDS");
  if (width < 0 || height < 0) throw FormatError(path, width < 0 ? "WIDTH" : "HEIGHT", "missing or negative");
  if (points < 0) points = width * height;
  if (points != width * height)
    throw FormatError(path, "POINTS", "POINTS " + std::to_string(points) + " disagrees with WIDTH x HEIGHT = " +
                                          std::to_string(width) + " x " + std::to_string(height));
  long long point_size = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (sizes[i] != 1 && sizes[i] != 2 && sizes[i] != 4 && sizes[i] != 8)
      throw FormatError(path, "SIZE", "field '" + fields[i] + "' has unsupported size " + std::to_string(sizes[i]));
    if (counts[i] < 1) throw FormatError(path, "COUNT", "field '" + fields[i] + "' has count < 1");
    point_size += sizes[i] * counts[i];
  }
  auto has = [&](const char* f) { return std::find(fields.begin(), fields.end(), f) != fields.end(); };
  if (!has("x") || !has("y") || !has("z")) throw FormatError(path, "FIELDS", "needs fields x, y and z");

  const long long header_end = static_cast<long long>(in.tellg());
  const long long remaining = file_size - header_end;
  if (data == "binary") {
    if (remaining < points * point_size)
      throw FormatError(path, "DATA", "truncated: binary data holds " + std::to_string(remaining / std::max(1LL, point_size)) +
                                          " of " + std::to_string(points) + " points");
  } else if (data == "binary_compressed") {
    std::uint32_t sz[2] = {0, 0};
    if (remaining < 8 || !in.read(reinterpret_cast<char*>(sz), 8)) throw FormatError(path, "DATA", "truncated: compressed block header missing");
    if (static_cast<long long>(sz[1]) != points * point_size)
      throw FormatError(path, "POINTS", "header promises " + std::to_string(points) + " points but the compressed block holds " +
                                            std::to_string(sz[1] / std::max(1LL, point_size)));
    if (remaining - 8 < static_cast<long long>(sz[0]))
      throw FormatError(path, "DATA", "truncated: compressed block has " + std::to_string(remaining - 8) + " of " + std::to_string(sz[0]) + " bytes");
  } else if (data == "ascii") {
    long long rows = 0;
    const std::size_t ntok = [&] { long long n = 0; for (auto c : counts) n += c; return static_cast<std::size_t>(n); }();
    while (std::getline(in, line)) {
      auto t = tokens(line);
      if (t.empty()) continue;
      if (t.size() != ntok)
        throw FormatError(path, "DATA", "row " + std::to_string(rows + 1) + " has " + std::to_string(t.size()) + " values, expected " + std::to_string(ntok));
      ++rows;
    }
    if (rows < points) throw FormatError(path, "DATA", "truncated: " + std::to_string(rows) + " of " + std::to_string(points) + " points");
  } else {
    throw FormatError(path, "DATA", "unknown encoding '" + data + "'");
  }
}

/// Checks a PLY header against the data that follows (vertex element only).
void validatePly(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "", "cannot open file");
  in.seekg(0, std::ios::end);
  const auto file_size = static_cast<long long>(in.tellg());
  in.seekg(0);
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0) throw FormatError(path, "header", "missing 'ply' magic: not a PLY file");
  std::string format;
  long long vertices = -1, vertex_size = 0;
  bool in_vertex = false, others_after = false, has_x = false;
  int lines = 0;
  auto type_size = [&](const std::string& t) -> long long {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
    if (t == "double" || t == "float64") return 8;
    throw FormatError(path, "property", "unknown type '" + t + "'");
  };
  bool ended = false;
  while (std::getline(in, line)) {
    if (++lines > 200) break;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    auto t = tokens(line);
    if (t.empty()) continue;
    if (t[0] == "format" && t.size() >= 2) format = t[1];
    else if (t[0] == "element" && t.size() == 3) {
      in_vertex = t[1] == "vertex";
      if (in_vertex) vertices = toInt(path, "element vertex", t[2]);
      else if (vertices >= 0) others_after = true;
    } else if (t[0] == "property" && in_vertex) {
      if (t.size() >= 2 && t[1] == "list") throw FormatError(path, "property", "list properties on vertices are not supported");
      if (t.size() < 3) throw FormatError(path, "property", "malformed line '" + line + "'");
      vertex_size += type_size(t[1]);
      if (t[2] == "x") has_x = true;
    } else if (t[0] == "end_header") { ended = true; break; }
  }
  if (!ended) throw FormatError(path, "header", "no end_header: truncated or not a PLY file");
  if (vertices < 0) throw FormatError(path, "element vertex", "missing");
  if (!has_x) throw FormatError(path, "property", "vertices need x, y and z");
  const long long remaining = file_size - static_cast<long long>(in.tellg());
  if (format == "binary_little_endian" || format == "binary_big_endian") {
    if (remaining < vertices * vertex_size)
      throw FormatError(path, "element vertex", "truncated: data holds " + std::to_string(remaining / std::max(1LL, vertex_size)) + " of " + std::to_string(vertices) + " vertices");
  } else if (format == "ascii") {
    if (!others_after) {
      long long rows = 0;
      while (std::getline(in, line)) if (!tokens(line).empty()) ++rows;
      if (rows < vertices) throw FormatError(path, "element vertex", "truncated: " + std::to_string(rows) + " of " + std::to_string(vertices) + " vertices");
    }
  } else {
    throw FormatError(path, "format", "unknown PLY format '" + format + "'");
  }
}

}  // namespace

Scan loadScan(const std::string& path) {
  if (!fs::exists(path)) throw IoError(path, "", "file does not exist");
  if (fs::is_directory(path)) throw IoError(path, "", "is a folder, expected a .pcd or .ply file");
  const std::string ext = lower(fs::path(path).extension().string());
  pcl::PCLPointCloud2 blob;
  if (ext == ".pcd") {
    validatePcd(path);
    pcl::PCDReader reader;
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    int version = 0;
    if (reader.read(path, blob, origin, orientation, version) < 0) throw FormatError(path, "", "PCL could not parse the file");
  } else if (ext == ".ply") {
    validatePly(path);
    pcl::PLYReader reader;
    if (reader.read(path, blob) < 0) throw FormatError(path, "", "PCL could not parse the file");
  } else {
    throw FormatError(path, "", "unsupported extension '" + ext + "' (expected .pcd or .ply)");
  }
  if (blob.width * blob.height == 0) throw FormatError(path, "POINTS", "cloud has no points");
  if (static_cast<std::size_t>(blob.row_step) * blob.height > blob.data.size())
    throw FormatError(path, "DATA", "data block shorter than the header declares");

  Scan scan;
  scan.source = path;
  bool has_colour = false;
  for (const auto& f : blob.fields) {
    has_colour |= (f.name == "rgb" || f.name == "rgba");
    scan.fields.push_back(f.name);
  }
  pcl::fromPCLPointCloud2(blob, *scan.cloud);
  if (!has_colour)  // no colour: mid grey so colour-based algorithms degrade gracefully
    for (auto& p : scan.cloud->points) { p.r = p.g = p.b = 128; p.a = 255; }
  for (const auto& f : blob.fields) {
    if (f.name != "label") continue;
    if (f.count != 1 || (f.datatype != pcl::PCLPointField::UINT32 && f.datatype != pcl::PCLPointField::INT32 &&
                         f.datatype != pcl::PCLPointField::UINT16 && f.datatype != pcl::PCLPointField::FLOAT32))
      throw FormatError(path, "label", "label field must be one 32-bit integer per point");
    const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
    scan.gt_labels.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto* ptr = blob.data.data() + (i / blob.width) * blob.row_step + (i % blob.width) * blob.point_step + f.offset;
      if (f.datatype == pcl::PCLPointField::UINT16) {
        std::uint16_t v; std::memcpy(&v, ptr, 2); scan.gt_labels[i] = v;
      } else if (f.datatype == pcl::PCLPointField::FLOAT32) {
        float v; std::memcpy(&v, ptr, 4); scan.gt_labels[i] = std::isfinite(v) && v > 0 ? static_cast<std::uint32_t>(v) : 0;
      } else {
        std::uint32_t v; std::memcpy(&v, ptr, 4); scan.gt_labels[i] = v;
      }
    }
  }
  if (scan.validCount() == 0) throw FormatError(path, "x y z", "cloud has no finite point (all NaN)");
  return scan;
}

void saveLabelledPcd(const std::string& path, const Cloud& cloud, const std::vector<LabelField>& fields) {
  pcl::PCLPointCloud2 blob;
  blob.width = cloud.width;
  blob.height = cloud.height;
  blob.is_dense = cloud.is_dense;
  std::uint32_t offset = 0;
  auto add = [&](const std::string& name, std::uint8_t type) {
    pcl::PCLPointField f;
    f.name = name; f.offset = offset; f.datatype = type; f.count = 1;
    blob.fields.push_back(f);
    offset += 4;
  };
  add("x", pcl::PCLPointField::FLOAT32);
  add("y", pcl::PCLPointField::FLOAT32);
  add("z", pcl::PCLPointField::FLOAT32);
  add("rgba", pcl::PCLPointField::UINT32);
  for (const auto& lf : fields) {
    if (!lf.values || lf.values->size() != cloud.size())
      throw Error(path, lf.name, "field has " + std::to_string(lf.values ? lf.values->size() : 0) + " values for " + std::to_string(cloud.size()) + " points");
    add(lf.name, pcl::PCLPointField::UINT32);
  }
  blob.point_step = offset;
  blob.row_step = offset * blob.width;
  blob.data.resize(static_cast<std::size_t>(blob.row_step) * blob.height);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    auto* dst = blob.data.data() + i * offset;
    const auto& p = cloud.points[i];
    std::memcpy(dst, &p.x, 4);
    std::memcpy(dst + 4, &p.y, 4);
    std::memcpy(dst + 8, &p.z, 4);
    const std::uint32_t rgba = p.rgba;
    std::memcpy(dst + 12, &rgba, 4);
    for (std::size_t k = 0; k < fields.size(); ++k) std::memcpy(dst + 16 + 4 * k, &(*fields[k].values)[i], 4);
  }
  const fs::path target(path);
  if (target.has_parent_path() && !fs::exists(target.parent_path()))
    throw IoError(path, "", "folder " + target.parent_path().string() + " does not exist");
  writeAtomically(path, [&](const std::string& tmp) {
    pcl::PCDWriter writer;
    return writer.writeBinaryCompressed(tmp, blob) >= 0;
  });
}

}  // namespace rasor
