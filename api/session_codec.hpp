#pragma once
// Documents of live sessions (api/schemas/session_config.json, gains.json, the WebSocket
// telemetry message): the DTOs and their codec, shared by the server's REST and WebSocket paths.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "api/experiments_codec.hpp"
#include "api/json_codec.hpp"
#include "sim/control/pid.hpp"
#include "sim/engine/simulation.hpp"
#include "sim/engine/telemetry.hpp"

namespace hexapod::api {

/// How a live session is made and paced. Everything not in the Scenario is the runner's business.
struct SessionConfig {
  std::string name;
  std::string preset = "default";
  std::uint32_t seed = 1;
  Solver solver = Solver::kStep;
  StartPose start = StartPose::kStand;
  TerrainSpec terrain;
  bool walk = true;
  /// Real-time factor 0.1–10; nullopt runs as fast as the machine can.
  std::optional<double> speed = 1.0;
  bool paused = false;
  /// Seconds of simulated time the recording keeps (oldest dropped first), 0–120.
  double recording_s = 20.0;
};

/// Reads a session_config document (keys left out keep their defaults). Throws CodecError naming
/// the field; the schema has already checked types and ranges, this checks the rest (presets).
SessionConfig SessionConfigFromJson(const nlohmann::json& j);
/// Every field, defaults filled in.
nlohmann::json ToJson(const SessionConfig& c);
/// The simulation a session config describes; throws CodecError naming the field.
Scenario ScenarioFor(const SessionConfig& c);

/// Speed as the API writes it: a number, or "max".
nlohmann::json SpeedToJson(const std::optional<double>& speed);

/// Throws CodecError naming `path` for a missing or bad gain.
PidGains PidGainsFromJson(const nlohmann::json& j, const std::string& path = "gains");

/// The WebSocket "telemetry" message (also GET /api/sessions/{id}/state).
nlohmann::json ToJson(const TelemetrySnapshot& s);

}  // namespace hexapod::api
