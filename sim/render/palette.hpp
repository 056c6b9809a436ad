#pragma once
// The colours of every picture, in one place: the renderer draws with them and the dashboard
// reads the same values from static/palette.json (written from PaletteJson(), checked by a test).

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace hexapod::render {

/// An sRGB colour, 8 bits per channel.
struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb&) const = default;
};

/// What a joint's controller is, for its colour. Kinds other than the two of the study (a new
/// registry kind) share one colour.
enum class ControllerKind : std::uint8_t { kPid, kLcnn, kOther };
/// "pid" → kPid, "lcnn" → kLcnn, anything else → kOther.
ControllerKind ControllerKindOf(std::string_view registry_kind);

/// A named colour of the palette; `name` is its key in static/palette.json.
struct PaletteEntry {
  std::string_view name;
  Rgb colour;
  std::string_view meaning;
};

// Segments by controller kind (the legend the dashboard shows beside its joint table).
inline constexpr Rgb kPidColour{0x3b, 0x7d, 0xd8};    // blue
inline constexpr Rgb kLcnnColour{0xf2, 0x8e, 0x2b};   // orange
inline constexpr Rgb kOtherColour{0xa0, 0x6c, 0xc4};  // violet
// The robot.
inline constexpr Rgb kBodyColour{0x5a, 0x63, 0x6b};         // slate
inline constexpr Rgb kFootColour{0x30, 0x33, 0x36};         // a foot in the air
inline constexpr Rgb kFootContactColour{0xff, 0xd4, 0x2a};  // a foot on the ground
inline constexpr Rgb kForceColour{0xe0, 0x3c, 0x31};        // ground force on a foot
inline constexpr Rgb kGhostColour{0x4c, 0xd2, 0xff};        // target pose (drawn translucent)
inline constexpr Rgb kTrailColour{0x1a, 0xa3, 0x9a};        // walked path of the body
// The world.
inline constexpr Rgb kGroundLightColour{0xe4, 0xe2, 0xda};
inline constexpr Rgb kGroundDarkColour{0xcc, 0xc9, 0xbf};
inline constexpr Rgb kGridColour{0x9a, 0x97, 0x8d};        // metre lines
inline constexpr Rgb kTerrainColour{0xa8, 0x86, 0x5d};     // boxes
inline constexpr Rgb kFieldLightColour{0xb5, 0xc9, 0x9a};  // height field and slope checker
inline constexpr Rgb kFieldDarkColour{0xa3, 0xb8, 0x88};
inline constexpr Rgb kSkyTopColour{0x86, 0xae, 0xd8};
inline constexpr Rgb kSkyHorizonColour{0xdd, 0xe8, 0xf1};
/// The translucency of the target-pose ghost (0 invisible, 1 opaque).
inline constexpr double kGhostAlpha = 0.45;

/// The colour of a segment whose joint runs a controller of `kind`.
constexpr Rgb ColourOf(ControllerKind kind) {
  switch (kind) {
    case ControllerKind::kPid:
      return kPidColour;
    case ControllerKind::kLcnn:
      return kLcnnColour;
    case ControllerKind::kOther:
      return kOtherColour;
  }
  return kOtherColour;
}

/// Every colour above with its palette.json key, in file order.
const std::array<PaletteEntry, 17>& PaletteEntries();

/// "#3b7dd8".
std::string HexOf(Rgb colour);

/// The text of static/palette.json: {"version": 1, "colours": {name: {"hex", "rgb", "meaning"}},
/// "controller": {"pid": name, "lcnn": name, "other": name}, "ghost_alpha": a}.
std::string PaletteJson();

}  // namespace hexapod::render
