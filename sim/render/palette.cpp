#include "sim/render/palette.hpp"

#include <cstdio>

namespace hexapod::render {

ControllerKind ControllerKindOf(std::string_view registry_kind) {
  if (registry_kind == "pid") return ControllerKind::kPid;
  if (registry_kind == "lcnn") return ControllerKind::kLcnn;
  return ControllerKind::kOther;
}

const std::array<PaletteEntry, 17>& PaletteEntries() {
  static const std::array<PaletteEntry, 17> entries = {{
      {"pid", kPidColour, "segment moved by a PID-controlled joint"},
      {"lcnn", kLcnnColour, "segment moved by an LCNN-controlled joint"},
      {"other", kOtherColour, "segment moved by a joint with another controller kind"},
      {"body", kBodyColour, "robot body"},
      {"foot", kFootColour, "foot in the air"},
      {"foot_contact", kFootContactColour, "foot in contact with the ground"},
      {"force", kForceColour, "ground force on a foot (arrow length proportional to it)"},
      {"ghost", kGhostColour, "target pose of the joints (translucent)"},
      {"trail", kTrailColour, "path walked by the body"},
      {"ground_light", kGroundLightColour, "ground checker, light squares (0.5 m)"},
      {"ground_dark", kGroundDarkColour, "ground checker, dark squares (0.5 m)"},
      {"grid", kGridColour, "ground lines every metre"},
      {"terrain", kTerrainColour, "terrain boxes"},
      {"field_light", kFieldLightColour, "height field and slope, light squares"},
      {"field_dark", kFieldDarkColour, "height field and slope, dark squares"},
      {"sky_top", kSkyTopColour, "sky at the top of the picture"},
      {"sky_horizon", kSkyHorizonColour, "sky at the horizon, and distance fog"},
  }};
  return entries;
}

std::string HexOf(Rgb c) {
  char text[8];
  std::snprintf(text, sizeof text, "#%02x%02x%02x", c.r, c.g, c.b);
  return text;
}

std::string PaletteJson() {
  // Written by hand: sim/ has no JSON library. Names and meanings hold no characters that need
  // escaping.
  std::string out = "{\n  \"version\": 1,\n  \"colours\": {\n";
  const auto& entries = PaletteEntries();
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const PaletteEntry& e = entries[i];
    char rgb[32];
    std::snprintf(rgb, sizeof rgb, "[%d, %d, %d]", e.colour.r, e.colour.g, e.colour.b);
    out += "    \"" + std::string(e.name) + "\": {\"hex\": \"" + HexOf(e.colour) +
           "\", \"rgb\": " + rgb + ", \"meaning\": \"" + std::string(e.meaning) + "\"}";
    out += i + 1 < entries.size() ? ",\n" : "\n";
  }
  char alpha[32];
  std::snprintf(alpha, sizeof alpha, "%.2f", kGhostAlpha);
  out += "  },\n  \"controller\": {\"pid\": \"pid\", \"lcnn\": \"lcnn\", \"other\": \"other\"},\n";
  out += std::string("  \"ghost_alpha\": ") + alpha + "\n}\n";
  return out;
}

}  // namespace hexapod::render
