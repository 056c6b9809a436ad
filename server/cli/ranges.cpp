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

}  // namespace hexapod::cli
