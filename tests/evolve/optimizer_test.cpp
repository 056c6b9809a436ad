// Tests for the optimisers behind sim/evolve/optimizer.hpp (SPEC §7).

#include "sim/evolve/optimizer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/evolve/study_ga.hpp"

namespace hexapod {
namespace {

struct RunResult {
  double best = 0.0;
  std::int64_t evaluations_to_target = -1;  ///< -1: target not reached within the budget
};

/// Runs ask/tell until the budget would be exceeded; notes when `target` was first beaten.
RunResult RunOptimizer(Optimizer& optimizer, const Problem& problem, std::int64_t budget,
                       double target = -1.0) {
  RunResult result;
  for (;;) {
    const std::vector<Eigen::VectorXd> candidates = optimizer.Ask();
    if (optimizer.Evaluations() + static_cast<std::int64_t>(candidates.size()) > budget) break;
    std::vector<double> fitness;
    for (const Eigen::VectorXd& x : candidates) fitness.push_back(problem.fitness(x));
    optimizer.Tell(fitness);
    if (result.evaluations_to_target < 0 && optimizer.BestFitness() < target) {
      result.evaluations_to_target = optimizer.Evaluations();
    }
  }
  result.best = optimizer.BestFitness();
  return result;
}

/// Rastrigin with its optimum moved off the box centre, so starting at the centre is no help.
Problem ShiftedRastrigin(int dims, double a, double shift) {
  Problem problem = Rastrigin(dims, a);
  const auto base = problem.fitness;
  problem.fitness = [base, shift](const Eigen::VectorXd& x) {
    return base((x.array() - shift).matrix());
  };
  return problem;
}

Problem Sphere(int dims, double half_width) {
  Problem problem;
  problem.dims = dims;
  problem.lower = Eigen::VectorXd::Constant(dims, -half_width);
  problem.upper = Eigen::VectorXd::Constant(dims, half_width);
  problem.fitness = [](const Eigen::VectorXd& x) { return x.squaredNorm(); };
  return problem;
}

/// Feeds `fitness` to a GA's pending Ask() and returns the candidates.
std::vector<Eigen::VectorXd> AskTell(StudyGa& ga, const std::vector<double>& fitness) {
  std::vector<Eigen::VectorXd> candidates = ga.Ask();
  ga.Tell(fitness);
  return candidates;
}

TEST(Optimizer, RastriginValues) {
  const Problem problem = Rastrigin(2, 2.0);
  EXPECT_EQ(problem.dims, 2);
  EXPECT_DOUBLE_EQ(problem.lower[0], -5.12);
  EXPECT_DOUBLE_EQ(problem.upper[1], 5.12);
  EXPECT_EQ(problem.direction, Direction::kMinimise);
  EXPECT_NEAR(problem.fitness(Eigen::Vector2d(0.0, 0.0)), 0.0, 1e-15);
  // Integer points: cos 2πx = 1, so f = Σ x_i².
  EXPECT_NEAR(problem.fitness(Eigen::Vector2d(1.0, -2.0)), 5.0, 1e-12);
  // Half-integers: cos = −1, f = A·n + Σ (x_i² + A) = 4 + 0.25 + 4 + 2.25.
  EXPECT_NEAR(problem.fitness(Eigen::Vector2d(0.5, 1.5)), 10.5, 1e-12);
  EXPECT_NEAR(Rastrigin(3, 10.0).fitness(Eigen::Vector3d(1.0, 0.0, 0.0)), 1.0, 1e-12);
}

TEST(Optimizer, MakeOptimizerKindsAndErrors) {
  const Problem problem = Rastrigin(2, 2.0);
  for (const std::string kind : {"study-ga", "de", "cmaes"}) {
    OptimizerConfig config;
    config.kind = kind;
    EXPECT_EQ(MakeOptimizer(config, problem)->Name(), kind);
  }
  OptimizerConfig bad;
  bad.kind = "pso";
  try {
    MakeOptimizer(bad, problem);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("pso"), std::string::npos);
    EXPECT_NE(message.find("study-ga"), std::string::npos);
    EXPECT_NE(message.find("de"), std::string::npos);
    EXPECT_NE(message.find("cmaes"), std::string::npos);
  }
  OptimizerConfig negative;
  negative.population = -1;
  EXPECT_THROW(MakeOptimizer(negative, problem), std::invalid_argument);
  Problem mismatched = problem;
  mismatched.upper = Eigen::VectorXd::Ones(3);
  EXPECT_THROW(MakeOptimizer(OptimizerConfig{}, mismatched), std::invalid_argument);
  OptimizerConfig tiny_ga{"study-ga", 1, 1};
  EXPECT_THROW(MakeOptimizer(tiny_ga, problem), std::invalid_argument);
}

TEST(Optimizer, AskTellProtocolIsEnforced) {
  const Problem problem = Rastrigin(2, 2.0);
  for (const std::string kind : {"study-ga", "de", "cmaes"}) {
    auto optimizer = MakeOptimizer({kind, 3, 0}, problem);
    EXPECT_THROW(optimizer->Tell({1.0}), std::logic_error) << kind;
    const auto candidates = optimizer->Ask();
    EXPECT_THROW(optimizer->Ask(), std::logic_error) << kind;
    EXPECT_THROW(optimizer->Tell(std::vector<double>(candidates.size() + 1, 0.0)),
                 std::invalid_argument)
        << kind;
  }
}

TEST(Optimizer, SameSeedSameCandidatesDifferentSeedDifferent) {
  const Problem problem = ShiftedRastrigin(2, 2.0, 0.7);
  for (const std::string kind : {"study-ga", "de", "cmaes"}) {
    auto first = MakeOptimizer({kind, 42, 0}, problem);
    auto second = MakeOptimizer({kind, 42, 0}, problem);
    auto other = MakeOptimizer({kind, 43, 0}, problem);
    RunOptimizer(*first, problem, 600);
    RunOptimizer(*second, problem, 600);
    RunOptimizer(*other, problem, 600);
    ASSERT_EQ(first->Best().size(), 2) << kind;
    // Bit for bit: exact equality, not a tolerance.
    EXPECT_EQ(first->Best(), second->Best()) << kind;
    EXPECT_EQ(first->BestFitness(), second->BestFitness()) << kind;
    EXPECT_EQ(first->Evaluations(), second->Evaluations()) << kind;
    EXPECT_NE(first->Best(), other->Best()) << kind;
  }
}

/// Success rate and median evaluations to f < 1e-3 on Rastrigin n = 2, A = 2 over 10 seeds.
void ExpectSolvesRastrigin(const std::string& kind, double shift) {
  const Problem problem = ShiftedRastrigin(2, 2.0, shift);
  int successes = 0;
  std::vector<std::int64_t> evaluations;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    auto optimizer = MakeOptimizer({kind, seed, 0}, problem);
    const RunResult result = RunOptimizer(*optimizer, problem, 2000, 1e-3);
    if (result.evaluations_to_target > 0) {
      ++successes;
      evaluations.push_back(result.evaluations_to_target);
    }
  }
  std::sort(evaluations.begin(), evaluations.end());
  const std::int64_t median = evaluations.empty() ? -1 : evaluations[evaluations.size() / 2];
  std::printf("[ %s shift %.2f ] %d/10 seeds reach f < 1e-3; median %lld evaluations\n",
              kind.c_str(), shift, successes, static_cast<long long>(median));
  EXPECT_GE(successes, 9) << kind << " shift " << shift;
}

