// `hexapod compare`: the same walk all-PID and with some joints swapped (e.g. to an LCNN).

#include <cstdio>
#include <memory>
#include <tuple>

#include "api/json_codec.hpp"
#include "server/cli/command.hpp"
#include "server/cli/joint_specs.hpp"
#include "server/cli/output_file.hpp"
#include "server/cli/picture.hpp"
#include "server/cli/run_record.hpp"
#include "server/plot/plot.hpp"
#include "sim/experiments/walk_comparison.hpp"

namespace hexapod::cli {
namespace {

struct CompareOptions {
  std::vector<std::string> joints;
  double seconds = 40.0;
  std::uint32_t seed = 1;
  std::string preset = "default";
  std::string json;
  std::string picture;
};

nlohmann::json ToJson(const SeriesComparison& c, const ProfileComparison& p) {
  return {{"correlation", c.correlation},
          {"rms_difference", c.rms_difference},
          {"phase_lag_s", c.phase_lag_s},
          {"cycle_profile",
           {{"correlation", p.correlation},
            {"rms_difference", p.rms_difference},
            {"baseline_cycles", p.baseline_cycles},
            {"swapped_cycles", p.swapped_cycles}}}};
}

void Draw(const std::string& path, int joint, const JointComparison& c, double dt) {
  // The first 10 s: enough cycles to see phase and shape.
  const std::size_t n =
      std::min<std::size_t>(c.baseline_angle_deg.size(), static_cast<std::size_t>(10.0 / dt));
  auto series = [&](const char* title, const std::vector<double>& v) {
    plot::Series s{title, {}, {}};
    for (std::size_t i = 0; i < n && i < v.size(); ++i) {
      s.x.push_back(static_cast<double>(i + 1) * dt);
      s.y.push_back(v[i]);
    }
    return s;
  };
  plot::WriteLinePlots(
      path, JointName(joint) + ": all-PID walk vs swapped controller",
      {{"joint angle",
        "t (s)",
        "deg",
        {series("all PID", c.baseline_angle_deg), series("swapped", c.swapped_angle_deg)}},
       {"joint torque",
        "t (s)",
        "N m",
        {series("all PID", c.baseline_torque_nm), series("swapped", c.swapped_torque_nm)}},
       {"foot Fz",
        "t (s)",
        "N",
        {series("all PID", c.baseline_fz_n), series("swapped", c.swapped_fz_n)}}},
      900, 260);
}

int RunCompare(const CompareOptions& o) {
  Scenario scenario;
  scenario.preset = o.preset;
  scenario.physics.seed = o.seed;
  std::vector<std::unique_ptr<JointController>> owned;
  std::vector<std::pair<int, const JointController*>> swaps;
  try {
    if (o.joints.empty()) throw std::invalid_argument("--joint: name at least one joint to swap");
    scenario.Validate();
    const auto& registry = ControllerRegistry::Instance();
    for (const auto& text : o.joints) {
      const JointAssignment a = ParseJointAssignment(text);
      for (int j : a.joints) {
        try {
          owned.push_back(registry.Create(a.kind, a.args, j));
        } catch (const std::invalid_argument& e) {
          throw std::invalid_argument("--joint '" + a.text + "': " + e.what());
        }
        swaps.emplace_back(j, owned.back().get());
      }
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "hexapod compare: %s\n", e.what());
    return kExitBadInput;
  }

  const WalkComparison r = CompareWalks(scenario, o.seconds, swaps);
  const double ratio =
      r.baseline.distance_m != 0.0 ? r.swapped.distance_m / r.baseline.distance_m : 0.0;
  nlohmann::json doc = {
      {"baseline", api::ToJson(r.baseline)},
      {"swapped", api::ToJson(r.swapped)},
      {"distance_ratio", ratio},
      {"swapped_divergence", r.swapped_divergence
                                 ? nlohmann::json{{"t_s", r.swapped_divergence->t_s},
                                                  {"reason", r.swapped_divergence->reason}}
                                 : nlohmann::json(nullptr)},
      {"run", RunRecord("compare", {{"seconds", o.seconds},
                                    {"seed", o.seed},
                                    {"preset", o.preset},
                                    {"joints", o.joints},
                                    {"physics", api::ToJson(scenario.physics)}})}};
  std::printf("%-10s %-8s %12s %12s %12s %14s %12s\n", "joint", "signal", "correlation", "rms diff",
              "lag (s)", "cycle corr", "cycle rms");
  for (const auto& [j, c] : r.joints) {
    doc["joints"][JointName(j)] = {{"angle", ToJson(c.angle, c.angle_profile)},
                                   {"torque", ToJson(c.torque, c.torque_profile)},
                                   {"foot_fz", ToJson(c.foot_fz, c.foot_fz_profile)}};
    const std::tuple<const char*, const SeriesComparison*, const ProfileComparison*> rows[] = {
        {"angle", &c.angle, &c.angle_profile},
        {"torque", &c.torque, &c.torque_profile},
        {"foot_fz", &c.foot_fz, &c.foot_fz_profile}};
    for (const auto& [name, s, p] : rows) {
      std::printf("%-10s %-8s %12.4f %12.4f %12.3f %14.4f %12.4f\n", JointName(j).c_str(), name,
                  s->correlation, s->rms_difference, s->phase_lag_s, p->correlation,
                  p->rms_difference);
    }
  }
  std::printf("distance: all PID %.3f m, swapped %.3f m (%.0f %%); fell: %s / %s\n",
              r.baseline.distance_m, r.swapped.distance_m, 100.0 * ratio,
              r.baseline.fell ? "yes" : "no", r.swapped.fell ? "yes" : "no");
  if (r.swapped_divergence) {
    std::printf("the swapped walk diverged at %.3f s: %s\n", r.swapped_divergence->t_s,
                r.swapped_divergence->reason.c_str());
  }
  if (!o.json.empty()) {
    PendingFile out(o.json);
    out.stream() << doc.dump(2) << '\n';
    out.Commit();
  }
  return WriteOptionalPicture("compare", o.picture, [&] {
    Draw(o.picture, r.joints.begin()->first, r.joints.begin()->second, r.dt_s);
  });
}

}  // namespace

Command AddCompareCommand(CLI::App& root) {
  auto o = std::make_shared<CompareOptions>();
  CLI::App* app = root.add_subcommand(
      "compare", "Walk all-PID, then with swapped joints, and compare the swapped joints");
  app->add_option("--joint", o->joints, "Swap, e.g. leg1.hip1=lcnn:model.json")->required();
  app->add_option("--seconds", o->seconds, "Simulated duration")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 3600.0));
  app->add_option("--seed", o->seed, "Seed of both runs")->capture_default_str();
  app->add_option("--preset", o->preset, "PID preset of the other joints")
      ->capture_default_str()
      ->check(CLI::IsMember(PresetNames()));
  app->add_option("--json", o->json, "Comparison and both runs' metrics as JSON");
  app->add_option("--picture", o->picture, "PNG: angle, torque and foot Fz of the first joint");
  return {app, [o] { return RunCompare(*o); }};
}

}  // namespace hexapod::cli
