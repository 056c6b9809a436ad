#include "server/cli/server_bench.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace hexapod::cli {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using nlohmann::json;

double WallMs() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The server under test: this very binary, `serve` on a free loopback port, a scratch data dir.
class ChildServer {
 public:
  ChildServer() {
    char tmpl[] = "/tmp/hexapod-bench-XXXXXX";
    if (!mkdtemp(tmpl)) throw std::runtime_error("cannot make a scratch directory");
    dir_ = tmpl;
    const std::string exe = std::filesystem::read_symlink("/proc/self/exe").string();
    const std::string data = (dir_ / "data").string(), port = (dir_ / "port").string(),
                      log = (dir_ / "server.log").string();
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error("cannot fork the server");
    if (pid_ == 0) {
      std::freopen(log.c_str(), "w", stderr);
      std::freopen("/dev/null", "w", stdout);
      execl(exe.c_str(), exe.c_str(), "serve", "--port", "0", "--data", data.c_str(), "--port-file",
            port.c_str(), "--max-sessions", "1000", "--max-sessions-per-teacher", "1000",
            "--threads", "2", static_cast<char*>(nullptr));
      _exit(127);
    }
    for (int i = 0; i < 400 && port_ == 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
      std::ifstream in(port);
      in >> port_;
    }
    if (port_ == 0) throw std::runtime_error("the server did not start; see " + log);
  }
  ~ChildServer() {
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  unsigned short port() const { return port_; }
  /// Resident memory of the server process (kB), from /proc.
  long RssKb() const {
    std::ifstream in("/proc/" + std::to_string(pid_) + "/status");
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
    }
    return 0;
  }

 private:
  std::filesystem::path dir_;
  pid_t pid_ = -1;
  unsigned short port_ = 0;
};

json Request(unsigned short port, http::verb method, const std::string& target,
             const std::string& body = "") {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  http::request<http::string_body> req{method, target, 11};
  req.set(http::field::host, "127.0.0.1");
  if (!body.empty()) {
    req.set(http::field::content_type, "application/json");
    req.body() = body;
  }
  req.prepare_payload();
  http::write(stream, req);
  beast::flat_buffer buffer;
  http::response<http::string_body> res;
  http::read(stream, buffer, res);
  beast::error_code ec;
  stream.socket().shutdown(tcp::socket::shutdown_both, ec);
  if (res.result_int() >= 300) {
    throw std::runtime_error(target + ": " + std::to_string(res.result_int()) + " " + res.body());
  }
  return res.body().empty() ? json() : json::parse(res.body());
}

struct ClientFigures {
  int telemetry = 0;
  int frames = 0;
  double first_frame_wall = 0, last_frame_wall = 0;
  double first_t = 0, last_t = 0, first_wall = 0, last_wall = 0;
  std::vector<double> latency_ms;
  std::string error;
};

// One watcher: reads the stream for `seconds`, timing every telemetry message.
ClientFigures Watch(unsigned short port, const std::string& id, const ServerBenchOptions& o) {
  const double hz = o.telemetry_hz, seconds = o.seconds;
  ClientFigures f;
  try {
    net::io_context ioc;
    websocket::stream<tcp::socket> ws(ioc);
    ws.next_layer().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
    ws.handshake("127.0.0.1", "/api/sessions/" + id + "/stream?telemetry_hz=" + std::to_string(hz));
    if (o.frames_fps > 0) {
      ws.write(net::buffer(json{
          {"type", "frames"},
          {"enabled", true},
          {"fps", o.frames_fps},
          {"width", o.frame_width},
          {"height",
           o.frame_height}}.dump()));
    }
    beast::flat_buffer buffer;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      ws.read(buffer);
      const double now = WallMs();
      if (ws.got_binary()) {
        buffer.consume(buffer.size());
        if (f.frames == 0) f.first_frame_wall = now;
        f.last_frame_wall = now;
        ++f.frames;
        continue;
      }
      const json m = json::parse(beast::buffers_to_string(buffer.data()));
      buffer.consume(buffer.size());
      if (m.value("type", "") != "telemetry") continue;
      const double t = m["t_s"], sent = m["wall_ms"];
      if (f.telemetry == 0) {
        f.first_t = t;
        f.first_wall = now;
      }
      f.last_t = t;
      f.last_wall = now;
      f.latency_ms.push_back(now - sent);
      ++f.telemetry;
    }
    ws.close(websocket::close_code::normal);
  } catch (const std::exception& e) {
    f.error = e.what();
  }
  return f;
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

