// rasor: the GUI. Opens the scan or scene given on the command line, or the bundled default scene.
#include <QApplication>
#include <QCommandLineParser>
#include <QSurfaceFormat>
#include <QTimer>

#include <iostream>

#include "widgets/cloud_view.h"
#include "widgets/main_window.h"
#include "widgets/parameter_options.h"
#include "widgets/replay_bench.h"
#include "core/common/build_info.h"
#include "core/common/error.h"
#include "core/segmentation/segmenter.h"
#include "core/selection/recursive.h"

int main(int argc, char** argv) {
  QCoreApplication::setApplicationName("rasor");
  QCoreApplication::setApplicationVersion(RASOR_VERSION);
  QCoreApplication::setOrganizationName("RASOR");

  QCommandLineParser parser;
  parser.setApplicationDescription("RASOR: segmentation of RGB-D point clouds (PCD, PLY, scene folders)");
  const QCommandLineOption help = parser.addHelpOption();
  const QCommandLineOption version = parser.addVersionOption();
  parser.addPositionalArgument("path", "Scan (.pcd, .ply), scene folder, scene.json or scene description "
                                       "(default: the bundled tabletop scene)",
                               "[path]");
  QCommandLineOption screenshot("screenshot", "Render, save the window as a PNG to FILE and quit.", "FILE");
  QCommandLineOption algorithm("algorithm", "Segmentation algorithm (registry name).", "NAME");
  QCommandLineOption mode("mode", "Colour by rgb, segments, gt or diag (default: segments).", "MODE", "segments");
  QCommandLineOption size("size", "Window size WxH (default 1280x800).", "WxH", "1280x800");
  QCommandLineOption model("model", "VFH recognition model (rasor-cli train): label recognised segments.", "FILE");
  QCommandLineOption params("params", "Parameter-set JSON file (as rasor-cli segment --params); selects its algorithm "
                                      "unless --algorithm is given.", "FILE");
  QCommandLineOption set("set", "Override one parameter: key=value (repeatable, as rasor-cli segment --set).", "KEY=VALUE");
  QCommandLineOption bench_replay("bench-replay", "Replay FOLDER looped at 30 Hz in the real window, print frames/s "
                                                  "received, segmented and shown and stage medians, quit.", "FOLDER");
  QCommandLineOption display_only("display-only", "Show streamed frames without segmenting them (also for "
                                                  "--bench-replay); parameter edits still segment the shown frame.");
  QCommandLineOption bench_seconds("seconds", "Length of --bench-replay (default 20 s).", "N", "20");
  QCommandLineOption selector("selector", "Let this selector (rasor-cli train-selector) choose algorithm and parameter "
                                          "set per scan, as rasor-cli segment --selector.", "FILE");
  QCommandLineOption refine("refine", "Segment candidates the model does not recognise again with ALG (its defaults), "
                                      "as rasor-cli segment --refine; needs --model.", "ALG");
  QCommandLineOption depth("depth", "Refinement levels below the scene for --refine.", "N");
  QCommandLineOption min_points("min-points", "Candidates with fewer points are not refined (--refine).", "N");
  parser.addOptions({screenshot, algorithm, mode, size, model, params, set, bench_replay, bench_seconds, display_only,
                     selector, refine, depth, min_points});

  // --help and --version must work without a display, i.e. before the QApplication exists.
  for (int i = 1; i < argc; ++i) {
    const QString a = QString::fromLocal8Bit(argv[i]);
    if (help.names().contains(a.mid(a.startsWith("--") ? 2 : 1)) && a.startsWith('-')) {
      std::cout << parser.helpText().replace("<executable_name>", "rasor").toStdString();
      return 0;
    }
    if (a == "--version" || a == "-v") {
      std::cout << "rasor " << RASOR_VERSION << std::endl;
      return 0;
    }
  }

  // Must precede the QApplication so that every context Qt creates has this format.
  QSurfaceFormat::setDefaultFormat(rasor::CloudView::defaultFormat());
  QApplication app(argc, argv);
  parser.process(app);

  const QString path = parser.positionalArguments().isEmpty()
                           ? QString::fromStdString(rasor::resourceRoot() + "/scenes/tabletop/default.json")
                           : parser.positionalArguments().front();
  const QString shot = parser.value(screenshot);
  const bool batch = !shot.isEmpty() || parser.isSet(bench_replay);

  rasor::MainWindow window;
  window.setErrorDialogsEnabled(!batch);
  const QStringList wh = parser.value(size).split('x');
  const bool size_ok = wh.size() == 2 && wh[0].toInt() > 0 && wh[1].toInt() > 0;
  if (parser.isSet(size) && !size_ok) {
    std::cerr << "rasor: --size must be WIDTHxHEIGHT, e.g. 1280x720" << std::endl;
    return 2;
  }
  if (size_ok) window.resize(wh[0].toInt(), wh[1].toInt());
  if (parser.isSet(algorithm) && !window.setAlgorithm(parser.value(algorithm))) {
    std::cerr << "rasor: unknown algorithm '" << parser.value(algorithm).toStdString() << "'" << std::endl;
    return 2;
  }
  if (parser.isSet(params) || parser.isSet(set)) {
    // The same parsing and validation as rasor-cli segment: unknown keys, ranges and cross-field
    // rules fail here, naming the file or the key.
    try {
      std::vector<std::string> assignments;
      for (const QString& a : parser.values(set)) assignments.push_back(a.toStdString());
      const rasor::ParameterSet chosen =
          rasor::parameterSetFromOptions(parser.value(algorithm).toStdString(), parser.value(params).toStdString(),
                                         assignments, window.algorithm().toStdString());
      const QString origin = parser.isSet(params) ? parser.value(params) : QString("--set");
      window.adoptParameterSet(chosen, origin + (assignments.empty() ? QString() : " " + parser.values(set).join(" ")));
    } catch (const rasor::Error& e) {
      std::cerr << "rasor: " << e.what() << std::endl;
      return 2;
    }
  }
  const QString m = parser.value(mode).toLower();
  if (m == "diag" || m == "diagnostics")
    window.setDisplayMode(rasor::MainWindow::DisplayMode::Diagnostics);
  else if (m == "rgb")
    window.setDisplayMode(rasor::MainWindow::DisplayMode::Rgb);
  else if (m == "gt")
    window.setDisplayMode(rasor::MainWindow::DisplayMode::GroundTruth);
  else if (m != "segments") {
    std::cerr << "rasor: --mode must be rgb, segments, gt or diag" << std::endl;
    return 2;
  }
  // The error is reported (stderr, and a message box when interactive); the window still opens.
  if (parser.isSet(model) && !window.loadRecognitionModel(parser.value(model)) && batch) return 2;
  if (parser.isSet(selector) && !window.openSelector(parser.value(selector)) && batch) return 2;
  if (parser.isSet(refine)) {
    const rasor::RecursionOptions defaults;
    bool depth_ok = true, min_ok = true;
    const int d = parser.isSet(depth) ? parser.value(depth).toInt(&depth_ok) : defaults.max_depth;
    const int n = parser.isSet(min_points) ? parser.value(min_points).toInt(&min_ok) : defaults.min_points;
    if (!parser.isSet(model)) {
      std::cerr << "rasor: --refine needs a recognition model (--model)" << std::endl;
      return 2;
    }
    if (!depth_ok || d < 1 || d > rasor::kMaxRecursionDepth || !min_ok || n < 1 || n > rasor::kMaxRecursionMinPoints) {
      std::cerr << "rasor: --depth must be 1.." << rasor::kMaxRecursionDepth << " and --min-points 1.."
                << rasor::kMaxRecursionMinPoints << std::endl;
      return 2;
    }
    if (!window.setRefinement(parser.value(refine), d, n)) {
      std::cerr << "rasor: --refine: unknown algorithm '" << parser.value(refine).toStdString()
                << "', or the recognition model could not be read" << std::endl;
      return 2;
    }
  }
  if (!batch) window.restoreSettings();
  // An explicit --size wins over the saved geometry.
  if (!batch && parser.isSet(size)) window.resize(wh[0].toInt(), wh[1].toInt());
  window.show();

  if (parser.isSet(display_only)) window.setStreamSegmentation(false);
  if (parser.isSet(bench_replay))
    return rasor::benchReplay(app, window, parser.value(bench_replay), parser.value(bench_seconds).toDouble(),
                              !parser.isSet(display_only));
  if (!batch) {
    // Read on a worker thread: the window is up and responsive while the scene loads.
    window.openPathAsync(path);
    return app.exec();
  }
  const bool opened = window.openPath(path);
  if (!opened) return 1;

  // Screenshot mode: wait for the first segmentation (or its failure), let the view paint, save.
  int rc = 0;
  auto save = [&] {
    window.cloudView()->grabImage();  // forces a GL frame before the window is grabbed
    const QImage img = window.grab().toImage();
    if (img.isNull() || !img.save(shot, "PNG")) {
      std::cerr << "rasor: " << shot.toStdString() << ": cannot write the screenshot" << std::endl;
      rc = 1;
    } else {
      std::cout << "wrote " << shot.toStdString() << " (" << img.width() << "x" << img.height() << ")" << std::endl;
    }
    app.quit();
  };
  QObject::connect(&window, &rasor::MainWindow::segmentationShown, &app, [&] { QTimer::singleShot(300, &app, save); });
  QObject::connect(&window, &rasor::MainWindow::errorReported, &app, [&](const QString&) {
    rc = 1;
    app.quit();
  });
  QTimer::singleShot(120000, &app, [&] {
    std::cerr << "rasor: no segmentation within 120 s; screenshot not written" << std::endl;
    rc = 1;
    app.quit();
  });
  app.exec();
  return rc;
}
