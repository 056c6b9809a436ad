#pragma once
// The one JSON codec: turns the simulation's plain structs into JSON and back. Shared by the CLI
// and the server so both speak exactly the same documents.

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "sim/engine/metrics.hpp"
#include "sim/engine/simulation.hpp"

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

}  // namespace hexapod::api
