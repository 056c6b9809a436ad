#include "api/experiments_codec.hpp"

namespace hexapod::api {
namespace {
nlohmann::json Optional(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}
}  // namespace

nlohmann::json ToJson(const StepResponseSummary& s) {
  return {{"time_to_target_s", Optional(s.time_to_target_s)},
          {"overshoot_deg", s.overshoot_deg},
          {"overshoot_count", s.overshoot_count},
          {"settling_time_s", Optional(s.settling_time_s)},
          {"sum_sq_error", s.sum_sq_error},
          {"final_angle_deg", s.final_angle_deg},
          {"diverged", s.diverged}};
}

nlohmann::json ToJson(const LimbRigSpec& rig) {
  return {{"length_m", rig.length_m},
          {"radius_m", rig.radius_m},
          {"mass_kg", rig.mass_kg},
          {"hinge_m", {rig.hinge.x(), rig.hinge.y(), rig.hinge.z()}},
          {"gravity_z", rig.gravity_z},
          {"dt_s", rig.dt_s},
          {"inertia_kg_m2", rig.InertiaAboutHinge()}};
}

nlohmann::json ToJson(const PidGains& g) {
  // Limits left out mean "no clamp" (api/schemas/gains.json), as in a request.
  nlohmann::json j = {{"kp", g.kp}, {"ki", g.ki}, {"kd", g.kd}};
  if (g.torque_limit) j["torque_limit"] = *g.torque_limit;
  if (g.integral_limit) j["integral_limit"] = *g.integral_limit;
  return j;
}

nlohmann::json ToJson(const GridAxis& a) {
  return {{"start", a.start}, {"stop", a.stop}, {"step", a.step}, {"points", a.Values().size()}};
}

}  // namespace hexapod::api
