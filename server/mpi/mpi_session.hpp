#pragma once
// The hexapod executable's part in an MPI launch (docs/cluster.md): `mpirun -np N hexapod evolve
// ...` or `srun -n N hexapod sweep ...` starts N copies; rank 0 runs the command (the optimiser,
// the grid) and hands out batch items dynamically — an idle worker rank gets the next chunk — and
// ranks 1…N−1 evaluate them. Rank 0 does not evaluate: with N ranks, N − 1 evaluate, one item at a
// time each; with one rank, the items run on rank 0's threads as without MPI.
//
// Failure: a worker rank on rank 0's node that dies is seen by rank 0 within 0.2 s; a launcher
// also ends every rank when one fails (OpenMPI's mpirun: SIGCONT, a second later SIGTERM, a second
// later SIGKILL — or at once when the other ranks have ended). Either way rank 0 stops at once:
// its evaluators return incomplete, the job writes its checkpoint, and StopReason() names the
// worker rank that died (when it was on rank 0's node; otherwise the launcher's message does).
// Workers stay until rank 0 has gone. mpi.h is included only under server/mpi.
//
// Threads: the thread that made the session is the only one that calls MPI (MPI_THREAD_FUNNELED);
// the job runs on it.

#include <memory>
#include <string>
#include <string_view>

#include "server/jobs/remote.hpp"

namespace hexapod::mpi {

/// True when an MPI launcher started this process: OMPI_COMM_WORLD_SIZE (OpenMPI's mpirun),
/// PMIX_RANK (PMIx: srun --mpi=pmix, OpenMPI) or PMI_RANK / PMI_SIZE (MPICH, srun --mpi=pmi2) is
/// set. HEXAPOD_MPI=0 overrides to false (run as without MPI), HEXAPOD_MPI=1 to true.
bool LaunchedByMpi();

/// Subcommands that run under MPI: evolve (its robot branch), sweep and run (of those kinds).
bool RunsUnderMpi(std::string_view command);

class MpiSession final : public jobs::RemoteBackend {
 public:
  /// Initialises MPI (errors returned as codes on MPI_COMM_WORLD, not aborts) and learns every
  /// rank's host and pid. Throws std::runtime_error when MPI cannot start.
  MpiSession(int& argc, char**& argv);
  /// Rank 0: stops the workers and finalises, unless the launcher is ending the run (then it
  /// leaves at once: the other ranks may be gone).
  ~MpiSession() override;
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  int rank() const;
  int size() const;
  /// A worker rank's life: evaluate what rank 0 sends until it says stop. Returns the exit code.
  int RunWorker();

  // jobs::RemoteBackend (rank 0).
  int Workers() const override;
  std::string Describe() const override;
  std::unique_ptr<BatchEvaluator> Bind(std::string_view kind, std::string context) override;
  bool Stopped() const override;
  std::string StopReason() const override;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// main()'s use of MPI, in three lines: construct (MPI starts only when LaunchedByMpi()), return
/// RunWorker() on a worker rank, and check Allows() before running a subcommand.
class MpiMain {
 public:
  /// Never throws: a failed start is reported by worker() + RunWorker() returning 1.
  MpiMain(int& argc, char**& argv);
  ~MpiMain();
  MpiMain(const MpiMain&) = delete;
  MpiMain& operator=(const MpiMain&) = delete;

  /// True on ranks 1…N−1 (and when MPI failed to start): main returns RunWorker().
  bool worker() const;
  int RunWorker();
  /// False, with a message on stderr, for a subcommand that does not run under MPI.
  bool Allows(std::string_view command) const;

 private:
  std::unique_ptr<MpiSession> session_;
  bool failed_ = false;
};

}  // namespace hexapod::mpi
