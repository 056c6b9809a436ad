// The terrain-suite kind and the outputs it shares with the CLI.

#include "server/jobs/terrain_suite_job.hpp"

#include <cstdio>

#include "api/json_codec.hpp"
#include "server/cli/run_record.hpp"
#include "server/jobs/kinds.hpp"
#include "server/plot/plot.hpp"

namespace hexapod::jobs {

using nlohmann::json;

std::size_t TerrainSuiteWalks(const TerrainSuiteSpec& spec) {
  std::size_t raised = 0;
  for (double h : spec.heights_m) raised += h > 0.0 ? 1 : 0;
  return 1 + raised * static_cast<std::size_t>(spec.seeds);
}

json TerrainSuiteDocument(const TerrainSuiteSpec& spec, const TerrainSuiteResult& r) {
  json doc = api::TerrainSuiteToJson(spec, r);
  doc["run"] = cli::RunRecord("terrain-suite", {{"preset", spec.base.preset},
                                                {"physics", api::ToJson(spec.base.physics)},
                                                {"gait", api::ToJson(spec.base.gait)}});
  return doc;
}

void DrawTerrainSuite(const std::string& path, const TerrainSuiteSpec& spec,
                      const TerrainSuiteResult& r) {
  plot::Series pass{"pass rate", {}, {}, "linespoints"};
  plot::Series speed{"median speed", {}, {}, "linespoints"};
  for (const auto& h : r.heights) {
    pass.x.push_back(h.height_m);
    pass.y.push_back(h.pass_rate);
    speed.x.push_back(h.height_m);
    speed.y.push_back(h.median_speed_m_per_min);
  }
  const std::string kind(TerrainKindName(spec.terrain.kind));
  char title[160];
  std::snprintf(title, sizeof title, "Terrain suite (%s): %d seeds per height, %g s walks",
                kind.c_str(), spec.seeds, spec.seconds);
  plot::WriteLinePlots(
      path, title,
      {{"walks that did not fall and kept half the flat distance",
        kind + " height (m)",
        "pass rate",
        {pass},
        false,
        std::pair{0.0, 1.05}},
       {"median speed over the whole walk", kind + " height (m)", "speed (m/min)", {speed}}});
}

namespace {

TerrainSuiteSpec SuiteSpecFromJson(const json& spec) {
  TerrainSuiteSpec s;
  s.heights_m = spec.at("heights_m").get<std::vector<double>>();
  s.seeds = spec.at("seeds").get<int>();
  s.first_seed = spec.at("first_seed").get<std::uint32_t>();
  s.seconds = spec.at("seconds").get<double>();
  s.terrain.kind =
      spec.at("terrain") == "heightfield" ? TerrainKind::kHeightField : TerrainKind::kBoxes;
  s.terrain.density_per_m2 = spec.at("density_per_m2").get<double>();
  s.terrain.box_size_m = spec.at("box_size_m").get<double>();
  s.terrain.cell_m = spec.at("cell_m").get<double>();
  s.base.preset = spec.at("preset").get<std::string>();
  InputCheck("", [&] { s.Validate(); });
  return s;
}

}  // namespace

void CheckTerrainSuiteJob(const json& spec, const Resolver&) { SuiteSpecFromJson(spec); }

json RunTerrainSuiteJob(const json& spec, JobRun& run) {
  const TerrainSuiteSpec s = SuiteSpecFromJson(spec);
  const TerrainSuiteResult r =
      RunTerrainSuite(s, run.workers(), CountProgress(run, "walks"), run.ctx().cancel);
  run.CheckCancel();
  if (!r.completed) throw JobCancelled();
  if (spec.at("picture").get<bool>()) {
    run.DrawPicture("terrain_suite.png",
                    [&](const std::string& path) { DrawTerrainSuite(path, s, r); });
  }
  return TerrainSuiteDocument(s, r);
}

}  // namespace hexapod::jobs
