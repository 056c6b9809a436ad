#pragma once
// Progress reporting and cancellation for long pure computations (sweeps, training, evolution).

#include <atomic>
#include <cstddef>
#include <functional>

namespace hexapod {

/// Called from the computation's calling thread, about every 100 ms and once at the end.
using ProgressFn = std::function<void(std::size_t done, std::size_t total)>;

/// A flag a caller may set from any thread; a computation stops at its next check once set.
using CancelToken = std::atomic<bool>;

}  // namespace hexapod
