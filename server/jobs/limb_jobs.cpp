// The sweep and step-response kinds, and the outputs they share with the CLI.

#include "server/jobs/limb_jobs.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "api/experiments_codec.hpp"
#include "server/cli/run_record.hpp"
#include "server/jobs/kinds.hpp"
#include "server/jobs/remote.hpp"
#include "server/plot/plot.hpp"

namespace hexapod::jobs {

using nlohmann::json;

namespace {

void AppendNumber(std::string& s, double v) {
  char buf[32];
  s.append(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

// A grid_axis value: a single number or {start, stop, step}.
GridAxis AxisFromJson(const json& j) {
  if (j.is_number()) {
    const double v = j.get<double>();
    return {v, v, 1.0};
  }
  return {j.at("start").get<double>(), j.at("stop").get<double>(), j.at("step").get<double>()};
}

}  // namespace

// --- gain sweep ---------------------------------------------------------------------------------

void ValidateSweepSpec(const GainSweepSpec& spec, const std::string& kp_name,
                       const std::string& ki_name) {
  spec.run.Validate();
  for (double v : spec.kp.Values()) PidGains{v, 0, 0, {}, {}}.Validate(kp_name);
  for (double v : spec.ki.Values()) PidGains{0, v, 0, {}, {}}.Validate(ki_name);
}

std::string SweepCsv(const std::vector<GainSweepRow>& rows) {
  std::string s = "kp,ki,kd,sum_sq_error,time_to_target_s\n";
  for (const auto& r : rows) {
    AppendNumber(s, r.kp);
    s += ',';
    AppendNumber(s, r.ki);
    s += ',';
    AppendNumber(s, r.kd);
    s += ',';
    AppendNumber(s, r.sum_sq_error);
    s += ',';
    if (r.time_to_target_s) AppendNumber(s, *r.time_to_target_s);
    s += '\n';
  }
  return s;
}

const GainSweepRow& BestSweepRow(const std::vector<GainSweepRow>& rows) {
  return *std::min_element(rows.begin(), rows.end(), [](const auto& a, const auto& b) {
    return !a.diverged && (b.diverged || a.sum_sq_error < b.sum_sq_error);
  });
}

void DrawSweepHeatMap(const std::string& path, const GainSweepSpec& spec,
                      const std::vector<GainSweepRow>& rows) {
  plot::HeatMap map;
  map.title = "Gain sweep on the lifted limb: sum of squared error over " +
              std::to_string(static_cast<int>(spec.run.seconds)) + " s, target " +
              std::to_string(static_cast<int>(spec.run.target_deg)) + " deg, Kd " +
              std::to_string(spec.run.gains.kd).substr(0, 5);
  map.xlabel = "Kp (N m/rad)";
  map.ylabel = "Ki (N m/(rad s))";
  map.zlabel = "sum of e^2 (rad^2)";
  map.x = spec.kp.Values();
  map.y = spec.ki.Values();
  map.z.assign(map.x.size() * map.y.size(), std::nan(""));
  // Rows run Kp outer, Ki inner; the map wants z[i_ki · n_kp + i_kp].
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::size_t ikp = i / map.y.size(), iki = i % map.y.size();
    if (!rows[i].diverged) map.z[iki * map.x.size() + ikp] = rows[i].sum_sq_error;
  }
  map.log_z = true;
  plot::WriteHeatMap(path, map);
}

namespace {

GainSweepSpec SweepSpecFromJson(const json& spec) {
  GainSweepSpec s;
  s.kp = AxisFromJson(spec.at("kp"));
  s.ki = AxisFromJson(spec.at("ki"));
  s.run.gains = {0.0, 0.0, spec.at("kd").get<double>(), {}, {}};
  s.run.seconds = spec.at("seconds").get<double>();
  s.run.target_deg = spec.at("target_deg").get<double>();
  // The grids first, so that a reversed or oversized one is named.
  InputCheck("kp", [&] { s.kp.Values(); });
  InputCheck("ki", [&] { s.ki.Values(); });
  InputCheck("", [&] { ValidateSweepSpec(s, "kp", "ki"); });
  return s;
}

}  // namespace

void CheckSweepJob(const json& spec, const Resolver&) { SweepSpecFromJson(spec); }

json RunSweepJob(const json& spec, JobRun& run) {
  const GainSweepSpec s = SweepSpecFromJson(spec);
  const auto evaluator = MakeEvaluator(run.ctx().remote, run.workers(), kGainSweepItems,
                                       [&] { return GainSweepContext(s); });
  const auto rows = RunGainSweep(s, *evaluator, CountProgress(run, "pairs"), run.ctx().cancel);
  run.CheckCancel();
  if (rows.empty()) throw JobCancelled();
  run.WriteArtifact("sweep.csv", "text/csv", "data", SweepCsv(rows));
  if (spec.at("picture").get<bool>()) {
    run.DrawPicture("sweep.png", [&](const std::string& path) { DrawSweepHeatMap(path, s, rows); });
  }
  const GainSweepRow& best = BestSweepRow(rows);
  const auto diverged =
      std::count_if(rows.begin(), rows.end(), [](const auto& r) { return r.diverged; });
  json best_json = nullptr;
  if (!best.diverged) {
    best_json = {
        {"kp", best.kp},
        {"ki", best.ki},
        {"kd", best.kd},
        {"sum_sq_error", best.sum_sq_error},
        {"time_to_target_s", best.time_to_target_s ? json(*best.time_to_target_s) : json(nullptr)}};
  }
  return {{"run", cli::RunRecord("sweep", {{"kp", api::ToJson(s.kp)},
                                           {"ki", api::ToJson(s.ki)},
                                           {"kd", s.run.gains.kd},
                                           {"seconds", s.run.seconds},
                                           {"target_deg", s.run.target_deg},
                                           {"rig", api::ToJson(s.run.rig)}})},
          {"pairs", rows.size()},
          {"diverged", diverged},
          {"best", best_json}};
}

// --- step response ------------------------------------------------------------------------------

std::string StepResponseCsv(const std::vector<LimbSample>& samples) {
  std::string s = "t_s,angle_deg,torque_nm,p_nm,i_nm,d_nm\n";
  char buf[32];
  for (const auto& x : samples) {
    for (double v : {x.t_s, x.angle_deg, x.torque_nm, x.p_nm, x.i_nm, x.d_nm}) {
      s.append(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
      s += ',';
    }
    s.back() = '\n';
  }
  return s;
}

json StepResponseDocument(const LimbRunSpec& spec, const StepResponse& response) {
  json doc = api::ToJson(response.summary);
  doc["run"] = cli::RunRecord("step-response", {{"gains", api::ToJson(spec.gains)},
                                                {"seconds", spec.seconds},
                                                {"target_deg", spec.target_deg},
                                                {"tolerance_deg", spec.tolerance_deg},
                                                {"rig", api::ToJson(spec.rig)}});
  return doc;
}

void DrawStepResponse(const std::string& path, const LimbRunSpec& spec, const StepResponse& r) {
  plot::Series angle{"angle", {}, {}}, target{"target", {}, {}};
  plot::Series torque{"torque", {}, {}}, p{"P", {}, {}}, i{"I", {}, {}}, d{"D", {}, {}};
  for (const auto& x : r.samples) {
    angle.x.push_back(x.t_s);
    angle.y.push_back(x.angle_deg);
    for (auto* s : {&torque, &p, &i, &d}) s->x.push_back(x.t_s);
    torque.y.push_back(x.torque_nm);
    p.y.push_back(x.p_nm);
    i.y.push_back(x.i_nm);
    d.y.push_back(x.d_nm);
  }
  target.x = {0.0, spec.seconds};
  target.y = {spec.target_deg, spec.target_deg};
  char title[160];
  std::snprintf(title, sizeof title, "Step response on the lifted limb: Kp %g, Ki %g, Kd %g",
                spec.gains.kp, spec.gains.ki, spec.gains.kd);
  plot::WriteLinePlots(path, title,
                       {{"joint angle", "t (s)", "angle (deg)", {angle, target}},
                        {"torque and its PID terms", "t (s)", "torque (N m)", {torque, p, i, d}}});
}

namespace {

LimbRunSpec StepResponseSpecFromJson(const json& spec) {
  LimbRunSpec s;
  s.gains = {spec.at("kp").get<double>(),
             spec.at("ki").get<double>(),
             spec.at("kd").get<double>(),
             {},
             {}};
  s.seconds = spec.at("seconds").get<double>();
  s.target_deg = spec.at("target_deg").get<double>();
  s.tolerance_deg = spec.at("tolerance_deg").get<double>();
  if (!spec.at("gravity").get<bool>()) s.rig.gravity_z = 0.0;
  InputCheck("", [&] { s.Validate(); });
  return s;
}

}  // namespace

void CheckStepResponseJob(const json& spec, const Resolver&) { StepResponseSpecFromJson(spec); }

json RunStepResponseJob(const json& spec, JobRun& run) {
  const LimbRunSpec s = StepResponseSpecFromJson(spec);
  run.Progress(0.0, "running");
  const StepResponse r = RunStepResponse(s);
  run.CheckCancel();
  if (spec.at("csv").get<bool>()) {
    run.WriteArtifact("step_response.csv", "text/csv", "data", StepResponseCsv(r.samples));
  }
  if (spec.at("picture").get<bool>()) {
    run.DrawPicture("step_response.png",
                    [&](const std::string& path) { DrawStepResponse(path, s, r); });
  }
  return StepResponseDocument(s, r);
}

}  // namespace hexapod::jobs
