#pragma once
// `--terrain SPEC` text: KIND[:KEY=VALUE[,KEY=VALUE...]], e.g. "boxes:height=0.03,seed=4".
// Kinds and keys (docs/terrain.md): flat; boxes: height, seed, density, size; heightfield:
// height, seed, cell; slope: deg.

#include <string>
#include <string_view>

#include "sim/physics/terrain.hpp"

namespace hexapod::cli {

/// Parses and validates SPEC; keys left out keep TerrainSpec's defaults. Throws
/// std::invalid_argument naming the problem: unknown kind, unknown or repeated key, a value
/// that is not a number (or, for seed, not a whole number in 0..4294967295), a height that is
/// not positive, an out-of-range parameter.
TerrainSpec ParseTerrainSpec(std::string_view text);

/// The canonical text of a spec, with every parameter of its kind spelled out; parsing it
/// gives the same spec back.
std::string FormatTerrainSpec(const TerrainSpec& spec);

}  // namespace hexapod::cli
