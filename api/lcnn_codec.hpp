#pragma once
// LCNN model files (JSON, versioned): part of the one codec. A model file is self-contained:
// architecture, weights, input/output scaling, the joint it was trained for, provenance.

#include <nlohmann/json.hpp>
#include <string>

#include "api/json_codec.hpp"
#include "sim/learn/lcnn.hpp"

namespace hexapod::api {

inline constexpr const char* kLcnnFormat = "hexapod-lcnn-model";
inline constexpr int kLcnnFormatVersion = 1;

nlohmann::json ToJson(const LcnnModel& model);
/// Throws CodecError naming the JSON path: wrong format or version, missing keys, a weight
/// matrix that does not match the architecture, non-finite numbers, a slope too low.
LcnnModel LcnnModelFromJson(const nlohmann::json& j);

/// Reads and validates a model file; errors name the file.
LcnnModel LoadLcnnModel(const std::string& path);
/// Writes atomically (PATH.partial, then rename).
void SaveLcnnModel(const LcnnModel& model, const std::string& path);

/// Registers the "lcnn" controller kind: `lcnn:MODEL.json`. Call once at program start.
void RegisterLcnnControllerKind();

}  // namespace hexapod::api