TEST(DifferentialEvolution, SolvesRastrigin2D) {
  ExpectSolvesRastrigin("de", 0.0);
  ExpectSolvesRastrigin("de", 1.3);
}

TEST(DifferentialEvolution, KeepsPopulationSizeAndGreedySelection) {
  const Problem problem = Sphere(3, 1.0);
  auto de = MakeOptimizer({"de", 5, 12}, problem);
  double previous = de->BestFitness();
  for (int generation = 0; generation < 30; ++generation) {
    const auto candidates = de->Ask();
    ASSERT_EQ(candidates.size(), 12u);
    std::vector<double> fitness;
    for (const auto& x : candidates) fitness.push_back(problem.fitness(x));
    de->Tell(fitness);
    EXPECT_LE(de->BestFitness(), previous);
    previous = de->BestFitness();
  }
  EXPECT_EQ(de->Evaluations(), 360);
  EXPECT_THROW(MakeOptimizer({"de", 1, 3}, problem), std::invalid_argument);
}

TEST(CmaEs, SolvesRastrigin2D) {
  ExpectSolvesRastrigin("cmaes", 0.0);
  ExpectSolvesRastrigin("cmaes", 1.3);
}

TEST(CmaEs, ConvergesOnSphere10D) {
  const Problem problem = Sphere(10, 3.0);
  auto cmaes = MakeOptimizer({"cmaes", 7, 0}, problem);
  // Start off-centre by shifting the sphere.
  Problem shifted = problem;
  shifted.fitness = [](const Eigen::VectorXd& x) {
    return (x.array() - 1.0).matrix().squaredNorm();
  };
  const RunResult result = RunOptimizer(*cmaes, shifted, 6000, 1e-10);
  EXPECT_GT(result.evaluations_to_target, 0) << "best " << result.best;
  EXPECT_LT(cmaes->BestFitness(), 1e-10);
  EXPECT_LT((cmaes->Best().array() - 1.0).abs().maxCoeff(), 1e-4);
}

