// Tests for the optimisers behind sim/evolve/optimizer.hpp (SPEC §7).

#include "sim/evolve/optimizer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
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

// --- the study GA's per-joint form ------------------------------------------------------------

/// Two starting genotypes per population, rows × cols, with distinct known values.
std::vector<std::vector<Eigen::MatrixXd>> Starts(int populations, int rows, int cols) {
  std::vector<std::vector<Eigen::MatrixXd>> starts(populations);
  for (int p = 0; p < populations; ++p) {
    starts[p].push_back(Eigen::MatrixXd::Constant(rows, cols, 1.0 + p));   // A: the fitter
    starts[p].push_back(Eigen::MatrixXd::Constant(rows, cols, -1.0 - p));  // B
  }
  return starts;
}

StudyGaSettings NoMutation(Crossover crossover) {
  StudyGaSettings s;
  s.crossover = crossover;
  s.mutation_probability = 0.0;
  return s;
}

/// Tells the starting pair with population fitnesses (A fitter than B) and asks for a child.
std::vector<Eigen::MatrixXd> FirstChild(StudyGa& ga, int populations, int rows, int cols) {
  const auto start = ga.Ask();
  EXPECT_EQ(start.size(), 2u);
  ga.TellPerPopulation(
      {1.0, 0.0}, {std::vector<double>(populations, 1.0), std::vector<double>(populations, 0.0)});
  const auto child = ga.Ask();
  EXPECT_EQ(child.size(), 1u);
  std::vector<Eigen::MatrixXd> out;
  for (int p = 0; p < populations; ++p) {
    out.push_back(Eigen::Map<const Eigen::MatrixXd>(child[0].data() + p * rows * cols, rows, cols));
  }
  return out;
}

TEST(StudyGaPerJoint, FirstAskReturnsTheStartsConcatenated) {
  StudyGa ga(Starts(3, 2, 2), Direction::kMaximise, 1, {});
  const auto start = ga.Ask();
  ASSERT_EQ(start.size(), 2u);
  ASSERT_EQ(start[0].size(), 12);
  EXPECT_EQ(start[0].segment(0, 4), Eigen::VectorXd::Constant(4, 1.0));
  EXPECT_EQ(start[0].segment(8, 4), Eigen::VectorXd::Constant(4, 3.0));
  EXPECT_EQ(start[1].segment(4, 4), Eigen::VectorXd::Constant(4, -2.0));
  EXPECT_EQ(ga.PopulationCount(), 3);
  EXPECT_THROW(StudyGa({}, Direction::kMaximise, 1, {}), std::invalid_argument);
  auto one = Starts(1, 2, 2);
  one[0].pop_back();
  EXPECT_THROW(StudyGa(one, Direction::kMaximise, 1, {}), std::invalid_argument);
  auto mixed = Starts(1, 2, 2);
  mixed[0][1] = Eigen::MatrixXd::Zero(3, 2);
  EXPECT_THROW(StudyGa(mixed, Direction::kMaximise, 1, {}), std::invalid_argument);
}

TEST(StudyGaPerJoint, BlendCrossoverPerWeight) {
  StudyGa ga(Starts(2, 3, 4), Direction::kMaximise, 7, NoMutation(Crossover::kBlend));
  const auto child = FirstChild(ga, 2, 3, 4);
  for (int p = 0; p < 2; ++p) {
    const double a = 1.0 + p, b = -1.0 - p;
    // Every weight on the segment between its parents, and the m differ per weight.
    EXPECT_TRUE((child[p].array() <= a).all() && (child[p].array() >= b).all()) << p;
    EXPECT_GT(child[p].maxCoeff() - child[p].minCoeff(), 0.1) << p;
  }
}

TEST(StudyGaPerJoint, MeanCrossoverIsTheMidpoint) {
  auto starts = Starts(1, 3, 4);
  starts[0][1] = Eigen::MatrixXd::Constant(3, 4, 3.0);
  starts[0][1](2, 3) = 7.0;
  StudyGa ga(starts, Direction::kMaximise, 7, NoMutation(Crossover::kMean));
  const auto child = FirstChild(ga, 1, 3, 4);
  Eigen::MatrixXd expected = Eigen::MatrixXd::Constant(3, 4, 2.0);
  expected(2, 3) = 4.0;
  EXPECT_EQ(child[0], expected);
}

