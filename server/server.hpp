#pragma once
// `hexapod serve`: wires the store, the managers, the router and the listener, runs the I/O
// threads and shuts everything down in order on SIGINT/SIGTERM.

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>

#include "server/session_manager.hpp"

namespace hexapod::server {

struct ServerConfig {
  std::string host = "127.0.0.1";
  unsigned short port = 8080;  ///< 0: any free port (see port_file)
  std::filesystem::path data_dir = "data";
  std::string tokens_file;           ///< empty: no auth (loopback only unless insecure)
  std::filesystem::path static_dir;  ///< empty: the installed or source-tree dashboard
  bool insecure = false;             ///< allow a non-loopback host without tokens
  int io_threads = 2;
  int job_workers = 1;  ///< jobs running at once
  int job_threads = 0;  ///< threads each job may use (0: one per core)
  SessionLimits sessions;
  int max_jobs_per_student = 2;  ///< queued + running
  int max_jobs_per_teacher = 8;
  std::size_t max_body_bytes = 1 << 20;
  std::size_t max_header_bytes = 8 << 10;
  std::chrono::seconds read_timeout{30};
  std::filesystem::path port_file;  ///< written with the bound port once listening
  /// Sweep and evolve-task jobs run as this MPI launch ("mpirun -np 8"; docs/cluster.md) when
  /// set, with the host file if one is given; empty: in the server.
  std::string mpi_launch;
  std::filesystem::path mpi_hostfile;
};

/// Checks the config (host/tokens rule, ranges); throws std::invalid_argument naming the option.
void ValidateConfig(const ServerConfig& config);

/// Runs until SIGINT or SIGTERM (or RequestStop()). Returns the process exit code. Throws
/// std::runtime_error when it cannot start (port in use, unreadable data directory).
int RunServer(const ServerConfig& config);

}  // namespace hexapod::server
