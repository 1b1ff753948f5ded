#include "core/io/scan.h"


#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/common/atomic_file.h"
#include "core/common/strings.h"
#include "core/common/error.h"
#include "core/common/input_file.h"
#include "core/io/pcd_codec.h"
#include "core/io/scan_check.h"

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

/// At most `max` characters of file content for a message: control and non-ASCII bytes become
/// '?', so a quoted header line can never break the one-line error.
std::string printable(const std::string& s, std::size_t max = 60) {
  std::string out = s.substr(0, max);
  for (auto& c : out)
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
  return out;
}

long long toInt(const std::string& path, const std::string& field, const std::string& s) {
  try {
    std::size_t used = 0;
    const long long v = std::stoll(s, &used);
    if (used != s.size()) throw std::invalid_argument(s);
    return v;
  } catch (const std::exception&) {
    throw FormatError(path, field, "'" + printable(s, 40) + "' is not an integer (or out of range)");
  }
}

/// a * b, or a FormatError when it overflows 64 bits (header arithmetic on untrusted numbers).
long long mulChecked(const std::string& path, const std::string& field, long long a, long long b) {
  long long r = 0;
  if (a < 0 || b < 0 || __builtin_mul_overflow(a, b, &r)) throw FormatError(path, field, "size overflows: " + std::to_string(a) + " x " + std::to_string(b));
  return r;
}

/// Reads at most the first `limit` bytes: headers must end within them, so a file without
/// newlines never makes a header line as long as the file.
std::string readPrefix(std::ifstream& in, std::size_t limit) {
  std::string buf(limit, '\0');
  in.read(buf.data(), static_cast<std::streamsize>(limit));
  buf.resize(static_cast<std::size_t>(in.gcount()));
  in.clear();
  return buf;
}

/// Splits `text` at '\n' from `pos`; returns false at the end. `line` excludes the newline and a '\r'.
bool nextLine(const std::string& text, std::size_t& pos, std::string& line) {
  if (pos >= text.size()) return false;
  const std::size_t nl = text.find('\n', pos);
  const std::size_t end = nl == std::string::npos ? text.size() : nl;
  line.assign(text, pos, end - pos);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  pos = nl == std::string::npos ? text.size() : nl + 1;
  return true;
}

/// True when `tok` is a complete number: an integer when `integer`, else any float including
/// nan / inf (PCL writes nan for invalid points). Leading '-' is refused when `non_negative`.
bool isNumber(const char* tok, std::size_t len, bool integer, bool non_negative, long long lo = 0, long long hi = -1) {
  if (len == 0 || len > 64) return false;
  char buf[72];
  std::memcpy(buf, tok, len);
  buf[len] = '\0';
  if (non_negative && buf[0] == '-') return false;
  char* end = nullptr;
  errno = 0;
  if (integer) {
    const long long v = std::strtoll(buf, &end, 10);
    if (errno == ERANGE) return false;
    if (hi >= lo && (v < lo || v > hi)) return false;  // would wrap in the field's type
  } else {
    (void)std::strtod(buf, &end);
  }
  return end == buf + len;
}

const char* typeName(char type, long long size) {
  if (type == 'F') return size == 4 ? "float32" : "float64";
  return type == 'U' ? "unsigned integer" : "signed integer";
}

