#include "sim/engine/recorder.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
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
  buffer_.reserve(kFlushBytes + kMaxRowBytes);
  const auto cols = RecorderColumns();
  for (std::size_t i = 0; i < cols.size(); ++i) {
    if (i) buffer_ += ',';
    buffer_ += cols[i];
  }
  buffer_ += '\n';
}

CsvRecorder::~CsvRecorder() { Flush(); }

namespace {

constexpr char kDigitPairs[] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";

// Appends v and a comma at p: fixed point with 6 decimals (µm, µdeg, µN·m), trailing zeros
// dropped. About ten times cheaper than shortest round-trip text, which keeps recording within
// the step budget; the same double always gives the same text.
char* AppendNumber(char* p, double v) {
  if (!std::isfinite(v) || std::abs(v) >= 1e12) {
    p = std::to_chars(p, p + 32, v).ptr;
    *p++ = ',';
    return p;
  }
  // Round half away from zero, as std::llround, without the libm call (|v| < 1e12 fits).
  const double x = v * 1e6;
  const long long scaled = static_cast<long long>(x < 0.0 ? x - 0.5 : x + 0.5);
  const unsigned long long mag = scaled < 0 ? -static_cast<unsigned long long>(scaled) : scaled;
  unsigned long long whole = mag / 1000000;
  unsigned frac = static_cast<unsigned>(mag % 1000000);
  // Digits come least significant first: build them backwards, two at a time.
  char digits[24];
  char* d = digits + sizeof digits;
  if (frac != 0) {
    int frac_len = 6;
    while (frac % 10 == 0) {  // drop trailing zeros
      frac /= 10;
      --frac_len;
    }
    for (; frac_len >= 2; frac_len -= 2, frac /= 100) {
      d -= 2;
      std::memcpy(d, kDigitPairs + 2 * (frac % 100), 2);
    }
    if (frac_len == 1) *--d = static_cast<char>('0' + frac);
    *--d = '.';
  }
  for (; whole >= 100; whole /= 100) {
    d -= 2;
    std::memcpy(d, kDigitPairs + 2 * (whole % 100), 2);
  }
  if (whole >= 10) {
    d -= 2;
    std::memcpy(d, kDigitPairs + 2 * whole, 2);
  } else {
    *--d = static_cast<char>('0' + whole);
  }
  if (scaled < 0) *--d = '-';
  const std::size_t n = static_cast<std::size_t>(digits + sizeof digits - d);
  std::memcpy(p, d, n);
  p += n;
  *p++ = ',';
  return p;
}

char* AppendText(char* p, std::string_view s) {
  std::memcpy(p, s.data(), s.size());
  p += s.size();
  *p++ = ',';
  return p;
}

}  // namespace

void CsvRecorder::Record(const Simulation& sim) {
  if (sim.steps() % every_ != 0) return;
  const SensorFrame& s = sim.sensors();
  const Attitude& a = s.body_attitude;
  // A row is at most ~130 fields of < 33 characters: format into the fixed row, then append.
  char* p = row_.data();
  p = AppendNumber(p, sim.time_s());
  for (int i = 0; i < 3; ++i) p = AppendNumber(p, s.body_position[i]);
  p = AppendNumber(p, RadToDeg(a.roll));
  p = AppendNumber(p, RadToDeg(a.pitch));
  p = AppendNumber(p, RadToDeg(a.yaw));
  for (int i = 0; i < 3; ++i) p = AppendNumber(p, s.center_of_mass[i]);
  for (int j = 0; j < kJointCount; ++j) {
    p = AppendNumber(p, RadToDeg(s.angle[j]));
    p = AppendNumber(p, RadToDeg(sim.targets()[j]));
    p = AppendNumber(p, s.applied_torque[j]);
  }
  for (int leg = 0; leg < kLegCount; ++leg) {
    for (int i = 0; i < 3; ++i) p = AppendNumber(p, s.foot_force[leg][i]);
    p = AppendText(p, s.foot_contact[leg] ? "1" : "0");
    p = AppendText(p, LegPhaseName(sim.phase(leg)));
  }
  p[-1] = '\n';
  buffer_.append(row_.data(), p);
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
