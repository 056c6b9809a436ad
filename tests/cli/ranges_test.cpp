#include "server/cli/ranges.hpp"

#include <gtest/gtest.h>

namespace hexapod::cli {
namespace {

// `parse(text)` throws std::invalid_argument whose message contains `needle`.
template <typename Parse>
void ExpectErrorOf(Parse parse, std::string_view text, const std::string& needle) {
  try {
    parse(text);
    FAIL() << "accepted '" << text << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

void ExpectError(std::string_view text, const std::string& needle) {
  ExpectErrorOf([](std::string_view t) { ParseGridAxis(t, "--kp"); }, text, needle);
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

TEST(Ranges, SeedRanges) {
  EXPECT_EQ(SeedRange(5, 7), (std::vector<std::uint64_t>{5, 6, 7}));
  EXPECT_EQ(SeedRange(0, 100000).size(), 100001u);
  constexpr std::uint64_t kLast = ~std::uint64_t{0};
  EXPECT_EQ(SeedRange(kLast - 1, kLast), (std::vector<std::uint64_t>{kLast - 1, kLast}));
  ExpectErrorOf([](std::string_view) { SeedRange(5, 1); }, "5 … 1",
                "expected first <= last <= first + 100000, got 5 … 1");
  ExpectErrorOf([](std::string_view) { SeedRange(0, 100001); }, "0 … 100001", "got 0 … 100001");
}

TEST(Ranges, Seeds) {
  EXPECT_EQ(ParseSeeds("1-4", "--seeds"), (std::vector<std::uint64_t>{1, 2, 3, 4}));
  EXPECT_EQ(ParseSeeds("0-0", "--seeds"), (std::vector<std::uint64_t>{0}));
  EXPECT_EQ(ParseSeeds("1,4,7", "--seeds"), (std::vector<std::uint64_t>{1, 4, 7}));
  EXPECT_EQ(ParseSeeds("9", "--seeds"), (std::vector<std::uint64_t>{9}));
  const auto seeds = [](std::string_view t) { ParseSeeds(t, "--seeds"); };
  const std::string range = "--seeds: expected FIRST-LAST with 0 <= FIRST <= LAST, got '";
  ExpectErrorOf(seeds, "5-1", range + "5-1'");
  ExpectErrorOf(seeds, "0-100001", range + "0-100001'");
  ExpectErrorOf(seeds, "1.5-3", range + "1.5-3'");
  ExpectErrorOf(seeds, "1-x", "--seeds: 'x' is not a number");
  ExpectErrorOf(seeds, "-3", "--seeds: '' is not a number");
  ExpectErrorOf(seeds, "1,-3", "--seeds: not a seed: 1,-3");
  ExpectErrorOf(seeds, "1,2.5", "--seeds: not a seed: 1,2.5");
  ExpectErrorOf(seeds, "1e30", "--seeds: not a seed: 1e30");
}

}  // namespace
}  // namespace hexapod::cli
