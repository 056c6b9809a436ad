#pragma once
// The terrain suite (SPEC §8.5): the core shared by `hexapod terrain-suite` and its job.

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>

#include "sim/experiments/terrain_suite.hpp"

namespace hexapod::jobs {

/// Walks the suite simulates: the flat reference, then every seed of every raised height.
std::size_t TerrainSuiteWalks(const TerrainSuiteSpec& spec);
/// The suite document of docs/terrain.md, with "run" (preset, physics, gait).
nlohmann::json TerrainSuiteDocument(const TerrainSuiteSpec& spec, const TerrainSuiteResult& r);
/// PNG: pass rate and median speed against height.
void DrawTerrainSuite(const std::string& path, const TerrainSuiteSpec& spec,
                      const TerrainSuiteResult& r);

}  // namespace hexapod::jobs
