#pragma once
// The terrain robustness suite of SPEC §8.5: walks on seeded random terrain of rising height,
// each judged pass/fail against a walk on flat ground. A pure function of its spec.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sim/engine/simulation.hpp"
#include "sim/experiments/parallel.hpp"

namespace hexapod {

struct TerrainSuiteSpec {
  /// Robot, physics, gait and preset of every walk; its terrain is replaced walk by walk.
  Scenario base;
  /// Kind (boxes or heightfield) and its other parameters (density, size, cell); the height
  /// and seed are set per walk.
  TerrainSpec terrain{.kind = TerrainKind::kBoxes};
  std::vector<double> heights_m = {0.0, 0.01, 0.02, 0.03, 0.05};  ///< 0 is flat ground
  int seeds = 10;  ///< terrain seeds first_seed .. first_seed + seeds − 1
  std::uint32_t first_seed = 1;
  double seconds = 30.0;  ///< every walk, the flat reference included
  /// A walk passes when it did not fall and its net forward progress is at least this fraction
  /// of the flat walk's.
  double pass_fraction = 0.5;

  /// Throws std::invalid_argument naming the bad field: no or negative heights, a kind other
  /// than boxes or heightfield, seeds < 1, seconds out of (0, 3600], the quick solver (it shares
  /// ODE's process-global RNG between the worker threads, so results would depend on timing).
  void Validate() const;
  /// The terrain of one walk (flat for height 0).
  TerrainSpec TerrainFor(double height_m, std::uint32_t seed) const;
};

/// One walk and how it did.
struct TerrainWalk {
  double height_m = 0.0;
  std::uint32_t seed = 0;
  TerrainSpec terrain;
  GaitMetrics metrics;           ///< SPEC §9 over the walk (heights are absolute z)
  double distance_m = 0.0;       ///< net +Y progress of the body, whole run
  double speed_m_per_min = 0.0;  ///< distance_m per minute of the whole run
  double heading_change_deg = 0.0;
  bool fell = false;
  std::optional<Divergence> divergence;  ///< the simulation blew up (the walk fails)
  bool passed = false;
};

/// The walks of one height.
struct TerrainHeightSummary {
  double height_m = 0.0;
  int walks = 0;
  int passed = 0;
  int falls = 0;
  double pass_rate = 0.0;                      ///< passed / walks
  double median_speed_m_per_min = 0.0;         ///< of TerrainWalk::speed_m_per_min
  double median_heading_change_deg = 0.0;      ///< signed (left > 0)
  double median_abs_heading_change_deg = 0.0;  ///< of |heading change|
};

struct TerrainSuiteResult {
  TerrainWalk flat;                           ///< the flat-ground reference walk
  double pass_distance_m = 0.0;               ///< pass_fraction × flat.distance_m
  std::vector<TerrainHeightSummary> heights;  ///< in the order of spec.heights_m
  std::vector<TerrainWalk> walks;  ///< height-major, seed-minor; height 0 repeats the flat walk
  bool completed = false;          ///< false when cancelled (the rest is then incomplete)
};

/// Runs the suite on `workers` threads (0: one per core); the result is identical for any
/// worker count. `progress` counts walks (the flat reference is one; height-0 walks are the
/// reference again and cost nothing).
TerrainSuiteResult RunTerrainSuite(const TerrainSuiteSpec& spec, int workers,
                                   const ProgressFn& progress = {},
                                   const CancelToken* cancel = nullptr);

/// One walk of `seconds` on `scenario` (used by the suite; handy for tests).
TerrainWalk RunTerrainWalk(const Scenario& scenario, double seconds);

}  // namespace hexapod