/// Checks a PCD header against the bytes that follow it, so PCL never reads past the end of a
/// truncated file, trusts a lying POINTS count, allocates what the file cannot hold, or turns
/// garbage into points. All header arithmetic is 64-bit and overflow-checked.
PcdHeader validatePcd(const std::string& path, std::uintmax_t file_size_u, std::size_t max_points) {
  const long long file_size = static_cast<long long>(file_size_u);
  if (file_size == 0) throw FormatError(path, "", "file is empty");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "", "cannot open file");
  const std::string head = readPrefix(in, 64 * 1024);

  std::vector<std::string> fields, types;
  std::vector<long long> sizes, counts;
  long long width = -1, height = -1, points = -1;
  bool has_points = false;
  std::string data;
  std::string line;
  std::size_t pos = 0;
  int lines = 0;
  std::set<std::string> seen_keys;
  while (nextLine(head, pos, line)) {
    if (++lines > 64) throw FormatError(path, "header", "no DATA line in the first 64 lines: not a PCD file");
    if (line.empty() || line[0] == '#') continue;
    auto t = tokens(line);
    if (t.empty()) continue;
    const std::string key = t[0];
    t.erase(t.begin());
    // PCL's reader keeps state from the first of two FIELDS / SIZE / ... lines and reads past the
    // second's (found by fuzz_pcd): a key may appear once.
    if (!seen_keys.insert(key).second) throw FormatError(path, key, "appears twice in the header");
    if (key == "VERSION") continue;
    if (key == "VIEWPOINT") {
      // RASOR's decoder ignores the viewpoint; PCL's reader refused fewer than 7 values (and
      // read unparsable ones as they came), so files stay accepted or refused as before.
      if (t.size() < 7) throw FormatError(path, "VIEWPOINT", "needs 7 values (tx ty tz qw qx qy qz), has " + std::to_string(t.size()));
      continue;
    }
    if (key == "FIELDS") fields = t;
    else if (key == "TYPE") types = t;
    else if (key == "SIZE") { sizes.clear(); for (auto& s : t) sizes.push_back(toInt(path, "SIZE", s)); }
    else if (key == "COUNT") { counts.clear(); for (auto& s : t) counts.push_back(toInt(path, "COUNT", s)); }
    else if (key == "WIDTH" && t.size() == 1) width = toInt(path, "WIDTH", t[0]);
    else if (key == "HEIGHT" && t.size() == 1) height = toInt(path, "HEIGHT", t[0]);
    else if (key == "POINTS" && t.size() == 1) { points = toInt(path, "POINTS", t[0]); has_points = true; }
    else if (key == "DATA" && t.size() == 1) { data = t[0]; break; }
    else throw FormatError(path, "header", "unexpected header line '" + printable(line, 60) + "'");
  }
  if (data.empty()) throw FormatError(path, "DATA", "header has no DATA line: not a PCD file or truncated header");
  if (fields.empty()) throw FormatError(path, "FIELDS", "header has no FIELDS");
  if (fields.size() > 256) throw FormatError(path, "FIELDS", std::to_string(fields.size()) + " fields, at most 256 supported");
  if (sizes.size() != fields.size()) throw FormatError(path, "SIZE", "SIZE has " + std::to_string(sizes.size()) + " entries for " + std::to_string(fields.size()) + " FIELDS");
  if (types.size() != fields.size()) throw FormatError(path, "TYPE", "TYPE has " + std::to_string(types.size()) + " entries for " + std::to_string(fields.size()) + " FIELDS");
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (counts.size() != fields.size()) throw FormatError(path, "COUNT", "COUNT has " + std::to_string(counts.size()) + " entries for " + std::to_string(fields.size()) + " FIELDS");
  if (width < 0 || height < 0) throw FormatError(path, width < 0 ? "WIDTH" : "HEIGHT", "missing or negative");
  const long long cells = mulChecked(path, "WIDTH x HEIGHT", width, height);
  if (has_points && points < 0) throw FormatError(path, "POINTS", "is negative (" + std::to_string(points) + ")");
  if (!has_points) points = cells;
  if (points != cells)
    throw FormatError(path, "POINTS", "POINTS " + std::to_string(points) + " disagrees with WIDTH x HEIGHT = " +
                                          std::to_string(width) + " x " + std::to_string(height));
  if (points > static_cast<long long>(max_points))
    throw FormatError(path, "POINTS", std::to_string(points) + " points, more than the " + std::to_string(max_points) +
                                          " a scan may have (RASOR_MAX_POINTS raises the limit)");
  long long point_size = 0, tokens_per_row = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::string& ty = types[i];
    if (ty != "F" && ty != "U" && ty != "I") throw FormatError(path, "TYPE", "field '" + printable(fields[i], 30) + "' has unknown type '" + printable(ty, 20) + "' (expected F, U or I)");
    if (sizes[i] != 1 && sizes[i] != 2 && sizes[i] != 4 && sizes[i] != 8)
      throw FormatError(path, "SIZE", "field '" + printable(fields[i], 30) + "' has unsupported size " + std::to_string(sizes[i]));
    if (ty == "F" && sizes[i] != 4 && sizes[i] != 8)
      throw FormatError(path, "SIZE", "float field '" + printable(fields[i], 30) + "' has size " + std::to_string(sizes[i]) + " (floats are 4 or 8 bytes)");
    if (counts[i] < 1 || counts[i] > 65536)
      throw FormatError(path, "COUNT", "field '" + printable(fields[i], 30) + "' has count " + std::to_string(counts[i]) + " (expected 1 to 65536)");
    point_size += sizes[i] * counts[i];  // bounded: 256 fields x 8 bytes x 65536
    tokens_per_row += counts[i];
  }
  auto index = [&](const char* f) -> int {
    const auto it = std::find(fields.begin(), fields.end(), f);
    return it == fields.end() ? -1 : static_cast<int>(it - fields.begin());
  };
  for (const char* c : {"x", "y", "z"}) {
    const int i = index(c);
    if (i < 0) throw FormatError(path, "FIELDS", "needs fields x, y and z");
    if (types[i] != "F" || sizes[i] != 4 || counts[i] != 1)
      throw FormatError(path, std::string("FIELDS ") + c, std::string("coordinate '") + c + "' must be one float32 (TYPE F, SIZE 4, COUNT 1), not " +
                                                        std::to_string(counts[i]) + " x " + typeName(types[i][0], sizes[i]) + " of size " + std::to_string(sizes[i]));
  }
  for (const char* c : {"rgb", "rgba"}) {
    const int i = index(c);
    if (i >= 0 && (sizes[i] != 4 || counts[i] != 1))
      throw FormatError(path, std::string("FIELDS ") + c, std::string("colour '") + c + "' must be one packed 4-byte value (SIZE 4, COUNT 1)");
  }
  const int label = index("label");
  if (label >= 0 && (counts[label] != 1 || !((sizes[label] == 4) || (sizes[label] == 2 && types[label] == "U"))))
    throw FormatError(path, "label", "label field must be one 32-bit integer per point");

  // Where the header ends: DATA is the last header line.
  const long long header_end = static_cast<long long>(pos);
  // The header as the decoder needs it (all checked above; the body checks follow).
  PcdHeader header;
  header.width = static_cast<std::uint32_t>(width);
  header.height = static_cast<std::uint32_t>(height);
  header.points = static_cast<std::size_t>(points);
  header.point_size = static_cast<std::size_t>(point_size);
  header.data_offset = static_cast<std::size_t>(header_end);
  header.encoding = data == "ascii" ? PcdHeader::Encoding::Ascii : data == "binary" ? PcdHeader::Encoding::Binary : PcdHeader::Encoding::BinaryCompressed;
  for (std::size_t i = 0, offset = 0; i < fields.size(); ++i) {
    PcdField f;
    f.name = fields[i];
    f.type = types[i][0];
    f.size = static_cast<std::uint32_t>(sizes[i]);
    f.count = static_cast<std::uint32_t>(counts[i]);
    f.offset = offset;
    offset += f.bytes();
    header.fields.push_back(std::move(f));
  }
  const long long remaining = file_size - header_end;
  if (data == "binary") {
    const long long need = mulChecked(path, "POINTS", points, point_size);
    if (remaining < need)
      throw FormatError(path, "DATA", "truncated: binary data holds " + std::to_string(remaining / std::max(1LL, point_size)) +
                                          " of " + std::to_string(points) + " points");
  } else if (data == "binary_compressed") {
    std::uint32_t sz[2] = {0, 0};
    in.seekg(header_end);
    if (remaining < 8 || !in.read(reinterpret_cast<char*>(sz), 8)) throw FormatError(path, "DATA", "truncated: compressed block header missing");
    const long long need = mulChecked(path, "POINTS", points, point_size);
    if (static_cast<long long>(sz[1]) != need)
      throw FormatError(path, "POINTS", "header promises " + std::to_string(points) + " points but the compressed block holds " +
                                            std::to_string(sz[1] / std::max(1LL, point_size)));
    if (remaining - 8 < static_cast<long long>(sz[0]))
      throw FormatError(path, "DATA", "truncated: compressed block has " + std::to_string(remaining - 8) + " of " + std::to_string(sz[0]) + " bytes");
    // LZF expands at most 264 bytes per 3-byte back reference, so a block can never grow more
    // than ~88 times; anything claiming more is a lie that would only cost memory and time.
    if (need > 0 && (sz[0] == 0 || need > 90LL * static_cast<long long>(sz[0]) + 1024))
      throw FormatError(path, "DATA", "compressed block of " + std::to_string(sz[0]) + " bytes cannot hold " + std::to_string(need) +
                                          " bytes of points (" + std::to_string(points) + " points)");
  } else if (data == "ascii") {
    // Every value must be a number of its field's kind: PCL would turn garbage into zeros.
    std::vector<char> integer, non_negative;
    std::vector<long long> lo, hi;
    for (std::size_t i = 0; i < fields.size(); ++i)
      for (long long c = 0; c < counts[i]; ++c) {
        integer.push_back(types[i] != "F");
        non_negative.push_back(types[i] == "U" || static_cast<int>(i) == label);
        // Range of the field's integer type (8-byte fields: what strtoll accepts).
        const int bits = static_cast<int>(sizes[i]) * 8;
        if (types[i] == "U") {
          lo.push_back(0);
          hi.push_back(bits >= 64 ? LLONG_MAX : (1LL << bits) - 1);
        } else if (types[i] == "I") {
          lo.push_back(bits >= 64 ? LLONG_MIN : -(1LL << (bits - 1)));
          hi.push_back(bits >= 64 ? LLONG_MAX : (1LL << (bits - 1)) - 1);
        } else {
          lo.push_back(0);
          hi.push_back(-1);
        }
      }
    in.clear();
    in.seekg(header_end);
    std::string row;
    long long rows = 0;
    while (rows < points && std::getline(in, row)) {
      const char* p = row.data();
      const char* e = p + row.size();
      std::size_t k = 0;
      while (p < e) {
        while (p < e && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
        if (p == e) break;
        const char* b = p;
        while (p < e && *p != ' ' && *p != '\t' && *p != '\r') ++p;
        if (k < integer.size() && !isNumber(b, static_cast<std::size_t>(p - b), integer[k], non_negative[k], lo[k], hi[k])) {
          const std::size_t f = [&] { long long acc = 0; for (std::size_t i = 0; i < fields.size(); ++i) { acc += counts[i]; if (static_cast<long long>(k) < acc) return i; } return fields.size() - 1; }();
          throw FormatError(path, "DATA", "row " + std::to_string(rows + 1) + ": '" + printable(std::string(b, std::min<std::size_t>(p - b, 30))) +
                                              "' is not a valid value for field '" + printable(fields[f], 30) + "' (" +
                                              (non_negative[k] ? "non-negative " : "") + (integer[k] ? "integer" : "number") + ")");
        }
        ++k;
      }
      if (k == 0) continue;
      if (static_cast<long long>(k) != tokens_per_row)
        throw FormatError(path, "DATA", "row " + std::to_string(rows + 1) + " has " + std::to_string(k) + " values, expected " + std::to_string(tokens_per_row));
      ++rows;
    }
    if (rows < points) throw FormatError(path, "DATA", "truncated: " + std::to_string(rows) + " of " + std::to_string(points) + " points");
  } else {
    throw FormatError(path, "DATA", "unknown encoding '" + printable(data, 30) + "' (expected ascii, binary or binary_compressed)");
  }
  return header;
}

