#pragma once
// Where a batch job's independent items run: "evaluate these N items, return their results in
// order". The items are plain numbers in and out, so that an implementation may run them in other
// processes (server/mpi runs them on MPI ranks); ThreadEvaluator runs them here on a thread pool.
// An item's result depends only on its index and input, never on where or when it ran, so every
// evaluator gives the same results.

#include <cstddef>
#include <functional>
#include <vector>

#include "sim/model/progress.hpp"

namespace hexapod {

/// One item's input or result: numbers only (they cross process boundaries bit for bit).
using ItemData = std::vector<double>;

/// Computes item `index` from its input (empty when the index says it all). Called concurrently
/// from several threads: it must only read shared state.
using ItemFn = std::function<ItemData(std::size_t index, const ItemData& input)>;

/// Evaluates batches of independent items. One batch at a time, from one thread.
class BatchEvaluator {
 public:
  virtual ~BatchEvaluator() = default;

  /// Sets results[i] = item(i, inputs[i]) for every i in [0, count) (`inputs` is empty, meaning
  /// empty inputs, or holds count entries). A remote evaluator runs the same function rebuilt in
  /// the other processes from the job it was made for; `item` is the local definition. Progress
  /// counts finished items. Returns false when stopped (cancelled, or the evaluator's own stop)
  /// before every item ran; `results` is then incomplete. Throws what an item throws (a remote
  /// item's error as std::runtime_error naming where it ran).
  virtual bool Evaluate(std::size_t count, const std::vector<ItemData>& inputs, const ItemFn& item,
                        std::vector<ItemData>& results, const ProgressFn& progress,
                        const CancelToken* cancel) = 0;
};

/// The threaded implementation: ParallelFor on `workers` threads (0: one per core).
class ThreadEvaluator final : public BatchEvaluator {
 public:
  explicit ThreadEvaluator(int workers) : workers_(workers) {}
  bool Evaluate(std::size_t count, const std::vector<ItemData>& inputs, const ItemFn& item,
                std::vector<ItemData>& results, const ProgressFn& progress,
                const CancelToken* cancel) override;

 private:
  int workers_;
};

}  // namespace hexapod
