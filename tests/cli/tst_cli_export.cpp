// Exports for other tools: `segment` to PLY with label properties and to a 16-bit label PNG
// (checked pixel by pixel against the PCD output of the same run), and `export-aslib` of a small
// sweep (ASlib scenario files with one run per experiment and folds by scene group).
#include <QImage>
#include <QtTest>

#include <filesystem>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/cli_runner.h"
#include "common/testdata.h"
#include "core/common/build_info.h"
#include "core/io/scan.h"

using namespace rasor;
namespace fs = std::filesystem;

namespace {

QString q(const std::string& s) { return QString::fromStdString(s); }

std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// Data lines of an ARFF file (after @DATA).
std::vector<std::string> arffRows(const std::string& path) {
  std::istringstream in(readAll(path));
  std::vector<std::string> rows;
  bool data = false;
  for (std::string line; std::getline(in, line);) {
    if (data && !line.empty()) rows.push_back(line);
    if (line == "@DATA") data = true;
  }
  return rows;
}

}  // namespace

class TestCliExport : public QObject {
  Q_OBJECT
  std::string dir_;

 private slots:
  void initTestCase() {
    dir_ = test::outputPath("cli_export");
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }

  void plyAndLabelPng() {
    RASOR_REQUIRE_DATA("mosd/learn/learn3.pcd");
    const std::string in = test::dataFile("mosd/learn/learn3.pcd");
    auto r = test::cli({"segment", "-a", "cbs", "-i", q(in), "-o", q(dir_ + "/seg.pcd")});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    r = test::cli({"segment", "-a", "cbs", "-i", q(in), "-o", q(dir_ + "/seg.ply"), "--label-png", q(dir_ + "/seg.png")});
    QVERIFY2(r.code == 0, qPrintable(r.err));

    const Scan pcd = loadScan(dir_ + "/seg.pcd");
    const auto labels = pcd.gt_labels;  // the `label` field of a PCD reads back as ground truth
    QCOMPARE(labels.size(), std::size_t(307200));
    // PLY: header with the label fields, one binary vertex per pixel.
    const std::string ply = readAll(dir_ + "/seg.ply");
    const auto end = ply.find("end_header\n");
    QVERIFY(end != std::string::npos);
    const std::string header = ply.substr(0, end);
    QVERIFY2(header.find("element vertex 307200") != std::string::npos, header.c_str());
    QVERIFY(header.find("property uint label\nproperty uint segment") != std::string::npos);
    QCOMPARE(ply.size() - end - 11, std::size_t(307200) * (16 + 8));
    std::uint32_t some = 0;
    for (std::size_t i = 0; i < labels.size(); i += 997) {
      std::uint32_t v = 0;
      std::memcpy(&v, ply.data() + end + 11 + i * 24 + 16, 4);
      QCOMPARE(v, labels[i]);
      some += v != 0;
    }
    QVERIFY(some > 0);  // objects were found and exported, not just zeros

    // PNG: 640x480, 16 bit, the same labels.
    QImage png(q(dir_ + "/seg.png"));
    QCOMPARE(png.size(), QSize(640, 480));
    QCOMPARE(png.format(), QImage::Format_Grayscale16);
    std::size_t differing = 0;
    for (int y = 0; y < 480; ++y) {
      const auto* row = reinterpret_cast<const quint16*>(png.constScanLine(y));
      for (int x = 0; x < 640; ++x) differing += row[x] != labels[static_cast<std::size_t>(y) * 640 + x];
    }
    QCOMPARE(differing, std::size_t(0));
  }

