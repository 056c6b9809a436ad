// `hexapod terrain-suite`: walks on seeded random terrain of rising height (SPEC §8.5), judged
// against a flat-ground walk; a table, a JSON document (docs/terrain.md) and a picture.

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "server/cli/command.hpp"
#include "server/cli/output_file.hpp"
#include "server/cli/picture.hpp"
#include "server/cli/progress.hpp"
#include "server/cli/ranges.hpp"
#include "server/jobs/terrain_suite_job.hpp"
#include "sim/experiments/terrain_suite.hpp"

namespace hexapod::cli {
namespace {

struct TerrainSuiteOptions {
  std::string heights = "0,0.01,0.02,0.03,0.05";
  int seeds = 10;
  std::uint32_t first_seed = 1;
  double seconds = 30.0;
  int workers = 0;
  std::string kind = "boxes";
  double density = TerrainSpec{}.density_per_m2;
  double size = TerrainSpec{}.box_size_m;
  double cell = TerrainSpec{}.cell_m;
  std::string preset = "default";
  std::string json;
  std::string picture;
};

TerrainSuiteSpec BuildSpec(const TerrainSuiteOptions& o) {
  TerrainSuiteSpec spec;
  spec.heights_m = ParseNumberList(o.heights, "--heights");
  for (double h : spec.heights_m) {
    if (h < 0.0) {
      char text[32];
      std::snprintf(text, sizeof text, "%g", h);
      throw std::invalid_argument(std::string("--heights: ") + text + " is negative");
    }
  }
  spec.seeds = o.seeds;
  spec.first_seed = o.first_seed;
  spec.seconds = o.seconds;
  spec.terrain.kind = o.kind == "heightfield" ? TerrainKind::kHeightField : TerrainKind::kBoxes;
  spec.terrain.density_per_m2 = o.density;
  spec.terrain.box_size_m = o.size;
  spec.terrain.cell_m = o.cell;
  spec.base.preset = o.preset;
  spec.Validate();
  return spec;
}

void PrintTable(const TerrainSuiteSpec& spec, const TerrainSuiteResult& r, std::FILE* out) {
  std::fprintf(out,
               "Terrain suite: %s, %d seed%s per height, %g s walks\n"
               "flat reference: %.3f m (%.2f m/min); a walk passes without a fall and with "
               ">= %.3f m\n",
               std::string(TerrainKindName(spec.terrain.kind)).c_str(), spec.seeds,
               spec.seeds == 1 ? "" : "s", spec.seconds, r.flat.distance_m, r.flat.speed_m_per_min,
               r.pass_distance_m);
  std::fprintf(out, "%10s %6s %7s %6s %10s %16s %14s\n", "height_m", "walks", "passed", "falls",
               "pass_rate", "median_m_per_min", "median_|yaw|_deg");
  for (const auto& h : r.heights) {
    std::fprintf(out, "%10.3f %6d %7d %6d %10.2f %16.2f %14.2f\n", h.height_m, h.walks, h.passed,
                 h.falls, h.pass_rate, h.median_speed_m_per_min, h.median_abs_heading_change_deg);
  }
}

int RunTerrainSuiteCommand(const TerrainSuiteOptions& o) {
  // Validate everything before touching any output file.
  TerrainSuiteSpec spec;
  std::unique_ptr<PendingFile> json_file;
  try {
    spec = BuildSpec(o);
    json_file = std::make_unique<PendingFile>(o.json);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "hexapod terrain-suite: %s\n", e.what());
    return kExitBadInput;
  }

  const std::size_t walks = jobs::TerrainSuiteWalks(spec);
  const std::size_t raised = (walks - 1) / static_cast<std::size_t>(spec.seeds);
  const int workers = ResolveWorkers(o.workers);
  std::fprintf(stderr,
               "terrain suite: %zu walks of %g s (a flat reference, then %zu heights x %d "
               "seeds) on %d worker%s\n",
               walks, spec.seconds, raised, spec.seeds, workers, workers == 1 ? "" : "s");
  ProgressBar bar("terrain-suite", static_cast<double>(walks), "walks");
  const auto t0 = std::chrono::steady_clock::now();
  const TerrainSuiteResult result = RunTerrainSuite(
      spec, workers, [&](std::size_t done, std::size_t) { bar.Update(static_cast<double>(done)); });
  bar.Finish();
  if (!result.completed) {
    std::fprintf(stderr, "hexapod terrain-suite: cancelled\n");
    return kExitFailure;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  json_file->stream() << jobs::TerrainSuiteDocument(spec, result).dump(2) << '\n';
  json_file->Commit();
  PrintTable(spec, result, stdout);
  std::printf("%zu walks in %.1f s on %d worker%s -> %s\n", walks, wall, workers,
              workers == 1 ? "" : "s", o.json.c_str());
  return WriteOptionalPicture("terrain-suite", o.picture,
                              [&] { jobs::DrawTerrainSuite(o.picture, spec, result); });
}

}  // namespace

Command AddTerrainSuiteCommand(CLI::App& root) {
  auto o = std::make_shared<TerrainSuiteOptions>();
  CLI::App* app = root.add_subcommand(
      "terrain-suite", "Walk on seeded random terrain of rising height; pass rates and speeds");
  app->add_option("--heights", o->heights, "Terrain heights (m), comma-separated; 0 is flat")
      ->capture_default_str();
  app->add_option("--seeds", o->seeds, "Terrain seeds per height")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app->add_option("--first-seed", o->first_seed, "First terrain seed")->capture_default_str();
  app->add_option("--seconds", o->seconds, "Simulated time per walk")
      ->capture_default_str()
      ->check(CLI::Range(0.005, 3600.0));
  app->add_option("--workers", o->workers, "Worker threads (0: one per core)")
      ->capture_default_str()
      ->check(CLI::Range(0, 256));
  app->add_option("--kind", o->kind, "Terrain kind")
      ->capture_default_str()
      ->check(CLI::IsMember({"boxes", "heightfield"}));
  app->add_option("--density", o->density, "boxes: boxes per m^2")->capture_default_str();
  app->add_option("--size", o->size, "boxes: box side (m)")->capture_default_str();
  app->add_option("--cell", o->cell, "heightfield: spacing of the random heights (m)")
      ->capture_default_str();
  app->add_option("--preset", o->preset, "PID gain preset")
      ->capture_default_str()
      ->check(CLI::IsMember(PresetNames()));
  app->add_option("--json", o->json, "Write the results as JSON (docs/terrain.md)")->required();
  app->add_option("--picture", o->picture, "PNG: pass rate and median speed against height");
  return {app, [o] { return RunTerrainSuiteCommand(*o); }};
}

}  // namespace hexapod::cli
