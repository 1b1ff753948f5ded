#include "core/io/pcd_codec.h"

#include <lzf.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "core/common/error.h"

namespace rasor {

int PcdHeader::index(const std::string& name) const {
  for (std::size_t i = 0; i < fields.size(); ++i)
    if (fields[i].name == name) return static_cast<int>(i);
  return -1;
}

namespace {

/// The whole file in an uninitialized buffer (no zero fill of what is read over right away).
std::unique_ptr<unsigned char[]> readWhole(const std::string& path, std::size_t& size) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw IoError(path, "", "cannot open file");
  const std::streamoff end = in.tellg();
  if (end < 0) throw IoError(path, "", "cannot read file");
  size = static_cast<std::size_t>(end);
  std::unique_ptr<unsigned char[]> buf(new unsigned char[size > 0 ? size : 1]);
  in.seekg(0);
  if (size > 0 && !in.read(reinterpret_cast<char*>(buf.get()), static_cast<std::streamsize>(size)))
    throw IoError(path, "", "cannot read file");
  return buf;
}

bool isSpace(unsigned char c) { return c == ' ' || c == '\t' || c == '\r'; }

bool iequalsNan(const unsigned char* b, std::size_t n) {
  return n == 3 && (b[0] | 32) == 'n' && (b[1] | 32) == 'a' && (b[2] | 32) == 'n';
}

/// Parses one ascii token of a PCD field of `type`/`size` into `out` (size bytes). False when
/// the token is no complete number of that type (the validation has refused such files, but
/// the file may have changed since).
bool parseValue(const unsigned char* b, std::size_t n, char type, std::uint32_t size, unsigned char* out) {
  if (n == 0 || n > 64) return false;
  char buf[72];
  std::memcpy(buf, b, n);
  buf[n] = '\0';
  char* end = nullptr;
  errno = 0;
  if (type == 'F') {
    // strtof / strtod read what PCL's istringstream (and its atof fallback) reads, nan and
    // inf included.
    if (size == 4) {
      const float v = std::strtof(buf, &end);
      std::memcpy(out, &v, 4);
    } else {
      const double v = std::strtod(buf, &end);
      std::memcpy(out, &v, 8);
    }
    return end == buf + n;
  }
  if (type == 'U') {
    if (buf[0] == '-') return false;
    const unsigned long long v = std::strtoull(buf, &end, 10);
    if (errno == ERANGE || end != buf + n) return false;
    if (size < 8 && v >> (size * 8)) return false;
    const std::uint8_t v1 = static_cast<std::uint8_t>(v);
    const std::uint16_t v2 = static_cast<std::uint16_t>(v);
    const std::uint32_t v4 = static_cast<std::uint32_t>(v);
    const std::uint64_t v8 = v;
    std::memcpy(out, size == 1 ? static_cast<const void*>(&v1) : size == 2 ? static_cast<const void*>(&v2) : size == 4 ? static_cast<const void*>(&v4) : static_cast<const void*>(&v8), size);
    return true;
  }
  const long long v = std::strtoll(buf, &end, 10);
  if (errno == ERANGE || end != buf + n) return false;
  if (size < 8) {
    const long long lim = 1LL << (size * 8 - 1);
    if (v < -lim || v >= lim) return false;
  }
  const std::int8_t v1 = static_cast<std::int8_t>(v);
  const std::int16_t v2 = static_cast<std::int16_t>(v);
  const std::int32_t v4 = static_cast<std::int32_t>(v);
  const std::int64_t v8 = v;
  std::memcpy(out, size == 1 ? static_cast<const void*>(&v1) : size == 2 ? static_cast<const void*>(&v2) : size == 4 ? static_cast<const void*>(&v4) : static_cast<const void*>(&v8), size);
  return true;
}

void decodeAscii(const std::string& path, const PcdHeader& h, const unsigned char* data, std::size_t n, PcdBody& body) {
  body.storage.reset(new unsigned char[std::max<std::size_t>(1, h.points * h.point_size)]);
  unsigned char* dst = body.storage.get();
  std::vector<const PcdField*> slot;  // field of each token of a row
  std::vector<std::uint32_t> slot_value;
  for (const auto& f : h.fields)
    for (std::uint32_t c = 0; c < f.count; ++c) { slot.push_back(&f); slot_value.push_back(c); }
  std::size_t pos = 0, rows = 0;
  while (rows < h.points && pos < n) {
    const std::size_t nl = static_cast<std::size_t>(std::find(data + pos, data + n, '\n') - data);
    const unsigned char* p = data + pos;
    const unsigned char* e = data + nl;
    pos = nl < n ? nl + 1 : n;
    std::size_t k = 0;
    unsigned char* rec = dst + rows * h.point_size;
    while (p < e) {
      while (p < e && isSpace(*p)) ++p;
      if (p == e) break;
      const unsigned char* b = p;
      while (p < e && !isSpace(*p)) ++p;
      if (k >= slot.size()) { ++k; continue; }  // counted below
      const PcdField& f = *slot[k];
      if (!parseValue(b, static_cast<std::size_t>(p - b), f.type, f.size, rec + f.offset + slot_value[k] * f.size))
        throw FormatError(path, f.name, "row " + std::to_string(rows + 1) + ": not a valid value for field '" + f.name + "'");
      // PCL's ascii reader marks a cloud non-dense on a "nan" token only (not on inf), and
      // skips the padding fields "_".
      if (f.name != "_" && iequalsNan(b, static_cast<std::size_t>(p - b))) body.dense = false;
      ++k;
    }
    if (k == 0) continue;  // blank row, as the validation skips it
    if (k != slot.size())
      throw FormatError(path, "DATA", "row " + std::to_string(rows + 1) + " has " + std::to_string(k) + " values, expected " + std::to_string(slot.size()));
    ++rows;
  }
  if (rows < h.points)
    throw FormatError(path, "DATA", "truncated: " + std::to_string(rows) + " of " + std::to_string(h.points) + " points");
  for (const auto& f : h.fields) body.views.push_back({dst + f.offset, h.point_size});
}

/// PCL's binary readers: not dense when any float value of any field is not finite.
bool binaryDense(const PcdHeader& h, const PcdBody& body, bool skip_padding) {
  for (std::size_t fi = 0; fi < h.fields.size(); ++fi) {
    const PcdField& f = h.fields[fi];
    if (f.type != 'F' || (skip_padding && f.name == "_")) continue;
    const PcdFieldView& v = body.views[fi];
    for (std::size_t i = 0; i < h.points; ++i) {
      const unsigned char* p = v.at(i);
      for (std::uint32_t c = 0; c < f.count; ++c, p += f.size) {
        if (f.size == 4) {
          float x; std::memcpy(&x, p, 4);
          if (!std::isfinite(x)) return false;
        } else {
          double x; std::memcpy(&x, p, 8);
          if (!std::isfinite(x)) return false;
        }
      }
    }
  }
  return true;
}

}  // namespace