TEST(CmaEs, MaximiseMode) {
  Problem problem = Sphere(4, 2.0);
  problem.direction = Direction::kMaximise;
  problem.fitness = [](const Eigen::VectorXd& x) {
    return -(x.array() - 0.5).matrix().squaredNorm();
  };
  auto cmaes = MakeOptimizer({"cmaes", 3, 0}, problem);
  RunOptimizer(*cmaes, problem, 3000);
  EXPECT_GT(cmaes->BestFitness(), -1e-8);
}

TEST(StudyGa, StartsFromTwoThenOneChildPerGeneration) {
  const Problem problem = Rastrigin(2, 2.0);
  StudyGa ga(problem, 11, 0);
  EXPECT_EQ(ga.MaxSize(), StudyGa::kDefaultMaxSize);
  const auto start = ga.Ask();
  ASSERT_EQ(start.size(), 2u);
  for (const auto& x : start) {
    EXPECT_TRUE((x.array() >= problem.lower.array()).all());
    EXPECT_TRUE((x.array() <= problem.upper.array()).all());
  }
  ga.Tell({problem.fitness(start[0]), problem.fitness(start[1])});
  EXPECT_EQ(ga.Population().size(), 2u);
  EXPECT_EQ(ga.Generation(), 0);
  for (int generation = 1; generation <= 40; ++generation) {
    const auto children = ga.Ask();
    ASSERT_EQ(children.size(), 1u);
    ga.Tell({problem.fitness(children[0])});
    EXPECT_EQ(ga.Generation(), generation);
    // Grows by one per generation up to the maximum, then stays there.
    EXPECT_EQ(ga.Population().size(), static_cast<std::size_t>(std::min(2 + generation, 20)));
  }
  EXPECT_EQ(ga.Evaluations(), 42);
}

TEST(StudyGa, ReplacesWeakestOnlyWhenFitter) {
  const Problem problem = Sphere(2, 1.0);  // minimise; the fitness we tell is what counts
  StudyGa ga(problem, 5, 4);
  AskTell(ga, {3.0, 5.0});
  AskTell(ga, {4.0});
  AskTell(ga, {2.0});
  ASSERT_EQ(ga.Population().size(), 4u);
  const std::vector<Eigen::VectorXd> before = ga.Population();

  // Worse than (and equal to) the weakest, 5.0: the population must not change.
  AskTell(ga, {6.0});
  AskTell(ga, {5.0});
  EXPECT_EQ(ga.Population(), before);
  EXPECT_EQ(ga.Fitnesses(), (std::vector<double>{3.0, 5.0, 4.0, 2.0}));

  // Fitter than the weakest: it takes the weakest's place and nobody else moves.
  const auto child = AskTell(ga, {4.5});
  EXPECT_EQ(ga.Fitnesses(), (std::vector<double>{3.0, 4.5, 4.0, 2.0}));
  EXPECT_EQ(ga.Population()[1], child[0]);
  EXPECT_EQ(ga.Population()[0], before[0]);
  EXPECT_EQ(ga.Population()[2], before[2]);
  EXPECT_EQ(ga.Population()[3], before[3]);
  EXPECT_DOUBLE_EQ(ga.BestFitness(), 2.0);
}

