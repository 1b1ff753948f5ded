// The GUI opens the generated scene library: one scene description of every group through the
// same path File > Open takes, with its annotation, ground truth available as a display mode,
// and a segmentation shown.
#include <QComboBox>
#include <QtTest>

#include <algorithm>
#include <filesystem>

#include "core/common/build_info.h"
#include "widgets/main_window.h"

using namespace rasor;
namespace fs = std::filesystem;

namespace {
constexpr int kWaitMs = 60000;
}

class TstSceneBrowser : public QObject {
  Q_OBJECT
 private slots:
  void opensOneSceneOfEveryGroup_data() {
    QTest::addColumn<QString>("path");
    const fs::path root = fs::path(rasor::sourceDir()) / "scenes";
    std::vector<fs::path> groups;
    for (const auto& e : fs::directory_iterator(root))
      if (e.is_directory()) groups.push_back(e.path());
    std::sort(groups.begin(), groups.end());
    for (const auto& g : groups) {
      std::vector<fs::path> scenes;
      for (const auto& e : fs::directory_iterator(g))
        if (e.path().extension() == ".json") scenes.push_back(e.path());
      if (scenes.empty()) continue;
      std::sort(scenes.begin(), scenes.end());
      QTest::newRow(g.filename().string().c_str()) << QString::fromStdString(scenes.back().string());
    }
    QVERIFY(groups.size() >= 10);
  }

  void opensOneSceneOfEveryGroup() {
    QFETCH(QString, path);
    MainWindow w;
    w.setErrorDialogsEnabled(false);
    QVERIFY(w.setAlgorithm("sci"));
    QSignalSpy shown(&w, &MainWindow::segmentationShown);
    QVERIFY2(w.openPath(path), qPrintable(w.lastError()));
    QVERIFY(!w.currentScene().annotation.empty());
    QVERIFY(w.currentScan()->hasGroundTruth());
    QCOMPARE(w.currentScan()->size(), std::size_t(640 * 480));

    // Ground truth is offered as a display mode and can be chosen.
    QComboBox* modes = w.displayModeCombo();
    const int gt = static_cast<int>(MainWindow::DisplayMode::GroundTruth);
    QVERIFY(gt < modes->count());
    QVERIFY(modes->model()->flags(modes->model()->index(gt, 0)) & Qt::ItemIsEnabled);
    modes->setCurrentIndex(gt);
    QCOMPARE(w.displayMode(), MainWindow::DisplayMode::GroundTruth);

    QVERIFY(shown.wait(kWaitMs));
    QVERIFY(w.currentSegmentation() != nullptr);
  }
};

QTEST_MAIN(TstSceneBrowser)
#include "tst_scene_browser.moc"