PcdBody decodePcdBody(const std::string& path, const PcdHeader& h) {
  std::size_t size = 0;
  std::unique_ptr<unsigned char[]> file = readWhole(path, size);
  if (h.data_offset > size) throw FormatError(path, "DATA", "file is shorter than its header");
  const unsigned char* data = file.get() + h.data_offset;
  const std::size_t remaining = size - h.data_offset;
  PcdBody body;
  if (h.encoding == PcdHeader::Encoding::Ascii) {
    decodeAscii(path, h, data, remaining, body);
    return body;
  }
  const std::size_t need = h.points * h.point_size;  // the validation checked the product
  if (h.encoding == PcdHeader::Encoding::Binary) {
    if (remaining < need)
      throw FormatError(path, "DATA", "truncated: binary data holds " + std::to_string(remaining / std::max<std::size_t>(1, h.point_size)) +
                                          " of " + std::to_string(h.points) + " points");
    // Point-major already: the file buffer is the body (no copy).
    for (const auto& f : h.fields) body.views.push_back({data + f.offset, h.point_size});
    body.storage = std::move(file);
    body.dense = binaryDense(h, body, false);
    return body;
  }
  // binary_compressed: uint32 compressed size, uint32 uncompressed size, LZF block.
  if (remaining < 8) throw FormatError(path, "DATA", "truncated: compressed block header missing");
  std::uint32_t sz[2];
  std::memcpy(sz, data, 8);
  if (sz[1] != need)
    throw FormatError(path, "DATA", "compressed block holds " + std::to_string(sz[1]) + " bytes, the header declares " + std::to_string(need));
  if (remaining - 8 < sz[0])
    throw FormatError(path, "DATA", "truncated: compressed block has " + std::to_string(remaining - 8) + " of " + std::to_string(sz[0]) + " bytes");
  body.storage.reset(new unsigned char[std::max<std::size_t>(1, need)]);
  if (need > 0) {
    errno = 0;
    // liblzf checks every back reference and every output write against the buffers: a
    // corrupt block ends in 0 (EINVAL / E2BIG), never outside them.
    const unsigned int got = lzf_decompress(data + 8, sz[0], body.storage.get(), static_cast<unsigned int>(need));
    if (got == 0)
      throw FormatError(path, "DATA", std::string("corrupt compressed block (LZF: ") + (errno == E2BIG ? "decompresses to more than the declared " + std::to_string(need) + " bytes" : "invalid data") + ")");
    if (got != need)
      throw FormatError(path, "DATA", "compressed block decompresses to " + std::to_string(got) + " bytes, the header declares " + std::to_string(need));
  }
  // Field-major, as PCL writes it: all values of the first field, then the next; the padding
  // fields "_" are not stored (PCL leaves them zero).
  std::size_t soa = 0;
  for (const auto& f : h.fields) {
    if (f.name == "_") { body.views.push_back({nullptr, 0}); continue; }
    body.views.push_back({body.storage.get() + soa * h.points, f.bytes()});
    soa += f.bytes();
  }
  body.dense = binaryDense(h, body, true);
  return body;
}

