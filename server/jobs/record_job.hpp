#pragma once
// A walk recorded as LCNN training data: the core shared by `hexapod record` and its job.

#include <cstdint>
#include <functional>
#include <ostream>

#include "sim/engine/simulation.hpp"

namespace hexapod::jobs {

/// Steps `sim` until `seconds` of simulated time (or a divergence), writing one training row per
/// step to `out` (flushed at the end); `each_step` runs after every row. With `teacher_labels`
/// the rows carry the torques of the scenario preset's PIDs in the states the walk visits
/// (DAgger) instead of the applied ones. Returns the rows written.
std::int64_t RecordTrainingData(Simulation& sim, std::ostream& out, double seconds,
                                bool teacher_labels,
                                const std::function<void(const Simulation&)>& each_step = {});

}  // namespace hexapod::jobs
