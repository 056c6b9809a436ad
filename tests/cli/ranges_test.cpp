#include "server/cli/ranges.hpp"

#include <gtest/gtest.h>

namespace hexapod::cli {
namespace {

void ExpectError(std::string_view text, const std::string& needle) {
  try {
    ParseGridAxis(text, "--kp");
    FAIL() << "accepted '" << text << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Ranges, GridAxes) {
  const GridAxis a = ParseGridAxis("0.1:10.2:0.1", "--kp");
  EXPECT_EQ(a.Values().size(), 102u);
  EXPECT_EQ(ParseGridAxis("6", "--kp").Values(), std::vector<double>{6.0});
  ExpectError("2:1:0.1", "below start");
  ExpectError("0:1:0", "step");
  ExpectError("0:1:-1", "step");
  ExpectError("0:1", "START:STOP:STEP");
  ExpectError("a:1:0.1", "'a' is not a number");
  ExpectError("", "not a number");
  ExpectError("0:nan:0.1", "not a number");
}

TEST(Ranges, NumberLists) {
  EXPECT_EQ(ParseNumberList("0,0.01,0.05", "--heights"), (std::vector<double>{0, 0.01, 0.05}));
  EXPECT_THROW(ParseNumberList("", "--heights"), std::invalid_argument);
  EXPECT_THROW(ParseNumberList("0,,1", "--heights"), std::invalid_argument);
  EXPECT_THROW(ParseNumberList("0,x", "--heights"), std::invalid_argument);
}

}  // namespace
}  // namespace hexapod::cli
