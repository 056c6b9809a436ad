#include "sim/engine/training_data.hpp"

#include <charconv>

#include "sim/control/lcnn_controller.hpp"

namespace hexapod {
namespace {
constexpr std::size_t kFlushBytes = 1 << 20;

void AppendNumber(std::string& out, double v) {
  char buf[32];
  out.append(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
  out += ',';
}
}  // namespace

std::vector<std::string> TrainingDataColumns() {
  std::vector<std::string> c = {"t_s"};
  for (int j = 0; j < kJointCount; ++j) {
    const std::string p =
        "leg" + std::to_string(LegOf(j)) + "_" + std::string(JointKindName(KindOf(j)));
    for (int i = 0; i < kLcnnMaxInputs; ++i) c.push_back(p + "_in" + std::to_string(i));
    c.push_back(p + "_torque_nm");
  }
  return c;
}

TrainingDataRecorder::TrainingDataRecorder(std::ostream& out) : out_(out) {
  for (const auto& c : TrainingDataColumns()) buffer_ += c + ',';
  buffer_.back() = '\n';
}

TrainingDataRecorder::TrainingDataRecorder(std::ostream& out, ControllerSet teacher)
    : TrainingDataRecorder(out) {
  teacher_ = std::move(teacher);
}

bool TrainingDataRecorder::StepAndRecord(Simulation& sim) {
  // The controllers of the coming step see these sensors (Simulation::Step reads no new ones
  // before controlling).
  const double t = sim.time_s();
  std::array<JointInput, kLegCount> legs;
  std::array<std::array<double, kLcnnMaxInputs>, kLegCount> inputs;
  for (int leg = 0; leg < kLegCount; ++leg) {
    legs[leg] = LegInput(sim.sensors(), leg, sim.scenario().physics.dt_s);
    inputs[leg] = LcnnInputs(legs[leg]);
  }
  if (!sim.Step()) return false;
  std::array<double, kJointCount> torque = sim.sensors().applied_torque;
  if (teacher_) {
    // The targets of the step just taken are the ones its controllers pursued.
    for (int j = 0; j < kJointCount; ++j) {
      JointInput in = legs[LegOf(j)];
      in.kind = KindOf(j);
      in.target = sim.targets()[j];
      torque[j] = teacher_->at(j).Update(in);
    }
  }
  // Exact shortest text: the network is trained on exactly what the controllers saw.
  AppendNumber(buffer_, t);
  for (int j = 0; j < kJointCount; ++j) {
    for (double v : inputs[LegOf(j)]) AppendNumber(buffer_, v);
    AppendNumber(buffer_, torque[j]);
  }
  buffer_.back() = '\n';
  ++rows_;
  if (buffer_.size() > kFlushBytes) Flush();
  return true;
}

void TrainingDataRecorder::Flush() {
  out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
  buffer_.clear();
  out_.flush();
}

}  // namespace hexapod
