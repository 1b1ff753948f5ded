// Loading validates everything: each broken file is a rasor::Error naming the file and problem.
#include <QtTest>

#include <cmath>
#include <pcl/io/pcd_io.h>
#include <set>
#include <filesystem>
#include <cstring>
#include <fstream>
#include <iterator>

#include "common/load_error.h"
#include "common/testdata.h"
#include "core/common/error.h"
#include "core/io/scan.h"
#include "core/io/scene.h"

using namespace rasor;

namespace {
std::string tmpFile(const std::string& name) { return test::outputPath(QString::fromStdString("io_" + name)); }

void writeText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

Cloud organizedCloud(int w, int h) {
  Cloud c;
  c.width = w;
  c.height = h;
  c.resize(static_cast<std::size_t>(w) * h);
  c.width = w;
  c.height = h;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      auto& p = c.at(u, v);
      p.x = 0.01f * u;
      p.y = 0.01f * v;
      p.z = 1.0f;
      p.r = static_cast<std::uint8_t>(u * 10);
      p.g = static_cast<std::uint8_t>(v * 10);
      p.b = 7;
      p.a = 255;
    }
  return c;
}

}  // namespace

class TestIo : public QObject {
  Q_OBJECT
 private slots:
  void roundTripKeepsOrganizationAndLabels() {
    Cloud c = organizedCloud(8, 6);
    c.at(3, 2).x = NAN;
    std::vector<std::uint32_t> labels(c.size());
    for (std::size_t i = 0; i < labels.size(); ++i) labels[i] = static_cast<std::uint32_t>(i % 5 * 10);
    const auto path = tmpFile("roundtrip.pcd");
    saveLabelledPcd(path, c, {{"label", &labels}});
    const Scan s = loadScan(path);
    QCOMPARE(s.cloud->width, 8u);
    QCOMPARE(s.cloud->height, 6u);
    QVERIFY(s.organized());
    QCOMPARE(s.gt_labels, labels);
    QCOMPARE(s.validCount(), c.size() - 1);
    QVERIFY(std::isnan(s.cloud->at(3, 2).x));
    QCOMPARE(int(s.cloud->at(5, 1).r), 50);
    QCOMPARE(s.fields, (std::vector<std::string>{"x", "y", "z", "rgba", "label"}));
    QVERIFY(!std::filesystem::exists(path + ".part"));
  }

  void groundTruthObjectsFollowMosdConvention() {
    Scan s;
    s.gt_labels = {0, 1, 5, 9, 20, 21, 29, 30, 45};
    QCOMPARE(s.groundTruthObjects(), (std::vector<std::uint32_t>{0, 0, 0, 0, 1, 1, 1, 2, 3}));
  }

  void missingFile() { QCOMPARE(test::expectLoadError<IoError>(tmpFile("nope.pcd"), "does not exist"), QString()); }

  void truncatedBinaryPcd() {
    Cloud c = organizedCloud(20, 10);
    const auto good = tmpFile("good_binary.pcd");
    pcl::PCDWriter w;
    QCOMPARE(w.writeBinary(good, c), 0);
    const auto size = std::filesystem::file_size(good);
    const auto bad = tmpFile("truncated_binary.pcd");
    std::filesystem::copy_file(good, bad, std::filesystem::copy_options::overwrite_existing);
    std::filesystem::resize_file(bad, size - 300);
    QCOMPARE(test::expectLoadError<FormatError>(bad, "truncated"), QString());
  }

  void truncatedCompressedPcd() {
    Cloud c = organizedCloud(20, 10);
    const auto path = tmpFile("truncated_compressed.pcd");
    std::vector<std::uint32_t> l(c.size(), 1);
    saveLabelledPcd(path, c, {{"label", &l}});
    // PCL pads compressed files to a page; cut inside the compressed block itself.
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    const std::string tag = "DATA binary_compressed\n";
    const auto start = bytes.find(tag) + tag.size();
    std::uint32_t compressed = 0;
    std::memcpy(&compressed, bytes.data() + start, 4);
    std::filesystem::resize_file(path, start + 8 + compressed / 2);
    QCOMPARE(test::expectLoadError<FormatError>(path, "truncated"), QString());
  }

  void lyingPointsCount() {
    const auto path = tmpFile("lying.pcd");
    writeText(path,
              "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
              "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1000\nDATA ascii\n1 2 3\n4 5 6\n7 8 9\n");
    QCOMPARE(test::expectLoadError<FormatError>(path, "POINTS"), QString());
  }

