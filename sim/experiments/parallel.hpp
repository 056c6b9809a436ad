#pragma once
// Deterministic parallel loops for batch jobs: item i's result depends only on i, never on which
// worker ran it or when, so any worker count gives the same output in the same order.

#include <cstddef>
#include <functional>

#include "sim/model/progress.hpp"

namespace hexapod {

/// Runs body(i) for i in [0, count) on `workers` threads (0: one per hardware thread), each
/// thread set up for ODE. Items are handed out in index order. The first exception thrown by a
/// body stops the loop and is rethrown here after every thread has joined. Returns false when
/// cancelled before all items ran.
bool ParallelFor(std::size_t count, int workers, const std::function<void(std::size_t)>& body,
                 const ProgressFn& progress = {}, const CancelToken* cancel = nullptr);

/// Worker count actually used for `requested` (0 → hardware threads, at least 1).
int ResolveWorkers(int requested);

}  // namespace hexapod
