// RASOR's own PCD / PLY codec (core/io/pcd_codec.*) against PCL's readers and writers: every
// encoding PCL writes reads back as PCL's PCDReader / PLYReader + fromPCLPointCloud2 read it
// (xyz bitwise, NaNs included, rgba, labels, organization, is_dense), PCL reads our
// binary_compressed files back identically, and corrupt compressed blocks are FormatErrors.
#include <QtTest>

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include "common/load_error.h"
#include "common/testdata.h"
#include "core/common/error.h"
#include "core/io/scan.h"

using namespace rasor;

namespace {
std::string tmpFile(const std::string& name) { return test::outputPath(QString::fromStdString("codec_" + name)); }

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}
void writeBytes(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

std::uint32_t bits(float f) { std::uint32_t u; std::memcpy(&u, &f, 4); return u; }

/// A small organized cloud with NaN points, varied colours and alpha.
Cloud syntheticCloud(int w, int h) {
  Cloud c(w, h);
  for (int i = 0; i < w * h; ++i) {
    auto& p = c[i];
    p.x = 0.013f * i - 1.f;
    p.y = -0.007f * i;
    p.z = 0.5f + 0.001f * i;
    p.r = static_cast<std::uint8_t>(i * 37);
    p.g = static_cast<std::uint8_t>(i * 11);
    p.b = static_cast<std::uint8_t>(255 - i);
    p.a = static_cast<std::uint8_t>(100 + i);
    if (i % 7 == 3) p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  }
  c.is_dense = false;
  return c;
}

/// What the PCL-based loadScan produced: PCL's reader, then fromPCLPointCloud2.
struct PclScan {
  pcl::PointCloud<pcl::PointXYZRGBA> cloud;
  std::vector<std::string> fields;
  std::vector<std::uint32_t> labels;
  bool has_colour = false;
};

PclScan pclRead(const std::string& path) {
  pcl::PCLPointCloud2 blob;
  const bool ply = path.size() > 4 && path.substr(path.size() - 4) == ".ply";
  int rc = 0;
  if (ply) {
    pcl::PLYReader r;
    rc = r.read(path, blob);
  } else {
    pcl::PCDReader r;
    rc = r.read(path, blob);
  }
  if (rc < 0) throw std::runtime_error("PCL cannot read " + path);
  PclScan s;
  pcl::fromPCLPointCloud2(blob, s.cloud);
  for (const auto& f : blob.fields) {
    s.fields.push_back(f.name);
    s.has_colour |= f.name == "rgb" || f.name == "rgba";
    if (f.name != "label") continue;
    s.labels.resize(blob.width * blob.height);
    for (std::size_t i = 0; i < s.labels.size(); ++i) {
      const auto* p = blob.data.data() + i * blob.point_step + f.offset;
      if (f.datatype == pcl::PCLPointField::UINT16) { std::uint16_t v; std::memcpy(&v, p, 2); s.labels[i] = v; }
      else if (f.datatype == pcl::PCLPointField::FLOAT32) { float v; std::memcpy(&v, p, 4); s.labels[i] = std::isfinite(v) && v > 0 ? static_cast<std::uint32_t>(v) : 0; }
      else std::memcpy(&s.labels[i], p, 4);
    }
  }
  if (!s.has_colour)
    for (auto& p : s.cloud.points) { p.r = p.g = p.b = 128; p.a = 255; }
  return s;
}

/// Empty when our loadScan equals PCL's reading of `path`, else the first difference.
QString compareWithPcl(const std::string& path) {
  const PclScan ref = pclRead(path);
  const Scan s = loadScan(path);
  if (s.cloud->width != ref.cloud.width || s.cloud->height != ref.cloud.height)
    return QString("shape %1 x %2, PCL %3 x %4").arg(s.cloud->width).arg(s.cloud->height).arg(ref.cloud.width).arg(ref.cloud.height);
  if (s.cloud->is_dense != ref.cloud.is_dense) return QString("is_dense %1, PCL %2").arg(s.cloud->is_dense).arg(ref.cloud.is_dense);
  if (s.fields != ref.fields) return "fields differ";
  if (s.gt_labels != ref.labels) return "labels differ";
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto& a = s.cloud->points[i];
    const auto& b = ref.cloud.points[i];
    if (bits(a.x) != bits(b.x) || bits(a.y) != bits(b.y) || bits(a.z) != bits(b.z))
      return QString("point %1: xyz %2 %3 %4, PCL %5 %6 %7").arg(i).arg(a.x).arg(a.y).arg(a.z).arg(b.x).arg(b.y).arg(b.z);
    if (a.rgba != b.rgba) return QString("point %1: rgba %2, PCL %3").arg(i).arg(a.rgba, 0, 16).arg(b.rgba, 0, 16);
    if (bits(a.data[3]) != bits(b.data[3])) return QString("point %1: data[3] differs").arg(i);
  }
  return "";
}

