// rasor-cli: every capability of RASOR from the command line. Each subcommand lives in its own
// file (see commands.h); this main only assembles them and turns errors into one stderr line.
#include <CLI/CLI.hpp>
#include <iostream>

#include "app/rasor-cli/commands.h"
#include "core/common/build_info.h"
#include "core/common/error.h"

int main(int argc, char** argv) {
  CLI::App app{"RASOR - Recurring Adaptive Segmentation and Object Recognition (version " RASOR_VERSION ")"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("rasor-cli " RASOR_VERSION " (resources: ") + rasor::resourceRoot() + ")");
  rasor::cli::addInfoCommand(app);
  rasor::cli::addAlgorithmsCommand(app);
  rasor::cli::addSegmentCommand(app);
  rasor::cli::addSynthCommand(app);
  rasor::cli::addSynthTurntableCommand(app);
  rasor::cli::addRenderPngCommand(app);
  rasor::cli::addEvaluateCommand(app);
  rasor::cli::addBenchCommand(app);
  rasor::cli::addSweepCommand(app);
  rasor::cli::addAnalyzeCommand(app);
  rasor::cli::addTrainCommand(app);
  rasor::cli::addRecognizeCommand(app);
  rasor::cli::addScoreCommand(app);
  rasor::cli::addBenchRecognitionCommand(app);
  rasor::cli::addSelectCommands(app);
  rasor::cli::addCrossvalCommand(app);
  rasor::cli::addExportAslibCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const rasor::Error& e) {
    std::cerr << "rasor-cli: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "rasor-cli: internal error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