/// The cut points seen over many seeds: every child is A up to the cut, B after it.
std::set<int> CutPoints(Crossover crossover, int rows, int cols) {
  std::set<int> cuts;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    StudyGa ga(Starts(1, rows, cols), Direction::kMaximise, seed, NoMutation(crossover));
    const Eigen::MatrixXd child = FirstChild(ga, 1, rows, cols)[0];
    const int lines = crossover == Crossover::kColumn ? cols : rows;
    int cut = 0;
    while (cut < lines && (crossover == Crossover::kColumn ? child.col(cut).isConstant(1.0)
                                                           : child.row(cut).isConstant(1.0))) {
      ++cut;
    }
    for (int k = cut; k < lines; ++k) {
      EXPECT_TRUE(crossover == Crossover::kColumn ? child.col(k).isConstant(-1.0)
                                                  : child.row(k).isConstant(-1.0))
          << "seed " << seed << " line " << k;
    }
    cuts.insert(cut);
  }
  return cuts;
}

TEST(StudyGaPerJoint, SinglePointByColumn) {
  // 43 × 16 as in the study: the cut falls strictly inside, anywhere in 1..15.
  const std::set<int> cuts = CutPoints(Crossover::kColumn, 43, 16);
  EXPECT_GE(*cuts.begin(), 1);
  EXPECT_LE(*cuts.rbegin(), 15);
  EXPECT_GE(cuts.size(), 10u);
}

TEST(StudyGaPerJoint, SinglePointByRow) {
  const std::set<int> cuts = CutPoints(Crossover::kRow, 6, 3);
  EXPECT_EQ(cuts, (std::set<int>{1, 2, 3, 4, 5}));
}

TEST(StudyGaPerJoint, MutationStepIsBoundedAndFlooredOnRequest) {
  for (MutationDraw draw : {MutationDraw::kSymmetric, MutationDraw::kFloored}) {
    StudyGaSettings s;
    s.crossover = Crossover::kMean;
    s.mutation_probability = 1.0;
    s.mutation = draw;
    s.max_size = 2;  // children (fitness 0, not above the weakest) never join: parents stay A, A
    auto starts = Starts(1, 43, 16);
    starts[0][1] = starts[0][0];  // identical parents: the child minus A is pure mutation
    StudyGa ga(starts, Direction::kMaximise, 3, s);
    ga.Ask();
    ga.TellPerPopulation({1.0, 0.0}, {{1.0}, {0.0}});
    for (int g = 1; g <= 5; ++g) {
      const auto child = ga.Ask();
      const Eigen::ArrayXd step = (child[0].array() - 1.0).abs();
      ga.TellPerPopulation({0.0}, {{0.0}});
      // |a·r|/(0.1·g) with |a| ≤ 1, r ≤ 5; floored: |a| ≥ 0.1 and r ≥ 1.
      EXPECT_LE(step.maxCoeff(), 50.0 / g + 1e-12);
      if (draw == MutationDraw::kFloored) {
        EXPECT_GE(step.minCoeff(), 1.0 / g - 1e-12);
      } else {
        EXPECT_LT(step.minCoeff(), 1.0 / g);  // 688 draws: some |a·r| < 0.1
      }
    }
  }
}

TEST(StudyGaPerJoint, EachPopulationGrowsToTheCapThenReplacesItsWeakest) {
  StudyGaSettings s;
  s.max_size = 4;
  StudyGa ga(Starts(2, 2, 2), Direction::kMaximise, 5, s);
  ga.Ask();
  ga.TellPerPopulation({0.0, 0.0}, {{0.5, 0.5}, {0.1, 0.1}});
  for (int g = 1; g <= 2; ++g) {
    ga.Ask();
    ga.TellPerPopulation({0.0}, {{0.2 + g, 0.2}});
    EXPECT_EQ(ga.Members(0).size(), static_cast<std::size_t>(2 + g));
    EXPECT_EQ(ga.Members(1).size(), static_cast<std::size_t>(2 + g));
  }
  // Full. Population 0's child beats its weakest (0.1); population 1's (0.05) does not.
  const std::vector<Eigen::MatrixXd> before1 = ga.Members(1);
  const auto child = ga.Ask();
  ga.TellPerPopulation({0.0}, {{0.3, 0.05}});
  EXPECT_EQ(ga.MemberFitnesses(0), (std::vector<double>{0.5, 0.3, 1.2, 2.2}));
  EXPECT_EQ(ga.Members(0)[1],
            Eigen::MatrixXd(Eigen::Map<const Eigen::MatrixXd>(child[0].data(), 2, 2)));
  EXPECT_EQ(ga.MemberFitnesses(1), (std::vector<double>{0.5, 0.1, 0.2, 0.2}));
  EXPECT_EQ(ga.Members(1), before1);
  EXPECT_DOUBLE_EQ(ga.FittestFitness(0), 2.2);
}