std::string encodeLabelledPcd(const std::string& path, std::uint32_t width, std::uint32_t height, const void* xyzrgba,
                              std::size_t record_size, const std::vector<std::string>& names,
                              const std::vector<const std::uint32_t*>& columns) {
  const std::size_t n = static_cast<std::size_t>(width) * height;
  const std::size_t nfields = 4 + names.size();
  std::string header = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z rgba";
  for (const auto& name : names) header += " " + name;
  header += "\nSIZE";
  for (std::size_t k = 0; k < nfields; ++k) header += " 4";
  header += "\nTYPE F F F U";
  for (std::size_t k = 0; k < names.size(); ++k) header += " U";
  header += "\nCOUNT";
  for (std::size_t k = 0; k < nfields; ++k) header += " 1";
  header += "\nWIDTH " + std::to_string(width) + "\nHEIGHT " + std::to_string(height) +
            "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) + "\nDATA binary_compressed\n";
  const std::size_t raw = n * nfields * 4;
  if (raw > UINT_MAX / 2) throw IoError(path, "", "cloud too large for one PCD compressed block (" + std::to_string(raw) + " bytes)");
  // Field-major (all x, then all y, ...): runs of NaN and of equal labels compress well.
  std::unique_ptr<unsigned char[]> soa(new unsigned char[std::max<std::size_t>(1, raw)]);
  const auto* src = static_cast<const unsigned char*>(xyzrgba);
  unsigned char* col[4] = {soa.get(), soa.get() + 4 * n, soa.get() + 8 * n, soa.get() + 12 * n};
  for (std::size_t i = 0; i < n; ++i, src += record_size) {
    std::memcpy(col[0] + 4 * i, src, 4);
    std::memcpy(col[1] + 4 * i, src + 4, 4);
    std::memcpy(col[2] + 4 * i, src + 8, 4);
    std::memcpy(col[3] + 4 * i, src + 16, 4);
  }
  for (std::size_t k = 0; k < columns.size(); ++k) std::memcpy(soa.get() + (4 + k) * 4 * n, columns[k], 4 * n);
  // LZF grows incompressible data by at most 1/32 plus a byte.
  const std::size_t bound = raw + raw / 16 + 64;
  // Compressed into an uninitialised buffer: LZF touches only the bytes it writes (a fraction of
  // the bound), where a zero-filled string of the bound cost a memset and its page faults.
  std::unique_ptr<unsigned char[]> packed(new unsigned char[std::max<std::size_t>(1, bound)]);
  std::uint32_t sizes[2] = {0, static_cast<std::uint32_t>(raw)};
  if (raw > 0) {
    sizes[0] = lzf_compress(soa.get(), static_cast<unsigned int>(raw), packed.get(), static_cast<unsigned int>(bound));
    if (sizes[0] == 0) throw IoError(path, "", "cannot encode the point cloud (LZF compression failed)");
  }
  std::string out;
  out.reserve(header.size() + 8 + sizes[0]);
  out.append(header);
  out.append(reinterpret_cast<const char*>(sizes), 8);
  out.append(reinterpret_cast<const char*>(packed.get()), sizes[0]);
  return out;
}

}  // namespace rasor
