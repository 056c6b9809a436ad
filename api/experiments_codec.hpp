#pragma once
// JSON for the single-limb experiments (step response, gain sweep): part of the one codec.

#include <nlohmann/json.hpp>

#include "sim/experiments/limb_experiments.hpp"

namespace hexapod::api {

nlohmann::json ToJson(const StepResponseSummary& s);
nlohmann::json ToJson(const LimbRigSpec& rig);
/// {kp, ki, kd[, torque_limit][, integral_limit]} (api/schemas/gains.json).
nlohmann::json ToJson(const PidGains& gains);
nlohmann::json ToJson(const GridAxis& axis);

}  // namespace hexapod::api
