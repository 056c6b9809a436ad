#pragma once
// A CLI subcommand: its CLI11 parser and what runs when it was chosen.

#include <CLI/CLI.hpp>
#include <functional>

namespace hexapod::cli {

/// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   ///< an unexpected error
inline constexpr int kExitBadInput = 2;  ///< the user's input was rejected; nothing was written
inline constexpr int kExitDiverged = 3;  ///< the simulation blew up; partial outputs kept

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command AddSimulateCommand(CLI::App& root);
Command AddBenchCommand(CLI::App& root);
Command AddSweepCommand(CLI::App& root);
Command AddStepResponseCommand(CLI::App& root);
Command AddTerrainSuiteCommand(CLI::App& root);
Command AddRecordCommand(CLI::App& root);
Command AddTrainCommand(CLI::App& root);
Command AddStudyCommand(CLI::App& root);
Command AddCompareCommand(CLI::App& root);
Command AddEvolveCommand(CLI::App& root);
/// `hexapod render`: JPEG frames and a PNG still of a walk (docs/render.md).
Command AddRenderCommand(CLI::App& root);
/// `hexapod run SPEC.json --out DIR`: any job spec through jobs::RunJob (docs/jobs.md).
Command AddRunCommand(CLI::App& root);
Command AddServeCommand(CLI::App& root);
/// `hexapod tokens`: a classroom tokens file for `serve --tokens` (docs/teaching.md).
Command AddTokensCommand(CLI::App& root);

}  // namespace hexapod::cli