  void asciiRowsMissing() {
    const auto path = tmpFile("short_ascii.pcd");
    writeText(path,
              "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 5\nHEIGHT 1\nPOINTS 5\nDATA ascii\n1 2 3\n4 5 6\n");
    QCOMPARE(test::expectLoadError<FormatError>(path, "truncated"), QString());
  }

  void malformedHeader() {
    const auto path = tmpFile("garbage.pcd");
    writeText(path, "this is not a point cloud\nat all\n");
    QCOMPARE(test::expectLoadError<FormatError>(path, "header"), QString());
    const auto nofields = tmpFile("noxyz.pcd");
    writeText(nofields, "VERSION 0.7\nFIELDS a b\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2\n");
    QCOMPARE(test::expectLoadError<FormatError>(nofields, "x, y and z"), QString());
  }

  void nanOnlyCloud() {
    Cloud c = organizedCloud(4, 4);
    for (auto& p : c.points) p.x = p.y = p.z = NAN;
    const auto path = tmpFile("nan_only.pcd");
    saveLabelledPcd(path, c, {});
    QCOMPARE(test::expectLoadError<FormatError>(path, "NaN"), QString());
  }

  void plyAsciiAndTruncated() {
    const auto good = tmpFile("good.ply");
    writeText(good,
              "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
              "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n"
              "0 0 1 255 0 0\n0.1 0 1 0 255 0\n0 0.1 1 0 0 255\n");
    const Scan s = loadScan(good);
    QCOMPARE(s.size(), std::size_t(3));
    QCOMPARE(int(s.cloud->points[1].g), 255);
    const auto bad = tmpFile("truncated.ply");
    writeText(bad,
              "ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\nproperty float y\n"
              "property float z\nend_header\n0123456789");
    QCOMPARE(test::expectLoadError<FormatError>(bad, "truncated"), QString());
    const auto notply = tmpFile("not.ply");
    writeText(notply, "hello\n");
    QCOMPARE(test::expectLoadError<FormatError>(notply, "ply"), QString());
  }

  void unsupportedExtension() {
    const auto path = tmpFile("cloud.xyz");
    writeText(path, "1 2 3\n");
    QCOMPARE(test::expectLoadError<FormatError>(path, "extension"), QString());
  }

  void sceneFolderWithSceneJson() {
    namespace fs = std::filesystem;
    const fs::path dir = tmpFile("scene_dir");
    fs::remove_all(dir);
    fs::create_directories(dir);
    Cloud c = organizedCloud(4, 3);
    saveLabelledPcd((dir / "a.pcd").string(), c, {});
    Scene scene;
    scene.name = "demo";
    scene.group = "tabletop";
    scene.annotation = {"PRINGLES", "PFANNER"};
    scene.up = Eigen::Vector3f(0, -0.8f, 0.6f);
    scene.up_known = true;
    scene.scan_files = {"a.pcd"};
    saveSceneJson(scene, dir.string());
    const Scene back = openScene(dir.string());
    QCOMPARE(back.name, std::string("demo"));
    QCOMPARE(back.annotation, scene.annotation);
    QCOMPARE(back.scanCount(), std::size_t(1));
    const Scan s = back.scan(0);
    QVERIFY(s.up_known);
    QVERIFY((s.up - scene.up.normalized()).norm() < 1e-5f);
  }

  void badSceneJson() {
    namespace fs = std::filesystem;
    const fs::path dir = tmpFile("bad_scene");
    fs::create_directories(dir);
    writeText((dir / "scene.json").string(), "{\"name\": \"x\", \"scans\": [1, 2]");
    try {
      openScene(dir.string());
      QFAIL("no exception");
    } catch (const FormatError& e) {
      QVERIFY2(QString(e.what()).contains("scene.json") && QString(e.what()).contains("JSON"), e.what());
    }
    writeText((dir / "scene.json").string(), "{\"name\": \"x\", \"scans\": [1, 2]}");
    try {
      openScene(dir.string());
      QFAIL("no exception");
    } catch (const FormatError& e) {
      QVERIFY2(QString(e.what()).contains("scans"), e.what());
    }
  }

  void realMosdScanHasGroundTruth() {
    RASOR_REQUIRE_DATA("mosd/learn/learn0.pcd");
    const Scan s = loadScan(test::dataFile("mosd/learn/learn0.pcd"));
    QCOMPARE(s.cloud->width, 640u);
    QCOMPARE(s.cloud->height, 480u);
    QVERIFY(s.hasGroundTruth());
    std::set<std::uint32_t> objects;
    for (auto id : s.groundTruthObjects())
      if (id) objects.insert(id);
    QVERIFY(objects.size() >= 1);
  }
};

QTEST_APPLESS_MAIN(TestIo)
#include "tst_io.moc"
