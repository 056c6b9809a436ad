// hexapod: the single executable. Thin: build the subcommands, parse, run the chosen one.

#include <cstdio>
#include <exception>
#include <string>

#include "api/lcnn_codec.hpp"
#include "server/cli/command.hpp"
#include "server/mpi/mpi_session.hpp"
#include "server/version.hpp"

int main(int argc, char** argv) {
  using namespace hexapod::cli;
  // Under mpirun or srun, rank 0 runs the command and the other ranks evaluate its batch items
  // (docs/cluster.md); otherwise MPI is never started.
  hexapod::mpi::MpiMain mpi(argc, argv);
  if (mpi.worker()) return mpi.RunWorker();
  CLI::App app{"Hexapod Lab: a force-controlled hexapod in simulation", "hexapod"};
  app.set_version_flag(
      "--version", std::string("hexapod ") + hexapod::kVersion + " (" + hexapod::kGitHash + ")");
  app.require_subcommand(1);
  hexapod::api::RegisterLcnnControllerKind();  // "lcnn:MODEL.json" for --joint
  const Command commands[] = {
      AddSimulateCommand(app),     AddRecordCommand(app),       AddTrainCommand(app),
      AddStudyCommand(app),        AddCompareCommand(app),      AddSweepCommand(app),
      AddStepResponseCommand(app), AddTerrainSuiteCommand(app), AddEvolveCommand(app),
      AddRenderCommand(app),       AddBenchCommand(app),        AddRunCommand(app),
      AddServeCommand(app),        AddTokensCommand(app)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // prints the message naming the bad option
    return kExitBadInput;
  }
  try {
    for (const auto& c : commands) {
      if (c.app->parsed()) return mpi.Allows(c.app->get_name()) ? c.run() : kExitBadInput;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hexapod: %s\n", e.what());
    return kExitFailure;
  }
  return kExitFailure;
}
