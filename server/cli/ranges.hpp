#pragma once
// Command-line number lists: "START:STOP:STEP" grids, "a,b,c" lists and "FIRST-LAST" seeds.

#include <cstdint>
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

/// The seeds FIRST … LAST (inclusive): the one expansion of a seed range, for `--seeds 1-20` and
/// a job spec's {"first", "last"} alike. Throws std::invalid_argument "expected first <= last <=
/// first + 100000, got FIRST … LAST" (no option named: the caller adds its own).
std::vector<std::uint64_t> SeedRange(std::uint64_t first, std::uint64_t last);
/// "1-20" (FIRST-LAST, inclusive, through SeedRange) or "1,4,7": whole numbers from 0. Throws
/// std::invalid_argument naming the option.
std::vector<std::uint64_t> ParseSeeds(std::string_view text, const std::string& option);

}  // namespace hexapod::cli