/// Checks a PLY header against the data that follows: x, y, z float vertices, element counts
/// bounded by the points ceiling and by what the file can hold.
PlyHeader validatePly(const std::string& path, std::uintmax_t file_size_u, std::size_t max_points) {
  const long long file_size = static_cast<long long>(file_size_u);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "", "cannot open file");
  const std::string head = readPrefix(in, 64 * 1024);
  std::string line;
  std::size_t pos = 0;
  if (!nextLine(head, pos, line) || line.rfind("ply", 0) != 0) throw FormatError(path, "header", "missing 'ply' magic: not a PLY file");
  std::string format;
  long long vertices = -1, vertex_size = 0, others_min_bytes = 0;
  std::string element;
  long long element_count = 0, element_size = 0;
  bool others_after = false, others_before = false;
  std::map<std::string, std::string> xyz_type;
  PlyHeader header;  // what the decoder needs, recorded as the lines are checked
  int lines = 0;
  auto type_size = [&](const std::string& t) -> long long {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
    if (t == "double" || t == "float64") return 8;
    throw FormatError(path, "property", "unknown type '" + printable(t, 20) + "'");
  };
  auto close_element = [&] {
    if (element.empty() || element == "vertex") return;
    others_min_bytes += mulChecked(path, "element " + printable(element, 20), element_count, std::max(1LL, element_size));
  };
  bool ended = false;
  while (nextLine(head, pos, line)) {
    if (++lines > 200) break;
    auto t = tokens(line);
    if (t.empty()) continue;
    if (t[0] == "format" && t.size() >= 2) format = t[1];
    else if (t[0] == "element") {
      if (t.size() != 3) throw FormatError(path, "element", "malformed line '" + printable(line, 60) + "'");
      close_element();
      element = t[1];
      element_count = toInt(path, "element " + printable(t[1], 20), t[2]);
      element_size = 0;
      header.elements.push_back({element, static_cast<std::size_t>(std::max(0LL, element_count)), {}});
      if (element_count < 0) throw FormatError(path, "element " + printable(element, 20), "negative count");
      if (element_count > static_cast<long long>(max_points))
        throw FormatError(path, "element " + printable(element, 20), std::to_string(element_count) + " entries, more than the " +
                                                         std::to_string(max_points) + " a scan may have (RASOR_MAX_POINTS raises the limit)");
      if (element == "vertex") {
        if (vertices >= 0) throw FormatError(path, "element vertex", "appears twice");
        vertices = element_count;
      } else if (vertices >= 0) others_after = true;
      else others_before = true;
    } else if (t[0] == "property") {
      if (element.empty()) throw FormatError(path, "property", "property before any element");
      if (t.size() >= 2 && t[1] == "list") {
        if (element == "vertex") throw FormatError(path, "property", "list properties on vertices are not supported");
        if (t.size() < 5) throw FormatError(path, "property", "malformed line '" + printable(line, 60) + "'");
        element_size += type_size(t[2]);
        (void)type_size(t[3]);
        header.elements.back().properties.push_back({t[4], t[3], t[2]});
        continue;
      }
      if (t.size() < 3) throw FormatError(path, "property", "malformed line '" + printable(line, 60) + "'");
      const long long sz = type_size(t[1]);
      header.elements.back().properties.push_back({t[2], t[1], ""});
      if (element == "vertex") {
        vertex_size += sz;
        if (t[2] == "x" || t[2] == "y" || t[2] == "z") {
          if (xyz_type.count(t[2])) throw FormatError(path, "property " + t[2], "appears twice");
          xyz_type[t[2]] = t[1];
        }
      } else {
        element_size += sz;
      }
    } else if (t[0] == "end_header") { ended = true; break; }
    else if (t[0] != "comment" && t[0] != "obj_info")
      // PCL's parser skips such a line and then asserts on the body (found by fuzz_ply).
      throw FormatError(path, "header", "unexpected header line '" + printable(line, 60) + "'");
  }
  if (!ended) throw FormatError(path, "header", "no end_header: truncated or not a PLY file");
  close_element();
  if (vertices < 0) throw FormatError(path, "element vertex", "missing");
  for (const char* c : {"x", "y", "z"}) {
    const auto it = xyz_type.find(c);
    if (it == xyz_type.end()) throw FormatError(path, "property", std::string("vertices need x, y and z (no '") + c + "')");
    if (it->second != "float" && it->second != "float32")
      throw FormatError(path, std::string("property ") + c, "coordinate must be float (float32), not '" + it->second + "'");
  }
  const long long remaining = file_size - static_cast<long long>(pos);
  header.data_offset = pos;
  header.format = format == "ascii" ? PlyHeader::Format::Ascii : format == "binary_big_endian" ? PlyHeader::Format::BinaryBigEndian : PlyHeader::Format::BinaryLittleEndian;
  if (format == "binary_little_endian" || format == "binary_big_endian") {
    const long long need = mulChecked(path, "element vertex", vertices, vertex_size);
    if (remaining < need)
      throw FormatError(path, "element vertex", "truncated: data holds " + std::to_string(remaining / std::max(1LL, vertex_size)) + " of " + std::to_string(vertices) + " vertices");
    if (remaining - need < others_min_bytes)
      throw FormatError(path, "element", "truncated: the other elements need at least " + std::to_string(others_min_bytes) + " more bytes");
  } else if (format == "ascii") {
    in.clear();
    in.seekg(static_cast<std::streamoff>(pos));
    long long rows = 0;
    std::string row;
    if (!others_before) {
      while (rows < vertices && std::getline(in, row)) {
        const auto t = tokens(row);
        if (t.empty()) continue;
        for (const auto& v : t)
          if (!isNumber(v.data(), v.size(), false, false))
            throw FormatError(path, "element vertex", "row " + std::to_string(rows + 1) + ": '" + printable(v, 30) + "' is not a number");
        ++rows;
      }
      if (rows < vertices) throw FormatError(path, "element vertex", "truncated: " + std::to_string(rows) + " of " + std::to_string(vertices) + " vertices");
    }
    (void)others_after;
  } else {
    throw FormatError(path, "format", "unknown PLY format '" + printable(format, 30) + "'");
  }
  return header;
}

}  // namespace