TEST(StudyGaPerJoint, MinimiseFlipsFittestAndWeakest) {
  StudyGaSettings s;
  s.max_size = 2;
  StudyGa ga(Starts(1, 1, 3), Direction::kMinimise, 2, s);
  ga.Ask();
  ga.TellPerPopulation({3.0, 1.0}, {{3.0}, {1.0}});
  EXPECT_DOUBLE_EQ(ga.FittestFitness(0), 1.0);
  EXPECT_EQ(ga.Fittest(0), Eigen::MatrixXd::Constant(1, 3, -1.0));
  ga.Ask();
  ga.TellPerPopulation({2.0}, {{2.0}});  // beats 3.0 when minimising
  EXPECT_EQ(ga.MemberFitnesses(0), (std::vector<double>{2.0, 1.0}));
  EXPECT_DOUBLE_EQ(ga.BestFitness(), 1.0);
}

TEST(StudyGaPerJoint, EvolvedJointsFreeze) {
  StudyGaSettings s;
  s.freeze_at = 0.9;
  StudyGa ga(Starts(2, 2, 3), Direction::kMaximise, 4, s);
  ga.Ask();
  ga.TellPerPopulation({0.5, 0.4}, {{0.95, 0.2}, {0.3, 0.1}});
  EXPECT_TRUE(ga.Frozen(0));
  EXPECT_FALSE(ga.Frozen(1));
  const std::vector<Eigen::MatrixXd> members0 = ga.Members(0);
  for (int g = 0; g < 5; ++g) {
    const auto child = ga.Ask();
    // The frozen joint's child is its fittest member, unchanged; the other one evolves.
    EXPECT_EQ(child[0].segment(0, 6), Eigen::VectorXd::Constant(6, 1.0));
    EXPECT_NE(child[0].segment(6, 6), Eigen::VectorXd::Constant(6, 2.0));
    ga.TellPerPopulation({0.6}, {{0.99, 0.55 + 0.1 * g}});
  }
  EXPECT_EQ(ga.Members(0), members0);  // even a fitter child does not get in
  EXPECT_EQ(ga.MemberFitnesses(0), (std::vector<double>{0.95, 0.3}));
  EXPECT_EQ(ga.Members(1).size(), 7u);
  EXPECT_TRUE(ga.Frozen(1));  // reached 0.9 at the fifth child
}

TEST(StudyGaPerJoint, BestIsTheBestCandidateByGlobalFitness) {
  StudyGa ga(Starts(2, 1, 2), Direction::kMaximise, 9, {});
  const auto start = ga.Ask();
  ga.TellPerPopulation({0.2, 0.7}, {{0.9, 0.1}, {0.1, 0.9}});
  EXPECT_EQ(ga.Best(), start[1]);
  EXPECT_DOUBLE_EQ(ga.BestFitness(), 0.7);
  EXPECT_EQ(ga.Evaluations(), 2);
  EXPECT_THROW(ga.TellPerPopulation({0.1}, {{0.1, 0.1}}), std::logic_error);
  ga.Ask();
  EXPECT_THROW(ga.TellPerPopulation({0.1}, {{0.1}}), std::invalid_argument);
}

TEST(StudyGaPerJoint, CrossoverNames) {
  for (Crossover c : {Crossover::kBlend, Crossover::kMean, Crossover::kColumn, Crossover::kRow,
                      Crossover::kAny}) {
    EXPECT_EQ(ParseCrossover(CrossoverName(c)), c);
  }
  EXPECT_THROW(ParseCrossover("uniform"), std::invalid_argument);
}

// --- saving and restoring state ----------------------------------------------------------------

