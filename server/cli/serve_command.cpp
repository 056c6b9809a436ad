// `hexapod serve`: the HTTP/WebSocket server with the dashboard (docs/api.md).

#include <cstdio>
#include <memory>

#include "server/cli/command.hpp"
#include "server/server.hpp"

namespace hexapod::cli {

Command AddServeCommand(CLI::App& root) {
  auto c = std::make_shared<server::ServerConfig>();
  auto port = std::make_shared<int>(8080);
  auto idle_min = std::make_shared<double>(30.0);
  auto data = std::make_shared<std::string>("data");
  auto static_dir = std::make_shared<std::string>();
  auto port_file = std::make_shared<std::string>();
  CLI::App* app = root.add_subcommand(
      "serve", "Run the server: REST API, live sessions over WebSocket, jobs, the dashboard");
  app->add_option("--host", c->host, "Address to listen on (loopback unless --tokens)")
      ->capture_default_str();
  app->add_option("--port", *port, "TCP port (0: any free port)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  app->add_option("--data", *data, "Data directory: database, job artifacts, models")
      ->capture_default_str();
  app->add_option("--tokens", c->tokens_file,
                  "Tokens file (NAME ROLE TOKEN per line): every call needs a bearer token");
  app->add_option("--static", *static_dir, "Dashboard directory (default: installed/source)");
  app->add_flag("--insecure", c->insecure, "Allow a non-loopback --host without --tokens");
  app->add_option("--threads", c->io_threads, "I/O threads")->capture_default_str();
  app->add_option("--job-workers", c->job_workers, "Jobs running at once")->capture_default_str();
  app->add_option("--job-threads", c->job_threads, "Threads per job (0: one per core)")
      ->capture_default_str();
  app->add_option("--max-sessions", c->sessions.max_sessions, "Live sessions on the server")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  app->add_option("--max-sessions-per-student", c->sessions.max_per_student)
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  app->add_option("--max-sessions-per-teacher", c->sessions.max_per_teacher)
      ->capture_default_str()
      ->check(CLI::Range(0, 10000));
  app->add_option("--max-jobs-per-student", c->max_jobs_per_student, "Queued + running jobs")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  app->add_option("--max-jobs-per-teacher", c->max_jobs_per_teacher)
      ->capture_default_str()
      ->check(CLI::Range(0, 10000));
  app->add_option("--session-idle-minutes", *idle_min,
                  "Sessions nobody watched or called for this long are deleted")
      ->capture_default_str()
      ->check(CLI::Range(0.05, 100000.0));
  app->add_option("--port-file", *port_file, "Write the bound port here once listening");
  app->add_option("--mpi-launch", c->mpi_launch,
                  "Run sweep and evolve (task) jobs as this MPI launch, e.g. \"mpirun -np 8\" "
                  "(docs/cluster.md)");
  app->add_option("--mpi-hostfile", c->mpi_hostfile, "Host file for --mpi-launch (--hostfile)");
  return {app, [=] {
            c->port = static_cast<unsigned short>(*port);
            c->data_dir = *data;
            c->static_dir = *static_dir;
            c->port_file = *port_file;
            c->sessions.idle_timeout = std::chrono::seconds(static_cast<long>(*idle_min * 60));
            try {
              server::ValidateConfig(*c);
            } catch (const std::invalid_argument& e) {
              std::fprintf(stderr, "hexapod serve: %s\n", e.what());
              return kExitBadInput;
            }
            try {
              return server::RunServer(*c);
            } catch (const std::invalid_argument& e) {  // a bad tokens file
              std::fprintf(stderr, "hexapod serve: %s\n", e.what());
              return kExitBadInput;
            }
          }};
}

}  // namespace hexapod::cli
