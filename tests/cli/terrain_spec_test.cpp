#include "server/cli/terrain_spec.hpp"

#include <gtest/gtest.h>

#include <string>

namespace hexapod::cli {
namespace {

// The message of the std::invalid_argument that parsing `text` throws ("" when it does not).
std::string ErrorOf(const std::string& text) {
  try {
    ParseTerrainSpec(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(TerrainSpecText, ParsesEveryKind) {
  EXPECT_EQ(ParseTerrainSpec("flat"), TerrainSpec{});

  const TerrainSpec boxes = ParseTerrainSpec("boxes:height=0.03,seed=4");
  EXPECT_EQ(boxes.kind, TerrainKind::kBoxes);
  EXPECT_DOUBLE_EQ(boxes.height_m, 0.03);
  EXPECT_EQ(boxes.seed, 4u);
  EXPECT_DOUBLE_EQ(boxes.density_per_m2, TerrainSpec{}.density_per_m2);  // default kept
  const TerrainSpec dense = ParseTerrainSpec("boxes:density=5, size=0.1 ,height=0.02");
  EXPECT_DOUBLE_EQ(dense.density_per_m2, 5.0);
  EXPECT_DOUBLE_EQ(dense.box_size_m, 0.1);
  EXPECT_DOUBLE_EQ(dense.height_m, 0.02);
  EXPECT_EQ(ParseTerrainSpec("boxes").kind, TerrainKind::kBoxes);

  const TerrainSpec field = ParseTerrainSpec("heightfield:height=0.05,seed=7,cell=0.5");
  EXPECT_EQ(field.kind, TerrainKind::kHeightField);
  EXPECT_DOUBLE_EQ(field.height_m, 0.05);
  EXPECT_EQ(field.seed, 7u);
  EXPECT_DOUBLE_EQ(field.cell_m, 0.5);

  EXPECT_DOUBLE_EQ(ParseTerrainSpec("slope:deg=5").slope_deg, 5.0);
  EXPECT_DOUBLE_EQ(ParseTerrainSpec("slope:deg=-12.5").slope_deg, -12.5);
  EXPECT_DOUBLE_EQ(ParseTerrainSpec("slope:deg=30").slope_deg, 30.0);
  EXPECT_EQ(ParseTerrainSpec("boxes:seed=4294967295").seed, 4294967295u);
}

TEST(TerrainSpecText, FormatRoundTrips) {
  for (const char* text : {"flat", "boxes:height=0.03,seed=4", "heightfield:height=0.01,cell=1",
                           "slope:deg=-7.25", "boxes:density=0.5,size=1.5"}) {
    const TerrainSpec spec = ParseTerrainSpec(text);
    const std::string canonical = FormatTerrainSpec(spec);
    EXPECT_EQ(ParseTerrainSpec(canonical), spec) << text << " -> " << canonical;
  }
  EXPECT_EQ(FormatTerrainSpec(ParseTerrainSpec("boxes:height=0.03,seed=4")),
            "boxes:height=0.03,seed=4,density=2,size=0.2");
  EXPECT_EQ(FormatTerrainSpec(TerrainSpec{}), "flat");
}

TEST(TerrainSpecText, RejectsBadSpecsWithAClearMessage) {
  struct Case {
    const char* text;
    const char* message_part;
  };
  for (const Case& c : {
           Case{"hills", "unknown kind 'hills'"},
           Case{"", "unknown kind ''"},
           Case{"boxes:hieght=0.03", "unknown key 'hieght'"},
           Case{"slope:height=1", "unknown key 'height' for slope"},
           Case{"flat:seed=1", "unknown key 'seed' for flat"},
           Case{"boxes:height=-0.01", "height must be positive"},
           Case{"boxes:height=0", "height must be positive"},
           Case{"boxes:height=abc", "'abc' is not a number"},
           Case{"boxes:height=", "'' is not a number"},
           Case{"boxes:height=0.03x", "'0.03x' is not a number"},
           Case{"boxes:height=nan", "not a number"},
           Case{"boxes:height=inf", "not a number"},
           Case{"boxes:height=2", "boxes height must be in (0, 1] m, got 2"},
           Case{"boxes:seed=-1", "seed: '-1' is not a whole number"},
           Case{"boxes:seed=1.5", "seed: '1.5' is not a whole number"},
           Case{"boxes:seed=4294967296", "not a whole number"},
           Case{"boxes:height", "expected KEY=VALUE"},
           Case{"boxes:", "expected KEY=VALUE"},
           Case{"boxes:height=0.03,", "expected KEY=VALUE"},
           Case{"boxes:height=0.01,height=0.02", "'height' repeated"},
           Case{"boxes:density=0", "boxes density"},
           Case{"boxes:size=5", "boxes size"},
           Case{"heightfield:cell=0.01", "heightfield cell"},
           Case{"slope:deg=31", "slope deg must be in [-30, 30]"},
           Case{"slope:deg=-45", "slope deg"},
       }) {
    const std::string error = ErrorOf(c.text);
    EXPECT_NE(error.find(c.message_part), std::string::npos)
        << "'" << c.text << "' gave: " << (error.empty() ? "(no error)" : error);
    // Every message quotes the spec it rejects.
    EXPECT_EQ(error.rfind("terrain '" + std::string(c.text) + "'", 0), 0u) << error;
  }
}

}  // namespace
}  // namespace hexapod::cli
