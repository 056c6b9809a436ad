#include "server/cli/terrain_spec.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace hexapod::cli {
namespace {

struct KindInfo {
  TerrainKind kind;
  std::vector<std::string_view> keys;
};

const std::array<KindInfo, 4>& Kinds() {
  static const std::array<KindInfo, 4> kinds = {{
      {TerrainKind::kFlat, {}},
      {TerrainKind::kBoxes, {"height", "seed", "density", "size"}},
      {TerrainKind::kHeightField, {"height", "seed", "cell"}},
      {TerrainKind::kSlope, {"deg"}},
  }};
  return kinds;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::string Join(const std::vector<std::string_view>& items) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    out += (i == 0 ? "" : i + 1 == items.size() ? " or " : ", ");
    out += items[i];
  }
  return out;
}

double Number(std::string_view key, std::string_view value) {
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
  if (value.empty() || ec != std::errc() || ptr != value.data() + value.size() ||
      !std::isfinite(v)) {
    throw std::invalid_argument(std::string(key) + ": '" + std::string(value) +
                                "' is not a number");
  }
  return v;
}

std::uint32_t Seed(std::string_view value) {
  unsigned long long v = 0;
  const auto [ptr, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
  if (value.empty() || ec != std::errc() || ptr != value.data() + value.size() ||
      v > std::numeric_limits<std::uint32_t>::max()) {
    throw std::invalid_argument("seed: '" + std::string(value) +
                                "' is not a whole number in 0..4294967295");
  }
  return static_cast<std::uint32_t>(v);
}

void Set(TerrainSpec& spec, std::string_view key, std::string_view value) {
  if (key == "seed") {
    spec.seed = Seed(value);
    return;
  }
  const double v = Number(key, value);
  if (key == "height") {
    if (!(v > 0.0)) {
      throw std::invalid_argument("height must be positive (use 'flat' for no terrain), got " +
                                  std::string(value));
    }
    spec.height_m = v;
  } else if (key == "density") {
    spec.density_per_m2 = v;
  } else if (key == "size") {
    spec.box_size_m = v;
  } else if (key == "cell") {
    spec.cell_m = v;
  } else if (key == "deg") {
    spec.slope_deg = v;
  }
}

void AppendNumber(std::string& s, double v) {
  char buf[32];
  s.append(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

}  // namespace

TerrainSpec ParseTerrainSpec(std::string_view text) {
  const std::string quoted = "terrain '" + std::string(text) + "': ";
  try {
    const std::size_t colon = text.find(':');
    const std::string_view kind_text = Trim(text.substr(0, colon));
    const KindInfo* info = nullptr;
    std::vector<std::string_view> names;
    for (const auto& k : Kinds()) {
      names.push_back(TerrainKindName(k.kind));
      if (kind_text == TerrainKindName(k.kind)) info = &k;
    }
    if (info == nullptr) {
      throw std::invalid_argument("unknown kind '" + std::string(kind_text) + "' (expected " +
                                  Join(names) + ")");
    }
    TerrainSpec spec;
    spec.kind = info->kind;
    if (colon != std::string_view::npos) {
      std::string_view rest = text.substr(colon + 1);
      std::vector<std::string_view> seen;
      while (true) {
        const std::size_t comma = rest.find(',');
        const std::string_view item = Trim(rest.substr(0, comma));
        const std::size_t eq = item.find('=');
        if (eq == std::string_view::npos) {
          throw std::invalid_argument("expected KEY=VALUE, got '" + std::string(item) + "'");
        }
        const std::string_view key = Trim(item.substr(0, eq));
        const std::string_view value = Trim(item.substr(eq + 1));
        bool known = false;
        for (auto k : info->keys) known = known || k == key;
        if (!known) {
          throw std::invalid_argument(
              "unknown key '" + std::string(key) + "' for " +
              std::string(TerrainKindName(info->kind)) +
              (info->keys.empty() ? " (it takes none)" : " (expected " + Join(info->keys) + ")"));
        }
        for (auto k : seen) {
          if (k == key) throw std::invalid_argument("key '" + std::string(key) + "' repeated");
        }
        seen.push_back(key);
        Set(spec, key, value);
        if (comma == std::string_view::npos) break;
        rest = rest.substr(comma + 1);
      }
    }
    spec.Validate();
    return spec;
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(quoted + e.what());
  }
}

std::string FormatTerrainSpec(const TerrainSpec& spec) {
  std::string s(TerrainKindName(spec.kind));
  auto add = [&](const char* key, double v) {
    s += (s.find(':') == std::string::npos ? ":" : ",");
    s += key;
    s += '=';
    AppendNumber(s, v);
  };
  switch (spec.kind) {
    case TerrainKind::kFlat:
      break;
    case TerrainKind::kBoxes:
      add("height", spec.height_m);
      add("seed", spec.seed);
      add("density", spec.density_per_m2);
      add("size", spec.box_size_m);
      break;
    case TerrainKind::kHeightField:
      add("height", spec.height_m);
      add("seed", spec.seed);
      add("cell", spec.cell_m);
      break;
    case TerrainKind::kSlope:
      add("deg", spec.slope_deg);
      break;
  }
  return s;
}

}  // namespace hexapod::cli
