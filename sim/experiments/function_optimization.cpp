#include "sim/experiments/function_optimization.hpp"

#include <algorithm>
#include <atomic>
#include <stdexcept>
#include <string>

namespace hexapod {
namespace {

// Linear interpolation between order statistics (the common "type 7" quantile).
double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] + f * (v[i + 1] - v[i]) : v[i];
}

}  // namespace

void FunctionStudySpec::Validate() const {
  if (dims < 1 || dims > 1000) throw std::invalid_argument("dims must be in 1..1000");
  if (!(a > 0.0)) throw std::invalid_argument("A must be > 0");
  if (generations < 1 || generations > 10'000'000) {
    throw std::invalid_argument("generations must be in 1..10000000");
  }
  if (seeds.empty()) throw std::invalid_argument("seeds: at least one");
  if (!(success_below > 0.0)) throw std::invalid_argument("success threshold must be > 0");
  if (max_evaluations < 0) throw std::invalid_argument("max_evaluations must be >= 0");
}

FunctionStudy RunRastriginStudy(const FunctionStudySpec& spec, int workers,
                                const ProgressFn& progress, const CancelToken* cancel) {
  spec.Validate();
  const Problem problem = spec.rotation_seed == 0
                              ? Rastrigin(spec.dims, spec.a)
                              : RotatedRastrigin(spec.dims, spec.a, spec.rotation_seed);
  MakeOptimizer({spec.optimizer, 1, 0}, problem);  // unknown kinds fail before any work
  std::atomic<bool> cut{false};  // a run stopped by the cancel token before its end
  FunctionStudy study;
  study.runs.resize(spec.seeds.size());
  const bool complete = ParallelFor(
      spec.seeds.size(), workers,
      [&](std::size_t i) {
        FunctionRun& run = study.runs[i];
        run.seed = spec.seeds[i];
        const auto opt = MakeOptimizer({spec.optimizer, run.seed, 0}, problem);
        run.best_per_generation.reserve(static_cast<std::size_t>(spec.generations));
        for (int g = 0; g < spec.generations; ++g) {
          if (spec.max_evaluations > 0 && opt->Evaluations() >= spec.max_evaluations) break;
          if (cancel != nullptr && cancel->load()) {
            cut = true;  // a long run (CMA-ES: millions of evaluations) stops too
            return;
          }
          const auto candidates = opt->Ask();
          std::vector<double> f(candidates.size());
          for (std::size_t k = 0; k < candidates.size(); ++k) f[k] = problem.fitness(candidates[k]);
          opt->Tell(f);
          run.best_per_generation.push_back(opt->BestFitness());
          if (!run.evaluations_to_success && opt->BestFitness() < spec.success_below) {
            run.evaluations_to_success = opt->Evaluations();
          }
        }
        run.best = opt->BestFitness();
        run.best_x = opt->Best();
        run.evaluations = opt->Evaluations();
      },
      progress, cancel);
  if (!complete || cut) {
    study.cancelled = true;
    return study;
  }
  std::vector<double> best;
  for (const auto& r : study.runs) best.push_back(r.best);
  study.median = Quantile(best, 0.5);
  study.q1 = Quantile(best, 0.25);
  study.q3 = Quantile(best, 0.75);
  study.success_fraction =
      static_cast<double>(std::count_if(study.runs.begin(), study.runs.end(),
                                        [](const auto& r) { return r.evaluations_to_success; })) /
      static_cast<double>(study.runs.size());
  return study;
}

}  // namespace hexapod