std::size_t maxScanPoints() {
  static const std::size_t limit = [] {
    const char* env = std::getenv("RASOR_MAX_POINTS");
    if (env && *env) {
      char* end = nullptr;
      const unsigned long long v = std::strtoull(env, &end, 10);
      if (end && *end == '\0' && v > 0) return static_cast<std::size_t>(v);
    }
    return kDefaultMaxScanPoints;
  }();
  return limit;
}

void checkScanFile(const std::string& path) {
  const std::uintmax_t file_size = requireRegularFile(path);
  const std::string ext = lower(fs::path(path).extension().string());
  if (ext == ".pcd") validatePcd(path, file_size, maxScanPoints());
  else if (ext == ".ply") validatePly(path, file_size, maxScanPoints());
  else throw FormatError(path, "", "unsupported extension '" + ext + "' (expected .pcd or .ply)");
}

namespace {

/// A raw label value (bits zero-extended from a field of `type` / `size`) as a ground-truth
/// label; the accepted types are those the PCL-based reader accepted: U4, I4, U2, F4.
std::uint32_t labelValue(const std::string& path, char type, std::uint32_t size, std::uint32_t bits, std::size_t point) {
  if (type == 'U' && size == 2) return bits & 0xffffu;
  if (type == 'F' && size == 4) {
    float v; std::memcpy(&v, &bits, 4);
    return std::isfinite(v) && v > 0 ? static_cast<std::uint32_t>(v) : 0;
  }
  if (type == 'I' && size == 4 && static_cast<std::int32_t>(bits) < 0)
    throw FormatError(path, "label", "point " + std::to_string(point) + " has the negative label " + std::to_string(static_cast<std::int32_t>(bits)));
  return bits;
}

bool labelTypeOk(char type, std::uint32_t size, std::uint32_t count) {
  return count == 1 && ((size == 4 && (type == 'U' || type == 'I' || type == 'F')) || (size == 2 && type == 'U'));
}

Scan scanFromPcd(const std::string& path, const PcdHeader& h) {
  if (h.points == 0) throw FormatError(path, "POINTS", "cloud has no points");
  const PcdBody body = decodePcdBody(path, h);
  Scan scan;
  scan.source = path;
  // The fields PCL's fromPCLPointCloud2 maps into PointXYZRGBA: the first x, y, z that are
  // one float32 (the validation makes them so), and for the colour slot the first "rgb" (F or U)
  // or "rgba" (U only) of 4 bytes; anything else is left as PointXYZRGBA's default.
  const int ix = h.index("x"), iy = h.index("y"), iz = h.index("z");
  int icol = -1;
  bool has_colour = false;
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    const PcdField& f = h.fields[i];
    scan.fields.push_back(f.name);
    has_colour |= f.name == "rgb" || f.name == "rgba";
    if (icol < 0 && f.count == 1 && f.size == 4 && ((f.name == "rgb" && f.type != 'I') || (f.name == "rgba" && f.type == 'U')))
      icol = static_cast<int>(i);
  }
  const PcdFieldView vx = body.views[ix], vy = body.views[iy], vz = body.views[iz];
  const PcdFieldView vc = icol >= 0 ? body.views[icol] : PcdFieldView{};
  auto& pts = scan.cloud->points;
  pts.reserve(h.points);
  for (std::size_t i = 0; i < h.points; ++i) {
    pcl::PointXYZRGBA p;  // PCL's defaults: 0 0 0, opaque black
    std::memcpy(&p.x, vx.at(i), 4);
    std::memcpy(&p.y, vy.at(i), 4);
    std::memcpy(&p.z, vz.at(i), 4);
    if (icol >= 0) std::memcpy(&p.rgba, vc.at(i), 4);
    else if (!has_colour) { p.r = p.g = p.b = 128; p.a = 255; }  // mid grey: colour-based algorithms degrade gracefully
    pts.push_back(p);
  }
  scan.cloud->width = h.width;
  scan.cloud->height = h.height;
  scan.cloud->is_dense = body.dense;
  for (std::size_t fi = 0; fi < h.fields.size(); ++fi) {
    const PcdField& f = h.fields[fi];
    if (f.name != "label") continue;
    if (!labelTypeOk(f.type, f.size, f.count)) throw FormatError(path, "label", "label field must be one 32-bit integer per point");
    scan.gt_labels.resize(h.points);
    const PcdFieldView v = body.views[fi];
    for (std::size_t i = 0; i < h.points; ++i) {
      std::uint32_t bits = 0;
      std::memcpy(&bits, v.at(i), f.size);  // little-endian host: a U2 lands in the low bytes
      scan.gt_labels[i] = labelValue(path, f.type, f.size, bits, i);
    }
  }
  return scan;
}

