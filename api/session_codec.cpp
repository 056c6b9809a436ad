#include "api/session_codec.hpp"

#include <algorithm>
#include <cmath>

namespace hexapod::api {

using nlohmann::json;

namespace {

double Finite(const json& j, const std::string& path) {
  if (!j.is_number()) throw CodecError(path + ": expected a number, got " + j.dump());
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw CodecError(path + ": must be finite");
  return v;
}

// Fixed 6 decimals keep telemetry compact (a 15-digit double is mostly noise to a plot).
double Round6(double v) { return std::round(v * 1e6) / 1e6; }

template <std::size_t N>
json Rounded(const std::array<double, N>& a) {
  json out = json::array();
  for (double v : a) out.push_back(Round6(v));
  return out;
}

}  // namespace

SessionConfig SessionConfigFromJson(const json& j) {
  if (!j.is_object()) throw CodecError("session config: expected a JSON object");
  SessionConfig c;
  if (j.contains("name")) c.name = j["name"].get<std::string>();
  if (j.contains("preset")) {
    c.preset = j["preset"].get<std::string>();
    const auto names = PresetNames();
    if (std::find(names.begin(), names.end(), c.preset) == names.end()) {
      throw CodecError("preset: unknown preset '" + c.preset + "'");
    }
  }
  if (j.contains("seed")) {
    const json& s = j["seed"];
    if (!s.is_number_unsigned() || s.get<std::uint64_t>() > 0xffffffffULL) {
      throw CodecError("seed: expected an integer in [0, 4294967295], got " + s.dump());
    }
    c.seed = s.get<std::uint32_t>();
  }
  if (j.contains("solver")) {
    const auto s = j["solver"].get<std::string>();
    if (s == "step") {
      c.solver = Solver::kStep;
    } else if (s == "quick") {
      c.solver = Solver::kQuick;
    } else {
      throw CodecError("solver: expected \"step\" or \"quick\", got '" + s + "'");
    }
  }
  if (j.contains("start")) {
    const auto s = j["start"].get<std::string>();
    if (s == "stand") {
      c.start = StartPose::kStand;
    } else if (s == "lying") {
      c.start = StartPose::kLying;
    } else {
      throw CodecError("start: expected \"stand\" or \"lying\", got '" + s + "'");
    }
  }
  if (j.contains("terrain")) c.terrain = TerrainSpecFromJson(j["terrain"], "terrain");
  if (j.contains("walk")) c.walk = j["walk"].get<bool>();
  if (j.contains("paused")) c.paused = j["paused"].get<bool>();
  if (j.contains("speed")) {
    const json& s = j["speed"];
    if (s == "max") {
      c.speed.reset();
    } else {
      const double v = Finite(s, "speed");
      if (v < 0.1 || v > 10.0) throw CodecError("speed: expected 0.1 to 10 or \"max\"");
      c.speed = v;
    }
  }
  if (j.contains("recording_s")) {
    c.recording_s = Finite(j["recording_s"], "recording_s");
    if (c.recording_s < 0 || c.recording_s > 120) {
      throw CodecError("recording_s: expected 0 to 120 seconds");
    }
  }
  return c;
}

json SpeedToJson(const std::optional<double>& speed) { return speed ? json(*speed) : json("max"); }

json ToJson(const SessionConfig& c) {
  return {{"name", c.name},
          {"preset", c.preset},
          {"seed", c.seed},
          {"solver", SolverName(c.solver)},
          {"start", StartPoseName(c.start)},
          {"terrain", ToJson(c.terrain)},
          {"walk", c.walk},
          {"speed", SpeedToJson(c.speed)},
          {"paused", c.paused},
          {"recording_s", c.recording_s}};
}

Scenario ScenarioFor(const SessionConfig& c) {
  Scenario s;
  s.preset = c.preset;
  s.physics.seed = c.seed;
  s.physics.solver = c.solver;
  s.start = c.start;
  s.terrain = c.terrain;
  s.walk = c.walk;
  try {
    s.Validate();
  } catch (const std::invalid_argument& e) {
    throw CodecError(e.what());
  }
  return s;
}

PidGains PidGainsFromJson(const json& j, const std::string& path) {
  if (!j.is_object()) throw CodecError(path + ": expected a JSON object");
  PidGains g;
  for (const char* k : {"kp", "ki", "kd"}) {
    if (!j.contains(k)) throw CodecError(path + ": missing '" + k + "'");
  }
  g.kp = Finite(j["kp"], path + ".kp");
  g.ki = Finite(j["ki"], path + ".ki");
  g.kd = Finite(j["kd"], path + ".kd");
  if (j.contains("torque_limit"))
    g.torque_limit = Finite(j["torque_limit"], path + ".torque_limit");
  if (j.contains("integral_limit"))
    g.integral_limit = Finite(j["integral_limit"], path + ".integral_limit");
  try {
    g.Validate(path);
  } catch (const std::invalid_argument& e) {
    throw CodecError(e.what());
  }
  return g;
}

json ToJson(const TelemetrySnapshot& s) {
  json controller = json::array(), contact = json::array(), phase = json::array();
  for (auto c : s.controller) controller.push_back(c);
  for (bool c : s.contact) contact.push_back(c);
  for (auto p : s.phase) phase.push_back(p);
  const auto& m = s.metrics;
  return {{"type", "telemetry"},
          {"t_s", Round6(s.t_s)},
          {"steps", s.steps},
          {"body",
           {{"position_m", Rounded(s.body_position_m)},
            {"rpy_deg", Rounded(s.body_rpy_deg)},
            {"height_m", Round6(s.body_position_m[2])}}},
          {"joints",
           {{"angle_deg", Rounded(s.angle_deg)},
            {"target_deg", Rounded(s.target_deg)},
            {"torque_nm", Rounded(s.torque_nm)},
            {"controller", controller}}},
          {"feet", {{"fz_n", Rounded(s.foot_fz_n)}, {"contact", contact}, {"phase", phase}}},
          {"metrics",
           {{"distance_m", Round6(m.distance_m)},
            {"speed_m_per_min", Round6(m.speed_m_per_min)},
            {"cycle_period_s", Round6(m.cycle_period_s)},
            {"fallen", m.fallen}}}};
}

}  // namespace hexapod::api
