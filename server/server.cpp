#include "server/server.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <fstream>
#include <future>
#include <thread>

#include "server/app.hpp"
#include "server/jobs/remote.hpp"
#include "server/listener.hpp"
#include "server/mpi/mpi_launch.hpp"
#include "server/version.hpp"
#include "sim/render/osmesa_renderer.hpp"

namespace hexapod::server {

namespace net = boost::asio;

namespace {

bool IsLoopback(const net::ip::address& a) { return a.is_loopback(); }

std::filesystem::path FindStaticRoot(const ServerConfig& c) {
  if (!c.static_dir.empty()) return c.static_dir;
  // An installed binary finds PREFIX/share/hexapod/static; a build-tree one the source tree's.
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = exe.parent_path().parent_path() / "share" / "hexapod" / "static";
    if (std::filesystem::is_directory(installed, ec)) return installed;
  }
  const std::filesystem::path source = HEXAPOD_SOURCE_DIR "/static";
  if (std::filesystem::is_directory(source, ec)) return source;
  return {};
}

void WritePortFile(const std::filesystem::path& file, unsigned short port) {
  const auto partial = file.string() + ".partial";
  {
    std::ofstream out(partial);
    out << port << "\n";
  }
  std::filesystem::rename(partial, file);
}

}  // namespace

void ValidateConfig(const ServerConfig& c) {
  beast::error_code ec;
  const auto address = net::ip::make_address(c.host, ec);
  if (ec) throw std::invalid_argument("--host: not an IP address: '" + c.host + "'");
  if (c.tokens_file.empty() && !IsLoopback(address) && !c.insecure) {
    throw std::invalid_argument(
        "--host " + c.host +
        ": without --tokens the server has no authentication, so it only listens on loopback "
        "(127.0.0.1 or ::1); pass --tokens FILE for a classroom, or --insecure to override");
  }
  if (c.io_threads < 1 || c.io_threads > 64) throw std::invalid_argument("--threads: 1 to 64");
  if (c.job_workers < 1 || c.job_workers > 64)
    throw std::invalid_argument("--job-workers: 1 to 64");
  if (!c.static_dir.empty() && !std::filesystem::is_directory(c.static_dir)) {
    throw std::invalid_argument("--static: not a directory: " + c.static_dir.string());
  }
  if (!c.mpi_hostfile.empty() && c.mpi_launch.empty()) {
    throw std::invalid_argument("--mpi-hostfile needs --mpi-launch");
  }
  if (!c.mpi_launch.empty()) mpi::ValidateMpiLaunch({c.mpi_launch, c.mpi_hostfile, {}});
}

int RunServer(const ServerConfig& config) {
  ValidateConfig(config);
  render::PreferSingleThreadedRasteriser();  // before any thread: llvmpipe stays on its thread
  auto logger = spdlog::stderr_color_mt("hexapod");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %l %v");

  App app;
  app.config = config;
  if (!config.tokens_file.empty()) app.auth = Auth::FromFile(config.tokens_file);
  app.static_root = FindStaticRoot(config);
  if (std::error_code ec; !app.static_root.empty()) {
    // Once, not per request: ServeStatic checks each file against it.
    if (auto root = std::filesystem::canonical(app.static_root, ec); !ec) app.static_root = root;
  }

  Store store(config.data_dir);
  ModelLibrary models(store, app.auth);
  SessionManager sessions(store, config.sessions);
  RenderWorker render;
  const int threads = config.job_threads > 0
                          ? config.job_threads
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  JobManager jobs(
      store, models, app.auth,
      {config.job_workers, threads, config.max_jobs_per_student, config.max_jobs_per_teacher, 3});
  if (!config.mpi_launch.empty()) {
    // Jobs with batch items go to the MPI launch; the others stay in the server.
    const mpi::MpiLaunchConfig launch{config.mpi_launch, config.mpi_hostfile, {}};
    jobs.SetRunner([launch](const nlohmann::json& spec, const jobs::JobContext& ctx) {
      return jobs::HasRemoteItems(spec) ? mpi::RunJobOnMpi(launch, spec, ctx)
                                        : jobs::RunJob(spec, ctx);
    });
    spdlog::info("event=mpi_launch command=\"{}\" hostfile=\"{}\"", config.mpi_launch,
                 config.mpi_hostfile.string());
  }
  app.store = &store;
  app.models = &models;
  app.sessions = &sessions;
  app.jobs = &jobs;
  app.render = &render;
  AddSystemRoutes(app);
  AddSessionRoutes(app);
  AddJobRoutes(app);
  AddModelRoutes(app);

  std::vector<std::string> failed;
  const int restored = sessions.Restore(failed);
  for (const auto& f : failed) spdlog::warn("event=session_not_restored detail=\"{}\"", f);
  const int requeued = jobs.Start();

  net::io_context ioc{config.io_threads};
  auto listener = std::make_shared<Listener>(
      ioc, net::ip::tcp::endpoint{net::ip::make_address(config.host), config.port}, app);
  listener->Run();

  std::promise<int> stop;
  auto stopped = stop.get_future();
  net::signal_set signals(ioc, SIGINT, SIGTERM);
  signals.async_wait([&stop](beast::error_code ec, int signal) {
    if (!ec) stop.set_value(signal);
  });

  std::vector<std::thread> io;
  for (int i = 0; i < config.io_threads; ++i) io.emplace_back([&ioc] { ioc.run(); });
  spdlog::info(
      "event=started version={} git={} listen=http://{}:{} data={} auth={} static=\"{}\" "
      "sessions_restored={} jobs_requeued={}",
      kVersion, kGitHash, config.host, listener->port(), config.data_dir.string(),
      app.auth.enabled() ? "tokens" : "none", app.static_root.string(), restored, requeued);
  std::printf("hexapod serve: listening on http://%s:%u/ (Ctrl-C stops)\n", config.host.c_str(),
              listener->port());
  std::fflush(stdout);
  if (!config.port_file.empty()) WritePortFile(config.port_file, listener->port());

  // Graceful shutdown, in order: no new connections, jobs checkpoint and stop (they run again
  // at the next start), sessions close their watchers, queued messages get a moment to leave.
  const int signal = stopped.get();
  spdlog::info("event=stopping signal={}", signal);
  app.stopping = true;
  listener->Stop();
  jobs.Shutdown();
  sessions.CloseAll();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ioc.stop();
  for (auto& t : io) t.join();
  spdlog::info("event=stopped");
  return 0;
}

}  // namespace hexapod::server