Scan scanFromPly(const std::string& path, const PlyHeader& h) {
  PlyVertices v = decodePlyVertices(path, h);
  if (v.count == 0) throw FormatError(path, "POINTS", "cloud has no points");
  Scan scan;
  scan.source = path;
  scan.fields = {"x", "y", "z"};
  for (const auto& f : v.fields)
    if (f != "x" && f != "y" && f != "z") scan.fields.push_back(f);
  auto& pts = scan.cloud->points;
  pts.reserve(v.count);
  for (std::size_t i = 0; i < v.count; ++i) {
    pcl::PointXYZRGBA p;
    p.x = v.xyz[3 * i];
    p.y = v.xyz[3 * i + 1];
    p.z = v.xyz[3 * i + 2];
    if (v.has_colour) p.rgba = v.rgba[i];
    else { p.r = p.g = p.b = 128; p.a = 255; }
    pts.push_back(p);
  }
  scan.cloud->width = v.width;
  scan.cloud->height = v.height;
  scan.cloud->is_dense = v.dense;
  if (v.has_label) {
    if (!labelTypeOk(v.label_type, v.label_size, 1)) throw FormatError(path, "label", "label field must be one 32-bit integer per point");
    scan.gt_labels.resize(v.count);
    for (std::size_t i = 0; i < v.count; ++i) scan.gt_labels[i] = labelValue(path, v.label_type, v.label_size, v.label_bits[i], i);
  }
  return scan;
}

}  // namespace

