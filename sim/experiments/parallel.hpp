#pragma once
// Deterministic parallel loops for batch jobs: item i's result depends only on i, never on which
// worker ran it or when, so any worker count gives the same output in the same order.

#include <atomic>
#include <cstddef>
#include <functional>

namespace hexapod {

/// Called from the calling thread only, about every 100 ms and once at the end: items done, total.
using ProgressFn = std::function<void(std::size_t done, std::size_t total)>;

/// A flag a caller may set from any thread; loops stop taking new items once it is set.
using CancelToken = std::atomic<bool>;

/// Runs body(i) for i in [0, count) on `workers` threads (0: one per hardware thread), each
/// thread set up for ODE. Items are handed out in index order. The first exception thrown by a
/// body stops the loop and is rethrown here after every thread has joined. Returns false when
/// cancelled before all items ran.
bool ParallelFor(std::size_t count, int workers, const std::function<void(std::size_t)>& body,
                 const ProgressFn& progress = {}, const CancelToken* cancel = nullptr);

/// Worker count actually used for `requested` (0 → hardware threads, at least 1).
int ResolveWorkers(int requested);

}  // namespace hexapod