template <typename F>
double medianMs(int runs, F&& f) {
  std::vector<double> t;
  for (int k = 0; k < runs; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace

class TestPcdCodec : public QObject {
  Q_OBJECT
 private slots:
  void pcdEveryEncodingMatchesPcl() {
    const Cloud c = syntheticCloud(7, 5);
    pcl::PCDWriter w;
    const auto a = tmpFile("ascii.pcd"), b = tmpFile("binary.pcd"), z = tmpFile("compressed.pcd");
    QCOMPARE(w.writeASCII(a, c), 0);
    QCOMPARE(w.writeBinary(b, c), 0);
    QCOMPARE(w.writeBinaryCompressed(z, c), 0);
    for (const auto& path : {a, b, z}) {
      QCOMPARE(compareWithPcl(path), QString());
      const Scan s = loadScan(path);
      QCOMPARE(s.cloud->width, 7u);
      QCOMPARE(s.cloud->height, 5u);
      QVERIFY(!s.cloud->is_dense);
      // Binary encodings keep every bit, NaNs included.
      if (path != a)
        for (std::size_t i = 0; i < c.size(); ++i) {
          QCOMPARE(bits(s.cloud->points[i].x), bits(c[i].x));
          QCOMPARE(s.cloud->points[i].rgba, c[i].rgba);
        }
    }
  }

  void pcdRgbFloatLabelsAndDensity() {
    // PointXYZRGBL: "rgb" (U in 1.13) and a "label" field; dense since all finite.
    pcl::PointCloud<pcl::PointXYZRGBL> c(4, 3);
    for (int i = 0; i < 12; ++i) { c[i].x = i; c[i].y = 2.f * i; c[i].z = 1; c[i].r = i; c[i].a = 0; c[i].label = 10 * i; }
    c.is_dense = true;
    pcl::PCDWriter w;
    for (const char* name : {"xyzrgbl_a.pcd", "xyzrgbl_b.pcd", "xyzrgbl_c.pcd"}) {
      const auto path = tmpFile(name);
      if (name[8] == 'a') w.writeASCII(path, c);
      else if (name[8] == 'b') w.writeBinary(path, c);
      else w.writeBinaryCompressed(path, c);
      QCOMPARE(compareWithPcl(path), QString());
      const Scan s = loadScan(path);
      QVERIFY(s.cloud->is_dense);
      QCOMPARE(s.gt_labels[5], 50u);
    }
    // Hand-written: float rgb, float / ushort labels, padding, xyz without colour, inf.
    const std::string head = "# .PCD v0.7\nVERSION 0.7\n";
    const auto f1 = tmpFile("float_rgb.pcd");
    writeBytes(f1, head + "FIELDS x y z rgb label\nSIZE 4 4 4 4 4\nTYPE F F F F F\nCOUNT 1 1 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n"
                          "1 2 3 4278190335 21.7\nnan 2 3 255 0.0\n");
    QCOMPARE(compareWithPcl(f1), QString());
    const auto f2 = tmpFile("ushort_label.pcd");
    writeBytes(f2, head + "FIELDS x y z label\nSIZE 4 4 4 2\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n"
                          "1 2 3 65535\n1 inf 3 20\n");
    QCOMPARE(compareWithPcl(f2), QString());
    QCOMPARE(loadScan(f2).gt_labels, (std::vector<std::uint32_t>{65535, 20}));
    QCOMPARE(loadScan(f2).cloud->points[0].r, std::uint8_t(128));  // no colour: mid grey
    const auto f3 = tmpFile("normals.pcd");
    pcl::PointCloud<pcl::PointXYZRGBNormal> n(3, 2);
    for (int i = 0; i < 6; ++i) { n[i].x = i; n[i].normal_x = 1; n[i].curvature = i == 4 ? NAN : 0.f; n[i].rgba = 0x11223344u * i; }
    w.writeBinary(f3, n);  // a NaN in a non-coordinate float makes PCL's cloud non-dense
    QCOMPARE(compareWithPcl(f3), QString());
    QVERIFY(!loadScan(f3).cloud->is_dense);
    w.writeBinaryCompressed(f3, n);
    QCOMPARE(compareWithPcl(f3), QString());
  }

  void plyEveryEncodingMatchesPcl() {
    const Cloud c = syntheticCloud(6, 4);
    pcl::PLYWriter w;
    const auto a = tmpFile("organized_ascii.ply"), b = tmpFile("organized_binary.ply");
    QCOMPARE(w.write(a, c, false), 0);
    QCOMPARE(w.write(b, c, true), 0);
    for (const auto& path : {a, b}) {
      QCOMPARE(compareWithPcl(path), QString());
      QCOMPARE(loadScan(path).cloud->height, 4u);  // PCL's camera element keeps the organization
    }
    // Hand-written: faces before the vertices, skipped properties, labels, rgb without alpha,
    // diffuse colours, big-endian.
    const auto f1 = tmpFile("faces.ply");
    writeBytes(f1, "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\nelement vertex 2\n"
                   "property float x\nproperty float y\nproperty float z\nproperty double q\nproperty uchar red\nproperty uchar green\n"
                   "property uchar blue\nproperty uint label\nend_header\n3 0 1 1\n1 2 3 0.5 10 20 30 7\n4 5 6 0.25 40 50 60 9\n");
    QCOMPARE(compareWithPcl(f1), QString());
    QCOMPARE(loadScan(f1).gt_labels, (std::vector<std::uint32_t>{7, 9}));
    const auto f2 = tmpFile("diffuse.ply");
    writeBytes(f2, "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
                   "property uchar diffuse_red\nproperty uchar diffuse_green\nproperty uchar diffuse_blue\nproperty ushort label\n"
                   "element face 2\nproperty list uchar int vertex_indices\nend_header\n1 2 3 10 20 30 5\nnan 5 6 40 50 60 6\n3 0 1 1\n2 1 0\n");
    QCOMPARE(compareWithPcl(f2), QString());
    // Big-endian binary with a face list after the vertices.
    std::string be = "ply\nformat binary_big_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
                     "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\nelement face 1\n"
                     "property list uchar int vertex_indices\nend_header\n";
    auto putf = [&](float f) { const std::uint32_t u = bits(f); for (int k = 3; k >= 0; --k) be.push_back(static_cast<char>(u >> (8 * k))); };
    for (int i = 0; i < 2; ++i) { putf(1.5f + i); putf(-2.f); putf(0.25f * i); be += std::string{char(1 + i), char(2), char(3), char(200)}; }
    be += std::string{char(3), 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1};
    const auto f3 = tmpFile("big_endian.ply");
    writeBytes(f3, be);
    QCOMPARE(compareWithPcl(f3), QString());
    QCOMPARE(loadScan(f3).cloud->points[1].rgba, 0xc8020203u);
  }

  void plyMalformedBodies() {
    const auto shortRow = tmpFile("short_row.ply");
    writeBytes(shortRow, "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\nelement vertex 2\n"
                         "property float x\nproperty float y\nproperty float z\nend_header\n3 0 1 1\n1 2 3\n4 5\n");
    QCOMPARE(test::expectLoadError<FormatError>(shortRow, "too short"), QString());
    const auto badList = tmpFile("bad_list.ply");
    writeBytes(badList, "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                        "element face 1\nproperty list uchar int vertex_indices\nend_header\n1 2 3\n9 0 1\n");
    QCOMPARE(test::expectLoadError<FormatError>(badList, "face"), QString());
    const auto cam = tmpFile("camera_mismatch.ply");
    writeBytes(cam, "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement camera 1\n"
                    "property int viewportx\nproperty int viewporty\nend_header\n1 2 3\n4 5 6\n1 2 3\n4 5 6\n3 2\n");
    QCOMPARE(test::expectLoadError<FormatError>(cam, "viewport"), QString());
  }

  void garbledViewpointIsRefused() {
    // PCL's reader refused it; the codec ignores the viewpoint, so the validation must.
    const auto path = tmpFile("viewpoint.pcd");
    writeBytes(path, "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
                     "VIEWPOINT a b\nPOINTS 1\nDATA ascii\n1 2 3\n");
    QCOMPARE(test::expectLoadError<FormatError>(path, "VIEWPOINT"), QString());
  }

  void savedPcdReadsBackInPcl() {
    const Cloud c = syntheticCloud(16, 9);
    std::vector<std::uint32_t> labels(c.size()), seg(c.size());
    for (std::size_t i = 0; i < c.size(); ++i) { labels[i] = static_cast<std::uint32_t>(i % 4 * 10); seg[i] = static_cast<std::uint32_t>(i * 7919u); }
    const auto path = tmpFile("saved.pcd");
    saveLabelledPcd(path, c, {{"label", &labels}, {"segment", &seg}});
    pcl::PCLPointCloud2 blob;
    pcl::PCDReader r;
    QCOMPARE(r.read(path, blob), 0);
    QCOMPARE(blob.width, 16u);
    QCOMPARE(blob.height, 9u);
    QCOMPARE(blob.fields.size(), std::size_t(6));
    QCOMPARE(blob.fields[3].name, std::string("rgba"));
    QCOMPARE(int(blob.fields[5].datatype), int(pcl::PCLPointField::UINT32));
    pcl::PointCloud<pcl::PointXYZRGBA> back;
    pcl::fromPCLPointCloud2(blob, back);
    for (std::size_t i = 0; i < c.size(); ++i) {
      QCOMPARE(bits(back[i].x), bits(c[i].x));
      QCOMPARE(bits(back[i].y), bits(c[i].y));
      QCOMPARE(bits(back[i].z), bits(c[i].z));
      QCOMPARE(back[i].rgba, c[i].rgba);
      std::uint32_t l, s;
      std::memcpy(&l, blob.data.data() + i * blob.point_step + blob.fields[4].offset, 4);
      std::memcpy(&s, blob.data.data() + i * blob.point_step + blob.fields[5].offset, 4);
      QCOMPARE(l, labels[i]);
      QCOMPARE(s, seg[i]);
    }
    QCOMPARE(compareWithPcl(path), QString());
  }

  void corruptCompressedBlocks() {
    const Cloud c = syntheticCloud(32, 24);
    std::vector<std::uint32_t> l(c.size(), 3);
    const auto good = tmpFile("good_compressed.pcd");
    saveLabelledPcd(good, c, {{"label", &l}});
    const std::string bytes = readBytes(good);
    const std::string tag = "DATA binary_compressed\n";
    const std::size_t start = bytes.find(tag) + tag.size();
    std::uint32_t sz[2];
    std::memcpy(sz, bytes.data() + start, 8);
    // Compressed size cut short, so the LZF stream ends inside a run.
    {
      std::string b = bytes;
      const std::uint32_t shorter = sz[0] / 2;
      std::memcpy(&b[start], &shorter, 4);
      const auto path = tmpFile("short_block.pcd");
      writeBytes(path, b);
      QCOMPARE(test::expectLoadError<FormatError>(path, "compressed block"), QString());
    }
    // A back reference pointing before the start of the output.
    {
      std::string b = bytes.substr(0, start + 8);
      // Literal runs (so the block is not refused by size alone), then a long back reference
      // reaching 8 KB before the start of the output.
      std::string block;
      for (int k = 0; k < 8; ++k) block += char(0x1f) + std::string(32, '\0');
      block += {char(0xff), char(0x00), char(0xff)};
      const std::uint32_t s0 = static_cast<std::uint32_t>(block.size());
      std::memcpy(&b[start], &s0, 4);
      b += block;
      const auto path = tmpFile("bad_reference.pcd");
      writeBytes(path, b);
      QCOMPARE(test::expectLoadError<FormatError>(path, "corrupt"), QString());
    }
    // Garbage in the middle of the block.
    {
      std::string b = bytes;
      for (std::size_t k = start + 8 + sz[0] / 3; k < start + 8 + sz[0] / 3 + 40; ++k) b[k] = static_cast<char>(0xff);
      const auto path = tmpFile("garbage_block.pcd");
      writeBytes(path, b);
      QCOMPARE(test::expectLoadError<FormatError>(path, "compressed block"), QString());
    }
  }

  void realScansMatchPcl() {
    for (const char* rel : {"mosd/learn/learn0.pcd", "mosd/learn/learn7.pcd", "mosd/learn/learn13.pcd", "mosd/learn/learn21.pcd"}) {
      RASOR_REQUIRE_DATA(rel);
      const auto path = test::dataFile(rel);
      QCOMPARE(compareWithPcl(path), QString());
      QVERIFY(loadScan(path).hasGroundTruth());
    }
    const QDir pcl_dir(test::dataRoot() + "/pcl");
    const auto files = pcl_dir.entryList({"*.pcd"}, QDir::Files);
    if (files.isEmpty() && !test::dataRequired()) QSKIP("no pcl/*.pcd");
    QVERIFY(!files.isEmpty());
    for (const auto& f : files) {
      const auto path = pcl_dir.filePath(f).toStdString();
      QCOMPARE(compareWithPcl(path), QString());
    }
  }

  void realScanSavesAndLoadsBack() {
    RASOR_REQUIRE_DATA("mosd/learn/learn0.pcd");
    const Scan s = loadScan(test::dataFile("mosd/learn/learn0.pcd"));
    const auto path = tmpFile("learn0_resaved.pcd");
    saveLabelledPcd(path, *s.cloud, {{"label", &s.gt_labels}});
    QCOMPARE(compareWithPcl(path), QString());
    const Scan back = loadScan(path);
    QCOMPARE(back.gt_labels, s.gt_labels);
    for (std::size_t i = 0; i < s.size(); ++i) {
      QCOMPARE(bits(back.cloud->points[i].x), bits(s.cloud->points[i].x));
      QCOMPARE(back.cloud->points[i].rgba, s.cloud->points[i].rgba);
    }
    // Timing, printed for the record (the bench measures it properly): ours against PCL's.
    const auto src = test::dataFile("mosd/learn/learn0.pcd");
    const double ours = medianMs(9, [&] { (void)loadScan(src); });
    const double theirs = medianMs(9, [&] { (void)pclRead(src); });
    const double save_ours = medianMs(9, [&] { saveLabelledPcd(path, *s.cloud, {{"label", &s.gt_labels}}); });
    qInfo("learn0 (640x480): loadScan %.2f ms, PCL read+convert %.2f ms; saveLabelledPcd %.2f ms", ours, theirs, save_ours);
  }
};

QTEST_GUILESS_MAIN(TestPcdCodec)
#include "tst_pcd_codec.moc"
