#pragma once
// The server benchmark of `hexapod bench --server`: a real `hexapod serve` child process on
// loopback, real HTTP and WebSocket clients, figures printed (never asserted).

#include <nlohmann/json.hpp>

namespace hexapod::cli {

struct ServerBenchOptions {
  int sessions = 20;           ///< live sessions, each in real time
  double telemetry_hz = 50.0;  ///< each streamed to one client at this rate
  double seconds = 10.0;       ///< measured wall time
  double frames_fps = 0.0;     ///< > 0: each client also asks for rendered frames at this rate
  int frame_width = 640, frame_height = 480;
  bool health = true;  ///< measure GET /api/health throughput with wrk
};

/// Runs the benchmark and returns its figures: per-session simulated clock rate (sim time over
/// wall time, from telemetry), telemetry rate at the client, step-to-client latency (p50, p95,
/// max), resident memory per extra session, and GET /api/health throughput with the tool used.
/// Throws std::runtime_error when the server cannot be started.
nlohmann::json RunServerBench(const ServerBenchOptions& options);

}  // namespace hexapod::cli
