#pragma once
/// Each rasor-cli subcommand lives in its own file and registers itself on the CLI11 app here.
#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace rasor {
struct RecognitionParams;
}

namespace rasor::cli {

/// Comma-separated names ("A,B,,C" -> A, B, C; empty items dropped).
std::vector<std::string> splitNames(const std::string& s);
/// The recognition options every recognising command shares (-k, --size-tolerance).
void addRecognitionOptions(CLI::App* cmd, RecognitionParams& params);

void addInfoCommand(CLI::App& app);
void addSynthCommand(CLI::App& app);
void addSynthTurntableCommand(CLI::App& app);
void addRenderPngCommand(CLI::App& app);
void addSegmentCommand(CLI::App& app);
void addAlgorithmsCommand(CLI::App& app);
void addEvaluateCommand(CLI::App& app);
void addBenchCommand(CLI::App& app);
void addSweepCommand(CLI::App& app);
void addAnalyzeCommand(CLI::App& app);
void addTrainCommand(CLI::App& app);
void addRecognizeCommand(CLI::App& app);
void addScoreCommand(CLI::App& app);
void addBenchRecognitionCommand(CLI::App& app);
void addSelectCommands(CLI::App& app);  // train-selector, select
void addCrossvalCommand(CLI::App& app);
void addExportAslibCommand(CLI::App& app);

}  // namespace rasor::cli
