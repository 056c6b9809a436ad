#pragma once
// One walk with gait metrics: the core shared by `hexapod simulate` and the simulate job.

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/engine/recorder.hpp"
#include "sim/engine/simulation.hpp"

namespace hexapod::jobs {

/// The run record of a walk: seconds, seed, preset, start, stand_s, walk, joints (as --joint
/// texts), terrain (as --terrain text), physics, gait.
nlohmann::json SimulateRecord(double seconds, const std::vector<std::string>& joints,
                              const Scenario& scenario);

struct SimulateOutcome {
  GaitMetrics metrics;
  /// The metrics document (`hexapod simulate --metrics`): the metrics, "run" (`record`),
  /// "completed" and "divergence" ({t_s, reason} or null).
  nlohmann::json document;
};

/// Walks `sim` for `seconds` (RunWalk), recording the first state and every step into `recorder`
/// when given (flushed at the end), calling `each_step` after every step. A divergence ends the
/// walk early and is reported in the document; `each_step` may throw to abandon the walk.
SimulateOutcome RunSimulation(Simulation& sim, double seconds, CsvRecorder* recorder,
                              const nlohmann::json& record,
                              const std::function<void(const Simulation&)>& each_step = {});

}  // namespace hexapod::jobs
