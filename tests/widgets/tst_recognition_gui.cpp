// Recognition in the GUI: a model loaded into the main window labels the recognised segments of
// the bundled default scene and shows the recognition score against its annotation; a corrupt
// model file is reported by name and changes nothing.
#include <QtTest>

#include <QTemporaryDir>
#include <fstream>

#include "core/common/build_info.h"
#include "common/default_scene_model.h"
#include "core/recognition/model.h"
#include "core/synth/turntable.h"
#include "widgets/main_window.h"

using namespace rasor;

namespace {
constexpr int kWaitMs = 120000;
}

class TstRecognitionGui : public QObject {
  Q_OBJECT
  QTemporaryDir dir_;
  QString model_path_;

 private slots:
  void initTestCase() {
    const VfhModel model = test::defaultSceneModel();
    model_path_ = dir_.filePath("default.vfh");
    model.save(model_path_.toStdString());
  }

  void labelsAndScoreTheDefaultScene() {
    MainWindow w;
    w.setErrorDialogsEnabled(false);
    QVERIFY(w.setAlgorithm("sci"));
    QVERIFY(w.loadRecognitionModel(model_path_));
    QSignalSpy shown(&w, &MainWindow::segmentationShown);
    QVERIFY(w.openPath(QString::fromStdString(rasor::sourceDir()) + "/scenes/tabletop/default.json"));
    QVERIFY(shown.wait(kWaitMs));
    const Segmentation* seg = w.currentSegmentation();
    QVERIFY(seg);
    // One recognition per object candidate, left to right.
    QCOMPARE(w.recognitions().size(), seg->objectCount());
    for (std::size_t i = 1; i < w.recognitions().size(); ++i)
      QVERIFY(w.recognitions()[i - 1].centroid.x() <= w.recognitions()[i].centroid.x());
    int known = 0;
    QString names;
    for (const auto& r : w.recognitions()) {
      known += r.known ? 1 : 0;
      names += QString(" %1 (Q %2)").arg(r.known ? QString::fromStdString(r.name) : QString("unknown")).arg(r.q, 0, 'f', 1);
    }
    qInfo("recognised left to right:%s; score %.2f of %d", qPrintable(names),
          w.recognitionScore() ? w.recognitionScore()->score : -1.0, int(w.currentScene().annotation.size()));
    QVERIFY2(known >= 2, qPrintable(QString("%1 of %2 recognised").arg(known).arg(w.recognitions().size())));
    // The scene has an annotation, so a score is shown; it can never exceed the annotated count.
    QVERIFY(w.recognitionScore().has_value());
    QCOMPARE(w.recognitionScore()->annotated, int(w.currentScene().annotation.size()));
    QVERIFY(w.recognitionScore()->score > 0.0);
    QVERIFY(w.recognitionScore()->score <= w.recognitionScore()->annotated);
  }

  void corruptModelIsReported() {
    const QString bad = dir_.filePath("broken.vfh");
    {
      std::ifstream in(model_path_.toStdString(), std::ios::binary);
      std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      std::ofstream out(bad.toStdString(), std::ios::binary);
      out << bytes.substr(0, bytes.size() / 2);
    }
    MainWindow w;
    w.setErrorDialogsEnabled(false);
    QVERIFY(!w.loadRecognitionModel(bad));
    QVERIFY2(w.lastError().contains("broken.vfh"), qPrintable(w.lastError()));
    QVERIFY(!w.worker()->recognitionModel());
  }
};

QTEST_MAIN(TstRecognitionGui)
#include "tst_recognition_gui.moc"
