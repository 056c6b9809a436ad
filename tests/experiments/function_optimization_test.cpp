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

TEST(FunctionStudy, TheEvaluationCapStopsEachRun) {
  FunctionStudySpec spec;
  spec.optimizer = "de";
  spec.generations = 1000;
  spec.max_evaluations = 500;
  spec.seeds = {1, 2};
  for (const FunctionRun& r : RunRastriginStudy(spec, 2).runs) {
    EXPECT_GE(r.evaluations, 500);
    EXPECT_LT(r.evaluations, 500 + 20 + 1);  // at most one generation (20 for n = 2) past it
    EXPECT_LT(r.best_per_generation.size(), 1000u);
  }
}

TEST(RotatedRastrigin, IsRastriginOfARotatedPoint) {
  const Problem plain = Rastrigin(5, 10.0);
  const Problem rotated = RotatedRastrigin(5, 10.0, 3);
  EXPECT_NEAR(rotated.fitness(Eigen::VectorXd::Zero(5)), 0.0, 1e-12);
  Eigen::VectorXd x(5);
  x << 0.3, -1.2, 2.0, 0.7, -0.1;
  // A rotation keeps |x|, so A·n + Σ(y² − A cos 2πy) lies in [|x|², |x|² + 2·A·n]; the cosine
  // terms change.
  const double quad = x.squaredNorm();
  EXPECT_NE(rotated.fitness(x), plain.fitness(x));
  EXPECT_GE(rotated.fitness(x), quad);
  EXPECT_LE(rotated.fitness(x), quad + 2 * 10.0 * 5);
  EXPECT_EQ(rotated.fitness(x), RotatedRastrigin(5, 10.0, 3).fitness(x));  // seeded
  EXPECT_NE(rotated.fitness(x), RotatedRastrigin(5, 10.0, 4).fitness(x));
}

}  // namespace
}  // namespace hexapod