  /// render-png writes the scan's own colours (libpng, no VTK) with invalid depth black, top row first.
  void renderPngIsTheScanColour() {
    const std::string scene = sourceDir() + "/scenes/tabletop/default.json";
    const std::string png_path = dir_ + "/render.png";
    const auto r = test::cli({"render-png", q(scene), "-o", q(png_path), "--scan", "1"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY(!fs::exists(dir_ + "/scan.pcd"));
    // The same scan, rendered by synth into a folder.
    const auto s = test::cli({"synth", q(scene), "-o", q(dir_ + "/synth"), "-n", "2"});
    QVERIFY2(s.code == 0, qPrintable(s.err));
    std::string pcd;
    for (const auto& e : fs::directory_iterator(dir_ + "/synth"))
      if (e.path().extension() == ".pcd" && (pcd.empty() || e.path().string() > pcd)) pcd = e.path().string();
    QVERIFY(!pcd.empty());
    const Scan scan = loadScan(pcd);
    QImage png(q(png_path));
    QCOMPARE(png.size(), QSize(int(scan.cloud->width), int(scan.cloud->height)));
    std::size_t black = 0, wrong = 0;
    for (std::size_t i = 0; i < scan.cloud->size(); ++i) {
      const auto& p = (*scan.cloud)[i];
      const QRgb c = png.pixel(int(i % scan.cloud->width), int(i / scan.cloud->width));
      const bool valid = std::isfinite(p.z);
      black += !valid;
      wrong += valid ? (qRed(c) != p.r || qGreen(c) != p.g || qBlue(c) != p.b) : (c & 0xffffff) != 0;
    }
    QCOMPARE(wrong, std::size_t(0));
    QVERIFY(black > 0 && black < scan.cloud->size() / 2);  // shadows and dropouts, mostly valid
  }

  void labelPngNeedsOrganizedCloud() {
    RASOR_REQUIRE_DATA("pcl/milk.pcd");
    const auto r = test::cli({"segment", "-a", "euclidean", "-i", q(test::dataFile("pcl/milk.pcd")), "-o",
                              q(dir_ + "/milk.pcd"), "--label-png", q(dir_ + "/milk.png")});
    QCOMPARE(r.code, 1);
    QVERIFY2(r.err.contains("milk.png") && r.err.contains("organized"), qPrintable(r.err));
    QVERIFY(!fs::exists(dir_ + "/milk.png"));
  }

  void aslibScenario() {
    RASOR_REQUIRE_DATA("mosd/learn/learn40.pcd");
    const std::string def = dir_ + "/def.json";
    std::ofstream(def) << nlohmann::json{
        {"name", "aslib-test"},
        {"algorithm", "cbs"},
        {"grid", {{"point_color_threshold", {12, 30}}}},
        {"scenes", {test::dataFile("mosd/learn/learn0.pcd"), test::dataFile("mosd/learn/learn20.pcd"),
                    test::dataFile("mosd/learn/learn40.pcd")}},
        {"scores", {"overlap_f"}}}.dump();
    auto r = test::cli({"sweep", q(def), "--out", q(dir_ + "/sweep"), "--jobs", "2", "-q"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    r = test::cli({"export-aslib", q(dir_ + "/sweep"), "--out", q(dir_ + "/scenario")});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.out.contains("2 algorithms, 3 instances, 6 runs, 3 folds"), qPrintable(r.out));
    const auto runs = arffRows(dir_ + "/scenario/algorithm_runs.arff");
    QCOMPARE(runs.size(), std::size_t(6));
    for (const auto& row : runs) QVERIFY2(row.find("'cbs/") != std::string::npos && row.rfind(",ok") == row.size() - 3, row.c_str());
    QCOMPARE(arffRows(dir_ + "/scenario/feature_values.arff").size(), std::size_t(3));
    QCOMPARE(arffRows(dir_ + "/scenario/cv.arff").size(), std::size_t(3));
    const std::string desc = readAll(dir_ + "/scenario/description.txt");
    QVERIFY(desc.find("performance_measures: [overlap_f, runtime]") != std::string::npos);
    QVERIFY(desc.find("maximize: [true, false]") != std::string::npos);

    r = test::cli({"export-aslib", q(dir_ + "/sweep"), "--out", q(dir_ + "/bad"), "--score", "boundary_f"});
    QCOMPARE(r.code, 1);
    QVERIFY2(r.err.contains("boundary_f") && r.err.contains("sweep"), qPrintable(r.err));
  }
};

QTEST_GUILESS_MAIN(TestCliExport)
#include "tst_cli_export.moc"
