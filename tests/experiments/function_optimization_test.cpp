#include "sim/experiments/function_optimization.hpp"

#include <gtest/gtest.h>

namespace hexapod {
namespace {

TEST(FunctionStudy, SameResultsForAnyWorkerCountAndASensibleSummary) {
  FunctionStudySpec spec;
  spec.optimizer = "de";
  spec.generations = 60;
  spec.seeds = {1, 2, 3, 4, 5};
  const FunctionStudy one = RunRastriginStudy(spec, 1);
  const FunctionStudy two = RunRastriginStudy(spec, 2);
  ASSERT_EQ(one.runs.size(), 5u);
  for (std::size_t i = 0; i < one.runs.size(); ++i) {
    EXPECT_EQ(one.runs[i].seed, spec.seeds[i]);
    EXPECT_EQ(one.runs[i].best, two.runs[i].best);
    EXPECT_EQ(one.runs[i].best_per_generation.size(), 60u);
    // The best so far never gets worse.
    for (std::size_t g = 1; g < one.runs[i].best_per_generation.size(); ++g) {
      EXPECT_LE(one.runs[i].best_per_generation[g], one.runs[i].best_per_generation[g - 1]);
    }
    EXPECT_EQ(one.runs[i].best, one.runs[i].best_per_generation.back());
    EXPECT_NEAR(Rastrigin(2, 2.0).fitness(one.runs[i].best_x), one.runs[i].best, 1e-12);
  }
  EXPECT_LE(one.q1, one.median);
  EXPECT_LE(one.median, one.q3);
  EXPECT_GE(one.success_fraction, 0.0);
  EXPECT_LE(one.success_fraction, 1.0);
}

TEST(FunctionStudy, RejectsBadSpecs) {
  FunctionStudySpec spec;
  spec.optimizer = "nope";
  EXPECT_THROW(RunRastriginStudy(spec, 1), std::invalid_argument);
  spec = FunctionStudySpec{};
  spec.seeds.clear();
  EXPECT_THROW(RunRastriginStudy(spec, 1), std::invalid_argument);
  spec = FunctionStudySpec{};
  spec.generations = 0;
  EXPECT_THROW(RunRastriginStudy(spec, 1), std::invalid_argument);
}

}  // namespace
}  // namespace hexapod
