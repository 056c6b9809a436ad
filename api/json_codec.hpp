#pragma once
// The one JSON codec: turns the simulation's plain structs into JSON and back. Shared by the CLI
// and the server so both speak exactly the same documents.

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "sim/engine/metrics.hpp"
#include "sim/engine/simulation.hpp"
#include "sim/experiments/terrain_suite.hpp"

namespace hexapod::api {

/// A document that does not fit its schema; the message names the JSON path and the problem.
class CodecError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

nlohmann::json ToJson(const GaitPoint& p);
nlohmann::json ToJson(const GaitParams& p);
nlohmann::json ToJson(const GaitMetrics& m);
nlohmann::json ToJson(const PhysicsConfig& p);

/// Reads a gait document over `base`: keys left out keep their values from `base`; unknown keys
/// are errors. A point is {"hip1_deg", "hip2_deg", "knee_deg"} or a three-number array.
GaitParams GaitParamsFromJson(const nlohmann::json& j, const GaitParams& base = {});

/// Parses text as JSON; throws CodecError with the parser's position on bad syntax.
nlohmann::json ParseJson(std::string_view text, const std::string& what);

// --- terrain (docs/terrain.md) ---------------------------------------------------------------

/// {"kind", then the parameters of that kind: height_m, seed, density_per_m2, box_size_m,
/// cell_m, slope_deg}.
nlohmann::json ToJson(const TerrainSpec& t);
/// The inverse of ToJson(TerrainSpec): parameters left out keep their defaults; keys of another
/// kind, bad values (TerrainSpec::Validate) are CodecErrors naming `path`.
TerrainSpec TerrainSpecFromJson(const nlohmann::json& j, const std::string& path = "terrain");
/// One suite walk: height_m, seed, passed, fell, fall_time_s, diverged, divergence,
/// distance_m, speed_m_per_min, heading_change_deg, lateral_drift_m_per_m, max_tilt_deg,
/// min_body_height_m, mean_body_height_m, cycle_period_s.
nlohmann::json ToJson(const TerrainWalk& w);
/// height_m, walks, passed, falls, pass_rate, median_speed_m_per_min,
/// median_heading_change_deg, median_abs_heading_change_deg.
nlohmann::json ToJson(const TerrainHeightSummary& s);
/// The whole suite: its spec (kind, terrain: the kind's other parameters, heights_m, seeds,
/// first_seed, seconds, pass_fraction), flat (the reference walk), flat_distance_m,
/// pass_distance_m, summary (one per height) and walks (height-major, seed-minor).
nlohmann::json TerrainSuiteToJson(const TerrainSuiteSpec& spec, const TerrainSuiteResult& r);

}  // namespace hexapod::api