PcdHeader checkPcdHeader(const std::string& path) {
  const std::uintmax_t file_size = requireRegularFile(path);
  return validatePcd(path, file_size, maxScanPoints());
}

Scan loadScan(const std::string& path) {
  const std::uintmax_t file_size = requireRegularFile(path);
  const std::string ext = lower(fs::path(path).extension().string());
  Scan scan;
  try {
    if (ext == ".pcd") scan = scanFromPcd(path, validatePcd(path, file_size, maxScanPoints()));
    else if (ext == ".ply") scan = scanFromPly(path, validatePly(path, file_size, maxScanPoints()));
    else throw FormatError(path, "", "unsupported extension '" + ext + "' (expected .pcd or .ply)");
  } catch (const std::bad_alloc&) {
    throw FormatError(path, "", "out of memory while reading the file");
  }
  if (scan.validCount() == 0) throw FormatError(path, "x y z", "cloud has no finite point (all NaN)");
  return scan;
}

void saveLabelledPcd(const std::string& path, const Cloud& cloud, const std::vector<LabelField>& fields) {
  std::vector<std::string> names;
  std::vector<const std::uint32_t*> columns;
  for (const auto& lf : fields) {
    if (!lf.values || lf.values->size() != cloud.size())
      throw Error(path, lf.name, "field has " + std::to_string(lf.values ? lf.values->size() : 0) + " values for " + std::to_string(cloud.size()) + " points");
    names.push_back(lf.name);
    columns.push_back(lf.values->data());
  }
  static_assert(offsetof(pcl::PointXYZRGBA, rgba) == 16, "encodeLabelledPcd expects PCL's PointXYZRGBA layout");
  // The width x height the cloud claims must be its size, as PCL's writer required.
  if (static_cast<std::size_t>(cloud.width) * cloud.height != cloud.size())
    throw IoError(path, "", "cannot encode the point cloud: " + std::to_string(cloud.width) + " x " + std::to_string(cloud.height) +
                                " disagrees with " + std::to_string(cloud.size()) + " points");
  writeFileAtomic(path, encodeLabelledPcd(path, cloud.width, cloud.height, cloud.points.data(), sizeof(pcl::PointXYZRGBA), names, columns));
}

}  // namespace rasor
