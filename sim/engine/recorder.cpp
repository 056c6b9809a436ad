#include "sim/engine/recorder.hpp"

#include <charconv>
#include <stdexcept>

namespace hexapod {
namespace {
constexpr std::size_t kFlushBytes = 1 << 20;
}

std::vector<std::string> RecorderColumns() {
  std::vector<std::string> c = {"t_s",           "body_x_m",       "body_y_m",     "body_z_m",
                                "body_roll_deg", "body_pitch_deg", "body_yaw_deg", "com_x_m",
                                "com_y_m",       "com_z_m"};
  for (int j = 0; j < kJointCount; ++j) {
    const std::string p =
        "leg" + std::to_string(LegOf(j)) + "_" + std::string(JointKindName(KindOf(j)));
    c.push_back(p + "_angle_deg");
    c.push_back(p + "_target_deg");
    c.push_back(p + "_torque_nm");
  }
  for (int leg = 0; leg < kLegCount; ++leg) {
    const std::string p = "leg" + std::to_string(leg);
    for (const char* s : {"_fx_n", "_fy_n", "_fz_n", "_contact", "_phase"}) c.push_back(p + s);
  }
  return c;
}

CsvRecorder::CsvRecorder(std::ostream& out, int every) : out_(out), every_(every) {
  if (every < 1) throw std::invalid_argument("recorder: every must be >= 1");
  buffer_.reserve(kFlushBytes + 8192);
  const auto cols = RecorderColumns();
  for (std::size_t i = 0; i < cols.size(); ++i) {
    if (i) buffer_ += ',';
    buffer_ += cols[i];
  }
  buffer_ += '\n';
}

CsvRecorder::~CsvRecorder() { Flush(); }

void CsvRecorder::Number(double v) {
  char tmp[32];
  const auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
  buffer_.append(tmp, r.ptr);
  buffer_ += ',';
}

void CsvRecorder::Text(std::string_view s) {
  buffer_ += s;
  buffer_ += ',';
}

void CsvRecorder::Record(const Simulation& sim) {
  if (sim.steps() % every_ != 0) return;
  const SensorFrame& s = sim.sensors();
  const Attitude a = AttitudeOf(s.body_orientation);
  Number(sim.time_s());
  for (int i = 0; i < 3; ++i) Number(s.body_position[i]);
  Number(RadToDeg(a.roll));
  Number(RadToDeg(a.pitch));
  Number(RadToDeg(a.yaw));
  for (int i = 0; i < 3; ++i) Number(s.center_of_mass[i]);
  for (int j = 0; j < kJointCount; ++j) {
    Number(RadToDeg(s.angle[j]));
    Number(RadToDeg(sim.targets()[j]));
    Number(s.applied_torque[j]);
  }
  for (int leg = 0; leg < kLegCount; ++leg) {
    for (int i = 0; i < 3; ++i) Number(s.foot_force[leg][i]);
    Text(s.foot_contact[leg] ? "1" : "0");
    Text(LegPhaseName(sim.phase(leg)));
  }
  buffer_.back() = '\n';
  ++rows_;
  if (buffer_.size() >= kFlushBytes) {
    out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    buffer_.clear();
  }
}

void CsvRecorder::Flush() {
  out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
  buffer_.clear();
  out_.flush();
}

}  // namespace hexapod
