#pragma once
/// RASOR's own PCD and PLY decoding and PCD encoding, so that reading and writing scans needs
/// neither libpcl_io (and with it VTK, OpenNI, libusb, boost) nor the PCLPointCloud2 detour.
/// The decoders run only on headers that loadScan's validation (core/io/scan.cpp) has accepted:
/// they trust the header's arithmetic but still check every byte they read against the file.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace rasor {

/// One PCD field as the validated header declares it.
struct PcdField {
  std::string name;
  char type = 'F';          ///< 'F', 'U' or 'I'
  std::uint32_t size = 4;   ///< bytes of one value: 1, 2, 4 or 8
  std::uint32_t count = 1;  ///< values per point
  std::size_t offset = 0;   ///< byte offset inside a point record (binary layout)
  std::size_t bytes() const { return static_cast<std::size_t>(size) * count; }
};

/// A validated PCD header.
struct PcdHeader {
  enum class Encoding { Ascii, Binary, BinaryCompressed };
  std::vector<PcdField> fields;
  std::uint32_t width = 0, height = 0;
  std::size_t points = 0;
  std::size_t point_size = 0;  ///< bytes of one point record, all fields
  Encoding encoding = Encoding::Binary;
  std::size_t data_offset = 0;  ///< first byte after the DATA line
  /// -1 when absent.
  int index(const std::string& name) const;
};

/// Where the values of one field lie in a decoded body: value `c` of point `i` starts at
/// `base + i * stride + c * size`. Binary bodies are point-major (stride = point size),
/// binary_compressed ones field-major (stride = field bytes), so neither is transposed.
struct PcdFieldView {
  const unsigned char* base = nullptr;
  std::size_t stride = 0;
  const unsigned char* at(std::size_t i) const { return base + i * stride; }
};

/// A decoded PCD body: the bytes plus a view per header field.
struct PcdBody {
  std::unique_ptr<unsigned char[]> storage;
  std::vector<PcdFieldView> views;  ///< one per PcdHeader::fields entry
  /// is_dense as PCL's PCDReader computes it: ascii files are dense unless a value is the
  /// token "nan"; binary ones unless any float value (of any field) is not finite.
  bool dense = true;
};

/// Decodes the body of `path` after `header` (ascii, binary or binary_compressed).
/// Throws IoError when the file cannot be read, FormatError naming the file and the field or
/// DATA when the body does not hold what the header promises (short ascii rows, a corrupt or
/// truncated LZF block, a decompressed size that disagrees).
PcdBody decodePcdBody(const std::string& path, const PcdHeader& header);

/// Encodes x y z rgba (F F F U, 4 bytes each) plus the given uint32 fields as a
/// binary_compressed PCD, laid out as PCL's PCDWriter::writeBinaryCompressed lays it out:
/// header, uint32 compressed size, uint32 uncompressed size, then the LZF of the field-major
/// data (all x, then all y, ...). `columns[k]` holds one value per point for `names[k]`.
/// `xyzrgba` points to `points` records of `record_size` bytes with x y z at 0, 4, 8 and the
/// packed rgba at 16 (PCL's PointXYZRGBA layout).
std::string encodeLabelledPcd(const std::string& path, std::uint32_t width, std::uint32_t height, const void* xyzrgba,
                              std::size_t record_size, const std::vector<std::string>& names,
                              const std::vector<const std::uint32_t*>& columns);

/// One PLY property.
struct PlyProperty {
  std::string name;
  std::string type;            ///< scalar type, or the item type of a list
  std::string list_count_type; ///< "" for a scalar property
};

/// One PLY element with its properties.
struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
};

/// A validated PLY header.
struct PlyHeader {
  enum class Format { Ascii, BinaryLittleEndian, BinaryBigEndian };
  Format format = Format::Ascii;
  std::vector<PlyElement> elements;
  std::size_t data_offset = 0;  ///< first byte after end_header
};

/// Size in bytes of a PLY scalar type name (char uchar short ... float64); 0 when unknown.
std::size_t plyTypeSize(const std::string& type);

/// The vertices of a PLY file, decoded.
struct PlyVertices {
  std::size_t count = 0;
  std::uint32_t width = 0, height = 1;  ///< width x height == count
  std::vector<float> xyz;               ///< 3 per vertex
  std::vector<std::uint32_t> rgba;      ///< packed as PCL packs it; empty without colour
  bool has_colour = false;
  /// Names of the fields PCL's PLYReader would make of the vertex properties (rgb / rgba for
  /// the colour channels), for Scan::fields.
  std::vector<std::string> fields;
  /// The last `label` property, when there is one: its type as a PCD type letter and size
  /// ('U' 4 for uint, 'I' 4 int, 'U' 2 ushort, 'F' 4 float, ...) and each vertex's value as
  /// raw bits (zero-extended), so that loadScan converts PLY and PCD labels alike.
  bool has_label = false;
  char label_type = 'U';
  std::uint32_t label_size = 4;
  std::vector<std::uint32_t> label_bits;
  bool dense = true;
};

/// Decodes the vertices of `path` (ascii, binary_little_endian, binary_big_endian); other
/// elements, before or after, are skipped (lists by their counts); a `camera` element's
/// viewportx / viewporty organize the cloud, as PCL's PLYReader does.
PlyVertices decodePlyVertices(const std::string& path, const PlyHeader& header);

}  // namespace rasor