/// Runs `rounds` ask/tell rounds on Rastrigin; returns every candidate asked.
std::vector<Eigen::VectorXd> Rounds(Optimizer& optimizer, const Problem& problem, int rounds) {
  std::vector<Eigen::VectorXd> asked;
  for (int r = 0; r < rounds; ++r) {
    const auto candidates = optimizer.Ask();
    std::vector<double> f;
    for (const auto& x : candidates) f.push_back(problem.fitness(x));
    optimizer.Tell(f);
    asked.insert(asked.end(), candidates.begin(), candidates.end());
  }
  return asked;
}

TEST(OptimizerState, RestoredOptimizerContinuesBitForBit) {
  // 1200 dimensions puts CMA-ES in its separable mode; 3 in its full one.
  for (int dims : {3, 1200}) {
    const Problem problem = ShiftedRastrigin(dims, 2.0, 0.7);
    for (const std::string kind : {"study-ga", "de", "cmaes"}) {
      auto original = MakeOptimizer({kind, 21, 0}, problem);
      Rounds(*original, problem, 7);
      const OptimizerState saved = original->SaveState();
      EXPECT_EQ(saved.kind, kind);
      auto restored = MakeOptimizer({kind, 999, 0}, problem);  // another seed: all from state
      restored->RestoreState(saved);
      const auto a = Rounds(*original, problem, 9);
      const auto b = Rounds(*restored, problem, 9);
      EXPECT_EQ(a, b) << kind << " " << dims;
      EXPECT_EQ(original->Best(), restored->Best()) << kind;
      EXPECT_EQ(original->BestFitness(), restored->BestFitness()) << kind;
      EXPECT_EQ(original->Evaluations(), restored->Evaluations()) << kind;
    }
  }
}

TEST(OptimizerState, RefusesForeignOrMisfittingStateAndMidRoundSaves) {
  const Problem problem = Rastrigin(2, 2.0);
  auto de = MakeOptimizer({"de", 1, 0}, problem);
  auto cmaes = MakeOptimizer({"cmaes", 1, 0}, problem);
  Rounds(*de, problem, 2);
  EXPECT_THROW(cmaes->RestoreState(de->SaveState()), std::invalid_argument);
  auto de3 = MakeOptimizer({"de", 1, 0}, Rastrigin(3, 2.0));
  EXPECT_THROW(de3->RestoreState(de->SaveState()), std::invalid_argument);
  OptimizerState broken = de->SaveState();
  broken.rng_engine = "not an engine";
  auto other = MakeOptimizer({"de", 5, 0}, problem);
  const auto before = Rounds(*MakeOptimizer({"de", 5, 0}, problem), problem, 1);
  EXPECT_THROW(other->RestoreState(broken), std::invalid_argument);
  EXPECT_EQ(Rounds(*other, problem, 1), before);  // unchanged by the failed restore
  de->Ask();
  EXPECT_THROW(de->SaveState(), std::logic_error);
}

TEST(OptimizerState, PerJointStudyGaRoundTrip) {
  StudyGaSettings s;
  s.max_size = 3;
  s.freeze_at = 0.8;
  StudyGa a(Starts(2, 3, 2), Direction::kMaximise, 13, s);
  StudyGa b(Starts(2, 3, 2), Direction::kMaximise, 77, s);
  const auto feed = [](StudyGa& ga, int round) {
    const auto c = ga.Ask();
    std::vector<std::vector<double>> per;
    std::vector<double> global;
    for (std::size_t k = 0; k < c.size(); ++k) {
      const double f0 = 1.0 / (1.0 + c[k].head(6).squaredNorm());
      const double f1 = 0.1 * round + 0.01 * static_cast<double>(k);
      per.push_back({f0, f1});
      global.push_back(f0 + f1);
    }
    ga.TellPerPopulation(global, per);
    return c;
  };
  for (int r = 0; r < 6; ++r) feed(a, r);
  b.RestoreState(a.SaveState());
  for (int r = 6; r < 12; ++r) EXPECT_EQ(feed(a, r), feed(b, r)) << r;
  EXPECT_EQ(a.Frozen(1), b.Frozen(1));
  EXPECT_EQ(a.Members(0), b.Members(0));
}

}  // namespace
}  // namespace hexapod