TEST(StudyGa, MaximiseModeHonoursDirection) {
  Problem problem = Sphere(2, 5.12);
  problem.direction = Direction::kMaximise;
  problem.fitness = [](const Eigen::VectorXd& x) { return -x.squaredNorm(); };
  StudyGa ga(problem, 9, 0);
  const RunResult result = RunOptimizer(ga, problem, 3000);
  EXPECT_GT(result.best, -1e-2);
  EXPECT_LE(result.best, 0.0);
  // Every member is at least as good as anything that was kept out, and the best is kept.
  const auto& fitness = ga.Fitnesses();
  EXPECT_EQ(*std::max_element(fitness.begin(), fitness.end()), ga.BestFitness());

  // The direction flips which member is the weakest.
  StudyGa small(problem, 1, 2);
  AskTell(small, {-1.0, -3.0});
  AskTell(small, {-2.0});  // beats −3 when maximising
  EXPECT_EQ(small.Fitnesses(), (std::vector<double>{-1.0, -2.0}));
}

TEST(StudyGa, MutationStepShrinksWithGeneration) {
  // A degenerate box and a population of two identical, equally fit members that no child can
  // beat: crossover of identical parents is the identity, so each child is pure mutation.
  Problem problem = Sphere(20, 0.0);
  problem.fitness = [](const Eigen::VectorXd&) { return 0.0; };
  StudyGa ga(problem, 17, 2);
  AskTell(ga, {0.0, 0.0});
  // Every child's step is bounded by |a·r|/(0.1·generation) ≤ 50/generation.
  auto advance = [&](int generations) {
    for (int i = 0; i < generations; ++i) {
      const auto child = AskTell(ga, {0.0});
      ASSERT_LE(child[0].cwiseAbs().maxCoeff(), 50.0 / ga.Generation() + 1e-12);
    }
  };
  // Raw spread early (generations 1..200) vs late (9801..10000).
  double early = 0.0, late = 0.0, early_scaled = 0.0, late_scaled = 0.0;
  for (int i = 0; i < 200; ++i) {
    const auto child = AskTell(ga, {0.0});
    early += child[0].cwiseAbs().sum();
    early_scaled += child[0].cwiseAbs().sum() * ga.Generation();
  }
  advance(9600);
  for (int i = 0; i < 200; ++i) {
    const auto child = AskTell(ga, {0.0});
    late += child[0].cwiseAbs().sum();
    late_scaled += child[0].cwiseAbs().sum() * ga.Generation();
  }
  EXPECT_GT(early, 0.0);
  EXPECT_GT(early, 20.0 * late);
  // Scaled by the generation the spread is the same distribution: within a factor 1.5.
  EXPECT_LT(std::abs(std::log(early_scaled / late_scaled)), std::log(1.5));
  EXPECT_EQ(ga.Population().size(), 2u);
}

TEST(StudyGa, ImprovesOnRastrigin) {
  // The study's GA often sticks in a local minimum (f ≈ 0.975, 1.95, ...), so only demand that
  // it improves on its starting pair and lands below the first ring of local minima sometimes.
  const Problem problem = Rastrigin(2, 2.0);
  int below_first_ring = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    StudyGa ga(problem, seed, 0);
    const auto start = ga.Ask();
    const double start_best = std::min(problem.fitness(start[0]), problem.fitness(start[1]));
    ga.Tell({problem.fitness(start[0]), problem.fitness(start[1])});
    RunOptimizer(ga, problem, 3002);
    EXPECT_LE(ga.BestFitness(), start_best);
    if (ga.BestFitness() < 0.9) ++below_first_ring;
  }
  std::printf("[ study-ga ] %d/10 seeds below f = 0.9 after 3000 generations\n", below_first_ring);
  EXPECT_GE(below_first_ring, 1);
}

}  // namespace
}  // namespace hexapod
