#include "sim/experiments/evaluator.hpp"

#include <stdexcept>

#include "sim/experiments/parallel.hpp"

namespace hexapod {

bool ThreadEvaluator::Evaluate(std::size_t count, const std::vector<ItemData>& inputs,
                               const ItemFn& item, std::vector<ItemData>& results,
                               const ProgressFn& progress, const CancelToken* cancel) {
  if (!inputs.empty() && inputs.size() != count) {
    throw std::invalid_argument("Evaluate: inputs must be empty or one per item");
  }
  results.assign(count, {});
  const ItemData none;
  return ParallelFor(
      count, workers_,
      [&](std::size_t i) { results[i] = item(i, inputs.empty() ? none : inputs[i]); }, progress,
      cancel);
}

}  // namespace hexapod
