#pragma once
// Command-line number lists: "START:STOP:STEP" grids and "a,b,c" lists.

#include <string>
#include <string_view>
#include <vector>

#include "sim/experiments/limb_experiments.hpp"

namespace hexapod::cli {

/// Parses a finite number; throws std::invalid_argument "OPTION: 'TEXT' is not a number".
double ParseNumber(std::string_view text, const std::string& option);
/// "0.1:10.2:0.1" (inclusive) or a single value "6". Throws std::invalid_argument naming the
/// option for malformed text, a reversed or empty range, or a step that is not positive.
GridAxis ParseGridAxis(std::string_view text, const std::string& option);
/// "0,0.01,0.02": a non-empty comma-separated list of numbers.
std::vector<double> ParseNumberList(std::string_view text, const std::string& option);

}  // namespace hexapod::cli
