// rasor-cli: every capability of RASOR from the command line. Each subcommand lives in its own
// file (see commands.h); this main only assembles them and turns errors into one stderr line
// and the documented exit code (commands.h, README "Exit codes").
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>

#include "app/rasor-cli/commands.h"

// Declared here, not in commands.h, so that adding it recompiles this unit only.
namespace rasor::cli {
void addTrainGroupingCommand(CLI::App& app);
}
#include "core/common/build_info.h"
#include "core/common/error.h"
#include "core/common/memory.h"

namespace {
// Exit codes (README "Exit codes and bad input"); every failure is also one stderr line.
/// Bad input: malformed or out-of-range content, unknown algorithm, bad option, interrupted.
constexpr int kExitBadInput = 1;
/// A bug: an exception no input check anticipated (the line starts with "internal error").
constexpr int kExitInternal = 2;
/// I/O: a file or folder missing, unreadable, not a regular file, or not writable (disk full).
constexpr int kExitIo = 3;
}  // namespace

int main(int argc, char** argv) {
  rasor::preferHugePagesForLargeBuffers();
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
  rasor::cli::addTrainGroupingCommand(app);
  rasor::cli::addCrossvalCommand(app);
  rasor::cli::addExportAslibCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // One line, like every other failure, instead of CLI11's message plus a hint line.
    std::cerr << "rasor-cli: " << e.what() << " (see --help)\n";
    return kExitBadInput;
  } catch (const rasor::IoError& e) {
    std::cerr << "rasor-cli: " << e.what() << "\n";
    return kExitIo;
  } catch (const rasor::SensorError& e) {
    std::cerr << "rasor-cli: " << e.what() << "\n";
    return kExitIo;
  } catch (const rasor::Error& e) {
    std::cerr << "rasor-cli: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::filesystem::filesystem_error& e) {
    std::cerr << "rasor-cli: " << e.what() << "\n";  // names the path(s) itself
    return kExitIo;
  } catch (const std::bad_alloc&) {
    std::cerr << "rasor-cli: internal error: out of memory\n";
    return kExitInternal;
  } catch (const std::exception& e) {
    std::cerr << "rasor-cli: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
  return 0;
}
