#include "sim/experiments/terrain_suite.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hexapod {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

void TerrainSuiteSpec::Validate() const {
  base.Validate();
  if (base.physics.solver != Solver::kStep) {
    throw std::invalid_argument(
        "terrain suite: physics.solver must be step (quick shares ODE's process-global RNG "
        "between worker threads)");
  }
  if (terrain.kind != TerrainKind::kBoxes && terrain.kind != TerrainKind::kHeightField) {
    throw std::invalid_argument("terrain suite: kind must be boxes or heightfield, got " +
                                std::string(TerrainKindName(terrain.kind)));
  }
  if (heights_m.empty()) throw std::invalid_argument("terrain suite: no heights given");
  for (double h : heights_m) {
    if (!(h >= 0.0 && std::isfinite(h))) {
      throw std::invalid_argument("terrain suite: heights must be >= 0, got " + std::to_string(h));
    }
    TerrainFor(h, first_seed).Validate();  // e.g. too tall
  }
  if (seeds < 1 || seeds > 100000) {
    throw std::invalid_argument("terrain suite: seeds must be in 1..100000, got " +
                                std::to_string(seeds));
  }
  if (!(seconds > 0.0 && seconds <= 3600.0)) {
    throw std::invalid_argument("terrain suite: seconds must be in (0, 3600], got " +
                                std::to_string(seconds));
  }
  if (!(pass_fraction >= 0.0 && pass_fraction <= 1.0)) {
    throw std::invalid_argument("terrain suite: pass_fraction must be in [0, 1]");
  }
}

TerrainSpec TerrainSuiteSpec::TerrainFor(double height_m, std::uint32_t seed) const {
  if (height_m == 0.0) return TerrainSpec{};
  TerrainSpec t = terrain;
  t.height_m = height_m;
  t.seed = seed;
  return t;
}

TerrainWalk RunTerrainWalk(const Scenario& scenario, double seconds) {
  // The same loop as `hexapod simulate`, so any walk can be replayed there.
  Simulation sim(scenario);
  TerrainWalk w;
  w.terrain = scenario.terrain;
  w.metrics = RunWalk(sim, seconds);
  w.distance_m = w.metrics.distance_m;
  w.speed_m_per_min = w.metrics.duration_s > 0.0 ? 60.0 * w.distance_m / w.metrics.duration_s : 0.0;
  w.heading_change_deg = w.metrics.heading_change_deg;
  w.fell = w.metrics.fell;
  w.divergence = sim.divergence();
  return w;
}

TerrainSuiteResult RunTerrainSuite(const TerrainSuiteSpec& spec, int workers,
                                   const ProgressFn& progress, const CancelToken* cancel) {
  spec.Validate();
  // Item 0 is the flat reference; then every (non-zero height, seed). Height-0 walks would
  // repeat the reference exactly (terrain seeds mean nothing on flat ground), so they reuse it.
  struct Item {
    double height_m;
    std::uint32_t seed;
  };
  std::vector<Item> items = {{0.0, 0}};
  for (double h : spec.heights_m) {
    if (h == 0.0) continue;
    for (int s = 0; s < spec.seeds; ++s) {
      items.push_back({h, spec.first_seed + static_cast<std::uint32_t>(s)});
    }
  }
  std::vector<TerrainWalk> done(items.size());
  TerrainSuiteResult result;
  result.completed = ParallelFor(
      items.size(), workers,
      [&](std::size_t i) {
        Scenario s = spec.base;
        s.terrain = spec.TerrainFor(items[i].height_m, items[i].seed);
        done[i] = RunTerrainWalk(s, spec.seconds);
        done[i].height_m = items[i].height_m;
        done[i].seed = items[i].seed;
      },
      progress, cancel);
  if (!result.completed) return result;

  result.flat = done[0];
  result.pass_distance_m = spec.pass_fraction * result.flat.distance_m;
  const auto judge = [&](TerrainWalk& w) {
    w.passed = !w.fell && !w.divergence && w.distance_m >= result.pass_distance_m;
  };
  judge(result.flat);

  std::size_t next = 1;
  for (double h : spec.heights_m) {
    TerrainHeightSummary sum;
    sum.height_m = h;
    std::vector<double> speeds, headings, abs_headings;
    for (int s = 0; s < spec.seeds; ++s) {
      TerrainWalk w;
      if (h == 0.0) {
        w = result.flat;
        w.seed = spec.first_seed + static_cast<std::uint32_t>(s);
      } else {
        w = done[next++];
      }
      judge(w);
      ++sum.walks;
      sum.passed += w.passed ? 1 : 0;
      sum.falls += w.fell ? 1 : 0;
      speeds.push_back(w.speed_m_per_min);
      headings.push_back(w.heading_change_deg);
      abs_headings.push_back(std::abs(w.heading_change_deg));
      result.walks.push_back(std::move(w));
    }
    sum.pass_rate = static_cast<double>(sum.passed) / sum.walks;
    sum.median_speed_m_per_min = Median(speeds);
    sum.median_heading_change_deg = Median(headings);
    sum.median_abs_heading_change_deg = Median(abs_headings);
    result.heights.push_back(sum);
  }
  return result;
}

}  // namespace hexapod
