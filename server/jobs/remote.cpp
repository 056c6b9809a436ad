#include "server/jobs/remote.hpp"

#include <atomic>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "api/evolution_codec.hpp"
#include "api/experiments_codec.hpp"
#include "api/session_codec.hpp"

namespace hexapod::jobs {

using nlohmann::json;

namespace {

std::atomic<RemoteBackend*> g_backend{nullptr};

GridAxis AxisFromJson(const json& j) {
  return {j.at("start").get<double>(), j.at("stop").get<double>(), j.at("step").get<double>()};
}

GainSweepSpec GainSweepSpecFromContext(const json& j) {
  GainSweepSpec s;
  s.kp = AxisFromJson(j.at("kp"));
  s.ki = AxisFromJson(j.at("ki"));
  const json& run = j.at("run");
  s.run.gains = api::PidGainsFromJson(run.at("gains"));
  s.run.seconds = run.at("seconds").get<double>();
  s.run.target_deg = run.at("target_deg").get<double>();
  s.run.tolerance_deg = run.at("tolerance_deg").get<double>();
  const json& rig = run.at("rig");
  s.run.rig.length_m = rig.at("length_m").get<double>();
  s.run.rig.radius_m = rig.at("radius_m").get<double>();
  s.run.rig.mass_kg = rig.at("mass_kg").get<double>();
  const auto hinge = rig.at("hinge_m").get<std::vector<double>>();
  if (hinge.size() != 3) throw std::invalid_argument("rig.hinge_m: expected 3 numbers");
  s.run.rig.hinge = {hinge[0], hinge[1], hinge[2]};
  s.run.rig.gravity_z = rig.at("gravity_z").get<double>();
  s.run.rig.dt_s = rig.at("dt_s").get<double>();
  return s;
}

}  // namespace

bool HasRemoteItems(const json& spec) {
  const std::string kind = spec.is_object() ? spec.value("kind", "") : "";
  return kind == "sweep" || (kind == "evolve" && spec.contains("task"));
}

RemoteBackend* ActiveRemoteBackend() { return g_backend.load(); }
void SetActiveRemoteBackend(RemoteBackend* backend) { g_backend.store(backend); }

std::unique_ptr<BatchEvaluator> MakeEvaluator(RemoteBackend* backend, int workers,
                                              std::string_view kind,
                                              const std::function<std::string()>& context) {
  if (backend != nullptr && backend->Workers() > 0) return backend->Bind(kind, context());
  return std::make_unique<ThreadEvaluator>(workers);
}

std::string RobotTrialContext(const RobotEvolutionSpec& spec) { return api::ToJson(spec).dump(); }

std::string GainSweepContext(const GainSweepSpec& spec) {
  const json rig = api::ToJson(spec.run.rig);
  return json{{"kp", api::ToJson(spec.kp)},
              {"ki", api::ToJson(spec.ki)},
              {"run",
               {{"gains", api::ToJson(spec.run.gains)},
                {"seconds", spec.run.seconds},
                {"target_deg", spec.run.target_deg},
                {"tolerance_deg", spec.run.tolerance_deg},
                {"rig", rig}}}}
      .dump();
}

ItemFn RemoteItem(std::string_view kind, const std::string& context) {
  try {
    const json j = json::parse(context);
    if (kind == kRobotTrialItems) return RobotTrialItem(api::RobotEvolutionSpecFromJson(j));
    if (kind == kGainSweepItems) return GainSweepItem(GainSweepSpecFromContext(j));
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string(kind) + " context: " + e.what());
  }
  throw std::invalid_argument("unknown item kind '" + std::string(kind) + "'");
}

}  // namespace hexapod::jobs