// GET /api/health under load from wrk (Debian's package), when it is installed.
json HealthThroughput(unsigned short port) {
  const std::string cmd =
      "wrk -t2 -c32 -d5s http://127.0.0.1:" + std::to_string(port) + "/api/health 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return {{"tool", "wrk"}, {"error", "cannot run wrk"}};
  std::string out;
  char buf[512];
  while (fgets(buf, sizeof buf, p)) out += buf;
  const int rc = pclose(p);
  const auto at = out.find("Requests/sec:");
  if (rc != 0 || at == std::string::npos) {
    return {{"tool", "wrk"}, {"error", "wrk not available or failed (apt-get install wrk)"}};
  }
  return {{"tool", "wrk -t2 -c32 -d5s"},
          {"requests_per_s", std::stod(out.substr(at + 13))},
          {"note", "measured while the benchmark's sessions keep running"}};
}

}  // namespace

json RunServerBench(const ServerBenchOptions& o) {
  ChildServer server;
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const long rss_idle = server.RssKb();

  // One session first: the first pays one-time costs (ODE, code pages) the others do not.
  std::vector<std::string> ids;
  ids.push_back(Request(server.port(), http::verb::post, "/api/sessions", "{}")["id"]);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const long rss_one = server.RssKb();
  for (int i = 1; i < o.sessions; ++i) {
    ids.push_back(Request(server.port(), http::verb::post, "/api/sessions", "{}")["id"]);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  const long rss_all = server.RssKb();

  std::vector<ClientFigures> figures(ids.size());
  std::vector<std::thread> clients;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    clients.emplace_back([&, i] { figures[i] = Watch(server.port(), ids[i], o); });
  }
  for (auto& c : clients) c.join();
  // After the run the recordings hold `seconds` of steps each: the honest per-session figure.
  const long rss_end = server.RssKb();

  json per_session = json::array();
  std::vector<double> latencies, clock_ratios, rates, frame_rates;
  int errors = 0;
  for (std::size_t i = 0; i < figures.size(); ++i) {
    const auto& f = figures[i];
    if (!f.error.empty() || f.telemetry < 2) {
      ++errors;
      per_session.push_back({{"session", ids[i]}, {"error", f.error}});
      continue;
    }
    const double wall_s = (f.last_wall - f.first_wall) / 1000.0;
    const double ratio = (f.last_t - f.first_t) / wall_s;
    const double hz = (f.telemetry - 1) / wall_s;
    clock_ratios.push_back(ratio);
    rates.push_back(hz);
    latencies.insert(latencies.end(), f.latency_ms.begin(), f.latency_ms.end());
    json row = {{"session", ids[i]},
                {"sim_clock_ratio", ratio},
                {"telemetry_hz", hz},
                {"latency_p95_ms", Percentile(f.latency_ms, 0.95)}};
    if (o.frames_fps > 0) {
      const double frame_s = (f.last_frame_wall - f.first_frame_wall) / 1000.0;
      const double fps = f.frames > 1 && frame_s > 0 ? (f.frames - 1) / frame_s : 0.0;
      frame_rates.push_back(fps);
      row["frames_per_s"] = fps;
    }
    per_session.push_back(std::move(row));
  }
  json doc = {
      {"sessions", o.sessions},
      {"telemetry_hz_requested", o.telemetry_hz},
      {"seconds", o.seconds},
      {"client_errors", errors},
      {"sim_clock_ratio_min",
       clock_ratios.empty() ? 0.0 : *std::min_element(clock_ratios.begin(), clock_ratios.end())},
      {"sim_clock_ratio_max",
       clock_ratios.empty() ? 0.0 : *std::max_element(clock_ratios.begin(), clock_ratios.end())},
      {"telemetry_hz_min", rates.empty() ? 0.0 : *std::min_element(rates.begin(), rates.end())},
      {"latency_ms_p50", Percentile(latencies, 0.50)},
      {"latency_ms_p95", Percentile(latencies, 0.95)},
      {"latency_ms_max", Percentile(latencies, 1.0)},
      {"rss_idle_mb", static_cast<double>(rss_idle) / 1024.0},
      {"rss_one_session_mb", static_cast<double>(rss_one) / 1024.0},
      {"rss_all_sessions_mb", static_cast<double>(rss_all) / 1024.0},
      {"rss_per_extra_session_mb",
       o.sessions > 1 ? static_cast<double>(rss_all - rss_one) / 1024.0 / (o.sessions - 1) : 0.0},
      {"rss_end_mb", static_cast<double>(rss_end) / 1024.0},
      {"rss_per_session_after_run_mb",
       static_cast<double>(rss_end - rss_idle) / 1024.0 / std::max(1, o.sessions)},
      {"rss_note",
       "per extra session: just after creation; after run: (end - idle) / sessions, with each "
       "recording holding the measured seconds (the default window is 20 s)"},
      {"per_session", per_session}};
  if (o.frames_fps > 0) {
    doc["frames_fps_requested"] = o.frames_fps;
    doc["frame_size"] = std::to_string(o.frame_width) + "x" + std::to_string(o.frame_height);
    doc["frames_per_s_min"] =
        frame_rates.empty() ? 0.0 : *std::min_element(frame_rates.begin(), frame_rates.end());
  }
  if (o.health) doc["health"] = HealthThroughput(server.port());
  return doc;
}

}  // namespace hexapod::cli
