// PLY vertex decoding (declared in pcd_codec.h beside the PCD codec, which loadScan uses alike).
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "core/common/error.h"
#include "core/io/pcd_codec.h"

namespace rasor {

std::size_t plyTypeSize(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

namespace {

enum class Kind { I, U, F };

Kind plyKind(const std::string& t) {
  if (t == "float" || t == "float32" || t == "double" || t == "float64") return Kind::F;
  if (t == "uchar" || t == "uint8" || t == "ushort" || t == "uint16" || t == "uint" || t == "uint32") return Kind::U;
  return Kind::I;
}

/// One scalar: its raw bits (zero-extended, host order) and its value as a double.
struct Scalar {
  std::uint64_t bits = 0;
  double value = 0;
};

/// Reads the PLY body in either encoding, one scalar at a time, each read checked against the
/// end of the data.
class Cursor {
 public:
  Cursor(const std::string& path, const unsigned char* data, std::size_t n, PlyHeader::Format format)
      : path_(path), p_(data), e_(data + n), format_(format) {}

  bool ascii() const { return format_ == PlyHeader::Format::Ascii; }

  /// Ascii: moves to the next non-blank line, the tokens of one element entry. False at the end.
  bool nextLine() {
    while (p_ < e_) {
      const unsigned char* nl = std::find(p_, e_, '\n');
      line_ = p_;
      line_end_ = nl;
      p_ = nl < e_ ? nl + 1 : e_;
      const unsigned char* q = line_;
      while (q < line_end_ && isSpace(*q)) ++q;
      if (q < line_end_) return true;
    }
    return false;
  }

  /// True when the current ascii line has tokens left.
  bool lineHasMore() {
    while (line_ < line_end_ && isSpace(*line_)) ++line_;
    return line_ < line_end_;
  }

  /// Reads one scalar of `type`; `what` names the element and property for errors.
  Scalar read(const std::string& type, const std::string& what, std::size_t entry) {
    Scalar s;
    const std::size_t size = plyTypeSize(type);
    const Kind kind = plyKind(type);
    if (!ascii()) {
      if (static_cast<std::size_t>(e_ - p_) < size)
        throw FormatError(path_, what, "truncated at entry " + std::to_string(entry + 1));
      unsigned char b[8];
      std::memcpy(b, p_, size);
      p_ += size;
      if (format_ == PlyHeader::Format::BinaryBigEndian) std::reverse(b, b + size);
      std::memcpy(&s.bits, b, size);  // little-endian host (x86, ARM): low bytes first
      s.value = valueOf(s.bits, size, kind);
      return s;
    }
    if (!lineHasMore()) throw FormatError(path_, what, "entry " + std::to_string(entry + 1) + ": row too short");
    const unsigned char* b = line_;
    while (line_ < line_end_ && !isSpace(*line_)) ++line_;
    const std::size_t n = static_cast<std::size_t>(line_ - b);
    char buf[72];
    if (n > 64) throw FormatError(path_, what, "entry " + std::to_string(entry + 1) + ": value too long");
    std::memcpy(buf, b, n);
    buf[n] = '\0';
    char* end = nullptr;
    errno = 0;
    bool ok = true;
    if (kind == Kind::F) {
      if (size == 4) {
        const float v = std::strtof(buf, &end);
        std::uint32_t u; std::memcpy(&u, &v, 4); s.bits = u; s.value = v;
      } else {
        const double v = std::strtod(buf, &end);
        std::memcpy(&s.bits, &v, 8); s.value = v;
      }
    } else {
      const long long v = std::strtoll(buf, &end, 10);
      ok = errno != ERANGE;
      const int bits = static_cast<int>(size) * 8;
      if (kind == Kind::U) ok = ok && v >= 0 && (bits >= 32 ? v <= 0xffffffffLL : v < (1LL << bits));
      else ok = ok && v >= -(1LL << (bits - 1)) && v < (1LL << (bits - 1));
      s.bits = bits >= 64 ? static_cast<std::uint64_t>(v) : static_cast<std::uint64_t>(v) & ((1ULL << bits) - 1);
      s.value = static_cast<double>(v);
    }
    if (!ok || end != buf + n)
      throw FormatError(path_, what, "entry " + std::to_string(entry + 1) + ": '" + std::string(buf, std::min<std::size_t>(n, 30)) +
                                         "' is not a " + type);
    return s;
  }

  /// Ascii: the entry's line must be used up.
  void endEntry(const std::string& what, std::size_t entry) {
    if (ascii() && lineHasMore()) throw FormatError(path_, what, "entry " + std::to_string(entry + 1) + ": row has extra values");
  }

 private:
  static bool isSpace(unsigned char c) { return c == ' ' || c == '\t' || c == '\r'; }
  static double valueOf(std::uint64_t bits, std::size_t size, Kind kind) {
    if (kind == Kind::F) {
      if (size == 4) { float f; const auto u = static_cast<std::uint32_t>(bits); std::memcpy(&f, &u, 4); return f; }
      double d; std::memcpy(&d, &bits, 8); return d;
    }
    if (kind == Kind::U) return static_cast<double>(bits);
    const int sh = 64 - static_cast<int>(size) * 8;
    return static_cast<double>(static_cast<std::int64_t>(bits << sh) >> sh);
  }

  const std::string& path_;
  const unsigned char* p_;
  const unsigned char* e_;
  const unsigned char* line_ = nullptr;
  const unsigned char* line_end_ = nullptr;
  PlyHeader::Format format_;
};

bool isUchar(const std::string& t) { return t == "uchar" || t == "uint8"; }

}  // namespace

PlyVertices decodePlyVertices(const std::string& path, const PlyHeader& h) {
  std::size_t size = 0;
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw IoError(path, "", "cannot open file");
  size = static_cast<std::size_t>(std::max<std::streamoff>(0, in.tellg()));
  if (h.data_offset > size) throw FormatError(path, "header", "file is shorter than its header");
  std::unique_ptr<unsigned char[]> file(new unsigned char[std::max<std::size_t>(1, size - h.data_offset)]);
  in.seekg(static_cast<std::streamoff>(h.data_offset));
  if (size > h.data_offset && !in.read(reinterpret_cast<char*>(file.get()), static_cast<std::streamsize>(size - h.data_offset)))
    throw IoError(path, "", "cannot read file");
  Cursor cur(path, file.get(), size - h.data_offset, h.format);

  PlyVertices out;
  long long cam_w = -1, cam_h = -1;
  bool seen_vertex = false;
  const std::size_t data_size = size - h.data_offset;
  for (const PlyElement& el : h.elements) {
    const std::string what_el = "element " + el.name;
    // Every ascii value takes at least one byte: a count the data cannot hold is refused before
    // anything is allocated for it (the validation reads ascii vertex rows only when no other
    // element precedes them).
    if (cur.ascii() && el.count > 0 && el.count > data_size / std::max<std::size_t>(1, el.properties.size()))
      throw FormatError(path, what_el, "truncated: " + std::to_string(el.count) + " entries cannot fit in " + std::to_string(data_size) + " bytes");
    if (el.name == "vertex") {
      seen_vertex = true;
      // What each property is to the scan, as PCL's PLYReader sees them: red / diffuse_red
      // (uchar) start an "rgb" field that green and blue complete, a uchar alpha turns it into
      // "rgba"; everything else is a field of its own name.
      enum Role { Skip, X, Y, Z, R, G, B, A, Label };
      std::vector<Role> roles;
      bool red = false, alpha = false;
      for (const auto& p : el.properties)
        if (p.list_count_type.empty() && isUchar(p.type)) {
          red |= p.name == "red" || p.name == "diffuse_red";
          alpha |= p.name == "alpha";
        }
      alpha = alpha && red;
      for (const auto& p : el.properties) {
        Role r = Skip;
        const bool uc = p.list_count_type.empty() && isUchar(p.type);
        if (p.name == "x") r = X;
        else if (p.name == "y") r = Y;
        else if (p.name == "z") r = Z;
        else if (uc && red && (p.name == "red" || p.name == "diffuse_red")) r = R;
        else if (uc && red && (p.name == "green" || p.name == "diffuse_green")) r = G;
        else if (uc && red && (p.name == "blue" || p.name == "diffuse_blue")) r = B;
        else if (uc && alpha && p.name == "alpha") r = A;
        else if (p.name == "label" && p.list_count_type.empty()) r = Label;
        roles.push_back(r);
        if (r == R) out.fields.push_back(alpha ? "rgba" : "rgb");
        else if (r != G && r != B && r != A) out.fields.push_back(p.name);
        if (r == Label) {
          out.has_label = true;
          const Kind k = plyKind(p.type);
          out.label_type = k == Kind::F ? 'F' : k == Kind::U ? 'U' : 'I';
          out.label_size = static_cast<std::uint32_t>(plyTypeSize(p.type));
        }
      }
      out.count = el.count;
      out.has_colour = red;
      out.xyz.resize(3 * el.count);
      if (red) out.rgba.resize(el.count);
      if (out.has_label) out.label_bits.resize(el.count);
      for (std::size_t i = 0; i < el.count; ++i) {
        if (cur.ascii() && !cur.nextLine()) throw FormatError(path, what_el, "truncated: " + std::to_string(i) + " of " + std::to_string(el.count) + " entries");
        std::uint32_t r = 0, g = 0, b = 0, a = 0;
        for (std::size_t k = 0; k < el.properties.size(); ++k) {
          const PlyProperty& p = el.properties[k];
          const std::string what = "property " + p.name;
          if (!p.list_count_type.empty()) {  // refused by the validation; skipped for safety
            const auto n = static_cast<std::size_t>(std::max(0.0, cur.read(p.list_count_type, what, i).value));
            for (std::size_t j = 0; j < n; ++j) (void)cur.read(p.type, what, i);
            continue;
          }
          const Scalar s = cur.read(p.type, what, i);
          switch (roles[k]) {
            case X: case Y: case Z: {  // float32 (validated): the bits, NaN payloads included
              const auto u = static_cast<std::uint32_t>(s.bits);
              std::memcpy(&out.xyz[3 * i + (roles[k] - X)], &u, 4);
              break;
            }
            case R: r = static_cast<std::uint32_t>(s.bits); break;
            case G: g = static_cast<std::uint32_t>(s.bits); break;
            case B: b = static_cast<std::uint32_t>(s.bits); break;
            case A: a = static_cast<std::uint32_t>(s.bits); break;
            case Label: out.label_bits[i] = static_cast<std::uint32_t>(s.bits); break;
            case Skip: break;
          }
        }
        cur.endEntry(what_el, i);
        // PCL packs r << 16 | g << 8 | b into a float "rgb" whose alpha byte stays 0; with an
        // alpha property the field is "rgba" and the alpha byte is the vertex's.
        if (red) out.rgba[i] = a << 24 | r << 16 | g << 8 | b;
        const float* v = &out.xyz[3 * i];
        if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) out.dense = false;
      }
      continue;
    }
    // Any other element: read and dropped, except a camera's viewport, which PCL uses as the
    // organized width x height.
    for (std::size_t i = 0; i < el.count; ++i) {
      if (cur.ascii() && !cur.nextLine()) throw FormatError(path, what_el, "truncated: " + std::to_string(i) + " of " + std::to_string(el.count) + " entries");
      for (const auto& p : el.properties) {
        const std::string what = what_el + " property " + p.name;
        if (!p.list_count_type.empty()) {
          const double n = cur.read(p.list_count_type, what, i).value;
          if (!(n >= 0) || n > 1e9) throw FormatError(path, what, "entry " + std::to_string(i + 1) + ": list of " + std::to_string(n) + " items");
          for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) (void)cur.read(p.type, what, i);
          continue;
        }
        const Scalar s = cur.read(p.type, what, i);
        if (el.name == "camera" && i == 0 && (p.type == "int" || p.type == "int32")) {
          if (p.name == "viewportx") cam_w = static_cast<long long>(s.value);
          if (p.name == "viewporty") cam_h = static_cast<long long>(s.value);
        }
      }
      cur.endEntry(what_el, i);
    }
  }
  if (!seen_vertex) throw FormatError(path, "element vertex", "missing");
  out.width = static_cast<std::uint32_t>(out.count);
  out.height = 1;
  if (cam_w > 0 && cam_h > 0) {
    if (static_cast<unsigned long long>(cam_w) * static_cast<unsigned long long>(cam_h) != out.count)
      throw FormatError(path, "element camera", "viewport " + std::to_string(cam_w) + " x " + std::to_string(cam_h) + " disagrees with " +
                                                    std::to_string(out.count) + " vertices");
    out.width = static_cast<std::uint32_t>(cam_w);
    out.height = static_cast<std::uint32_t>(cam_h);
  }
  return out;
}

}  // namespace rasor
