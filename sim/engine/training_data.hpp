#pragma once
// Training data for the LCNN controllers (`hexapod record`): per step and joint, the controller's
// inputs and the torque its controller produced from them.

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "sim/engine/simulation.hpp"

namespace hexapod {

/// `t_s`, then for each joint `leg{i}_{j}_in0` … `in8` and `leg{i}_{j}_torque_nm`.
std::vector<std::string> TrainingDataColumns();

/// Steps a simulation and writes one row per step: the inputs every controller saw at the start
/// of the step (LcnnInputs) and the torque it applied during the step — or, with a teacher, the
/// torque the teacher's controller would have applied in that state (DAgger-style data: the
/// states a learnt controller visits, labelled by the PID it imitates).
class TrainingDataRecorder {
 public:
  explicit TrainingDataRecorder(std::ostream& out);
  /// Label every joint with `teacher`'s torque instead of the applied one. The teacher's
  /// controllers see the same inputs and targets as the simulation's, every step.
  TrainingDataRecorder(std::ostream& out, ControllerSet teacher);
  /// One Simulation::Step() plus its row; false (and no row) once the simulation diverged.
  bool StepAndRecord(Simulation& sim);
  void Flush();
  std::int64_t rows() const { return rows_; }

 private:
  std::ostream& out_;
  std::optional<ControllerSet> teacher_;
  std::string buffer_;
  std::int64_t rows_ = 0;
};

}  // namespace hexapod
