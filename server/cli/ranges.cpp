#include "server/cli/ranges.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace hexapod::cli {
namespace {

std::vector<std::string_view> Split(std::string_view text, char sep) {
  std::vector<std::string_view> parts;
  std::size_t pos = 0;
  while (true) {
    const std::size_t end = text.find(sep, pos);
    parts.push_back(text.substr(pos, end == std::string_view::npos ? end : end - pos));
    if (end == std::string_view::npos) return parts;
    pos = end + 1;
  }
}

}  // namespace

double ParseNumber(std::string_view text, const std::string& option) {
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(v)) {
    throw std::invalid_argument(option + ": '" + std::string(text) + "' is not a number");
  }
  return v;
}

GridAxis ParseGridAxis(std::string_view text, const std::string& option) {
  const auto parts = Split(text, ':');
  GridAxis axis;
  if (parts.size() == 1) {
    axis.start = axis.stop = ParseNumber(parts[0], option);
    axis.step = 1.0;
  } else if (parts.size() == 3) {
    axis = {ParseNumber(parts[0], option), ParseNumber(parts[1], option),
            ParseNumber(parts[2], option)};
  } else {
    throw std::invalid_argument(option + ": expected START:STOP:STEP or one value, got '" +
                                std::string(text) + "'");
  }
  try {
    axis.Values();  // reversed, empty or zero-step ranges fail here
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(option + " '" + std::string(text) + "': " + e.what());
  }
  return axis;
}

std::vector<double> ParseNumberList(std::string_view text, const std::string& option) {
  std::vector<double> values;
  for (std::string_view part : Split(text, ',')) values.push_back(ParseNumber(part, option));
  return values;
}

std::vector<std::uint64_t> SeedRange(std::uint64_t first, std::uint64_t last) {
  constexpr std::uint64_t kMaxSpan = 100000;  // job_evolve.json's "last" says so too
  if (last < first || last - first > kMaxSpan) {
    throw std::invalid_argument("expected first <= last <= first + " + std::to_string(kMaxSpan) +
                                ", got " + std::to_string(first) + " … " + std::to_string(last));
  }
  // Counted from first, so that last = 2^64 - 1 cannot wrap the loop around.
  std::vector<std::uint64_t> seeds;
  for (std::uint64_t i = 0; i <= last - first; ++i) seeds.push_back(first + i);
  return seeds;
}

std::vector<std::uint64_t> ParseSeeds(std::string_view text, const std::string& option) {
  // A seed is a whole number in 0 … 2^64 - 1, checked before the cast (which is undefined
  // outside that).
  const auto seed = [](double v, const std::string& error) {
    if (v < 0 || v != std::floor(v) || v >= 0x1p64) throw std::invalid_argument(error);
    return static_cast<std::uint64_t>(v);
  };
  const std::size_t dash = text.find('-');
  if (dash != std::string_view::npos && text.find(',') == std::string_view::npos) {
    const std::string error =
        option + ": expected FIRST-LAST with 0 <= FIRST <= LAST, got '" + std::string(text) + "'";
    const std::uint64_t first = seed(ParseNumber(text.substr(0, dash), option), error);
    const std::uint64_t last = seed(ParseNumber(text.substr(dash + 1), option), error);
    try {
      return SeedRange(first, last);
    } catch (const std::invalid_argument&) {
      throw std::invalid_argument(error);  // the message in the CLI's FIRST-LAST terms
    }
  }
  std::vector<std::uint64_t> seeds;
  for (double v : ParseNumberList(text, option)) {
    seeds.push_back(seed(v, option + ": not a seed: " + std::string(text)));
  }
  return seeds;
}

}  // namespace hexapod::cli
