// The palette: one set of colours for the renderer and the dashboard (static/palette.json).

#include "sim/render/palette.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

namespace hexapod::render {
namespace {

const std::filesystem::path kPaletteFile =
    std::filesystem::path(HEXAPOD_SOURCE_DIR) / "static" / "palette.json";

// static/palette.json is PaletteJson() byte for byte. After changing palette.hpp, regenerate it:
// HEXAPOD_WRITE_PALETTE=1 hexapod_render_tests --gtest_filter=RenderPalette.*
TEST(RenderPalette, StaticPaletteJsonIsTheRenderersPalette) {
  if (std::getenv("HEXAPOD_WRITE_PALETTE") != nullptr) {
    std::ofstream(kPaletteFile, std::ios::binary) << PaletteJson();
  }
  std::ifstream in(kPaletteFile, std::ios::binary);
  ASSERT_TRUE(in) << "cannot read " << kPaletteFile;
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), PaletteJson())
      << kPaletteFile << " is stale: regenerate it with HEXAPOD_WRITE_PALETTE=1 "
      << "hexapod_render_tests --gtest_filter=RenderPalette.*";
}

TEST(RenderPalette, JsonNamesEveryColourOnceWithMatchingHexAndRgb) {
  const nlohmann::json doc = nlohmann::json::parse(PaletteJson());
  EXPECT_EQ(doc.at("version"), 1);
  const auto& colours = doc.at("colours");
  EXPECT_EQ(colours.size(), PaletteEntries().size()) << "names must be unique";
  std::set<std::string> hexes;
  for (const PaletteEntry& e : PaletteEntries()) {
    const auto& c = colours.at(std::string(e.name));
    EXPECT_EQ(c.at("hex"), HexOf(e.colour));
    EXPECT_EQ(c.at("rgb"), (nlohmann::json{e.colour.r, e.colour.g, e.colour.b}));
    EXPECT_FALSE(c.at("meaning").get<std::string>().empty());
    hexes.insert(HexOf(e.colour));
  }
  EXPECT_EQ(hexes.size(), PaletteEntries().size()) << "two entries share a colour";
  // The legend the dashboard draws: controller kind → colour entry.
  for (const auto& [kind, entry] : doc.at("controller").items()) {
    EXPECT_EQ(colours.at(entry.get<std::string>()).at("hex"),
              HexOf(ColourOf(ControllerKindOf(kind))))
        << kind;
  }
  EXPECT_DOUBLE_EQ(doc.at("ghost_alpha").get<double>(), kGhostAlpha);
}

TEST(RenderPalette, ControllerKindsHaveDistinctColours) {
  EXPECT_EQ(ControllerKindOf("pid"), ControllerKind::kPid);
  EXPECT_EQ(ControllerKindOf("lcnn"), ControllerKind::kLcnn);
  EXPECT_EQ(ControllerKindOf("mpc"), ControllerKind::kOther);
  EXPECT_NE(ColourOf(ControllerKind::kPid), ColourOf(ControllerKind::kLcnn));
  EXPECT_NE(ColourOf(ControllerKind::kLcnn), ColourOf(ControllerKind::kOther));
  EXPECT_EQ(HexOf(kPidColour), "#3b7dd8");
}

}  // namespace
}  // namespace hexapod::render
