#pragma once
// Training data for the LCNN controllers (`hexapod record`): per step and joint, the controller's
// inputs and the torque its controller produced from them.

#include <ostream>
#include <string>
#include <vector>

#include "sim/engine/simulation.hpp"

namespace hexapod {

/// `t_s`, then for each joint `leg{i}_{j}_in0` … `in8` and `leg{i}_{j}_torque_nm`.
std::vector<std::string> TrainingDataColumns();

/// Steps a simulation and writes one row per step: the inputs every controller saw at the start
/// of the step (LcnnInputs) and the torque it applied during the step.
class TrainingDataRecorder {
 public:
  explicit TrainingDataRecorder(std::ostream& out);
  /// One Simulation::Step() plus its row; false (and no row) once the simulation diverged.
  bool StepAndRecord(Simulation& sim);
  void Flush();
  std::int64_t rows() const { return rows_; }

 private:
  std::ostream& out_;
  std::string buffer_;
  std::int64_t rows_ = 0;
};

}  // namespace hexapod
