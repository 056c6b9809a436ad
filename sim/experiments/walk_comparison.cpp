#include "sim/experiments/walk_comparison.hpp"

#include <algorithm>
#include <cmath>

namespace hexapod {
namespace {

double Mean(const double* x, std::size_t n) {
  double s = 0.0;
  for (std::size_t i = 0; i < n; ++i) s += x[i];
  return n ? s / static_cast<double>(n) : 0.0;
}

double Correlation(const double* a, const double* b, std::size_t n) {
  const double ma = Mean(a, n), mb = Mean(b, n);
  double sab = 0.0, saa = 0.0, sbb = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return saa > 0.0 && sbb > 0.0 ? sab / std::sqrt(saa * sbb) : 0.0;
}

struct Trace {
  std::vector<double> angle, torque, fz;
  std::vector<bool> contact;  // the joint's foot, as the sensors (and the metrics) see it
};

// Steps one run, keeping the traces of the joints of interest and the metrics.
GaitMetrics Run(Simulation& sim, double seconds, const std::vector<int>& joints,
                std::map<int, Trace>& traces) {
  const auto steps = static_cast<std::size_t>(std::llround(seconds / sim.scenario().physics.dt_s));
  for (int j : joints) {
    traces[j].angle.reserve(steps);
    traces[j].torque.reserve(steps);
    traces[j].fz.reserve(steps);
  }
  return RunWalk(sim, seconds, [&](const Simulation& s) {
    for (int j : joints) {
      Trace& t = traces[j];
      t.angle.push_back(RadToDeg(s.sensors().angle[j]));
      t.torque.push_back(s.sensors().applied_torque[j]);
      t.fz.push_back(s.sensors().foot_force[LegOf(j)].z());
      t.contact.push_back(s.sensors().foot_contact[LegOf(j)]);
    }
  });
}

// Step indices at which the foot touches down, by the gait metrics' rule.
std::vector<std::size_t> Touchdowns(const std::vector<bool>& contact, double dt_s) {
  std::vector<double> t(contact.size());
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = static_cast<double>(i + 1) * dt_s;
  return TouchdownIndices(contact, t, MetricsOptions{}.min_air_s);
}

// Mean over the cycles of the second half of the run, on kProfileBins phase bins.
std::vector<double> MeanProfile(const std::vector<double>& signal,
                                const std::vector<std::size_t>& touchdowns, int& cycles) {
  constexpr int kBins = ProfileComparison::kProfileBins;
  std::vector<double> profile(kBins, 0.0);
  cycles = 0;
  for (std::size_t k = 0; k + 1 < touchdowns.size(); ++k) {
    const std::size_t a = touchdowns[k], b = touchdowns[k + 1];
    if (a < signal.size() / 2 || b >= signal.size() || b - a < 2) continue;
    for (int bin = 0; bin < kBins; ++bin) {
      // Linear interpolation at phase (bin + ½)/kBins of the cycle.
      const double pos = static_cast<double>(a) + (bin + 0.5) / kBins * static_cast<double>(b - a);
      const auto i = static_cast<std::size_t>(pos);
      const double f = pos - static_cast<double>(i);
      profile[bin] += (1.0 - f) * signal[i] + f * signal[std::min(i + 1, signal.size() - 1)];
    }
    ++cycles;
  }
  if (cycles > 0) {
    for (double& v : profile) v /= cycles;
  }
  return profile;
}

ProfileComparison CompareProfiles(const std::vector<double>& base,
                                  const std::vector<std::size_t>& base_touchdowns,
                                  const std::vector<double>& swapped,
                                  const std::vector<std::size_t>& swapped_touchdowns) {
  ProfileComparison c;
  c.baseline_profile = MeanProfile(base, base_touchdowns, c.baseline_cycles);
  c.swapped_profile = MeanProfile(swapped, swapped_touchdowns, c.swapped_cycles);
  if (c.baseline_cycles == 0 || c.swapped_cycles == 0) return c;
  const std::size_t n = c.baseline_profile.size();
  c.correlation = Correlation(c.baseline_profile.data(), c.swapped_profile.data(), n);
  double ss = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    ss += std::pow(c.baseline_profile[i] - c.swapped_profile[i], 2);
  }
  c.rms_difference = std::sqrt(ss / static_cast<double>(n));
  return c;
}

}  // namespace

SeriesComparison CompareSeries(const std::vector<double>& a, const std::vector<double>& b,
                               double dt_s, double max_lag_s) {
  SeriesComparison c;
  const std::size_t n = std::min(a.size(), b.size());
  if (n < 2) return c;
  c.correlation = Correlation(a.data(), b.data(), n);
  double ss = 0.0;
  for (std::size_t i = 0; i < n; ++i) ss += (a[i] - b[i]) * (a[i] - b[i]);
  c.rms_difference = std::sqrt(ss / static_cast<double>(n));
  // Best lag: b[i + lag] against a[i], searched outwards from 0 so that a periodic signal's
  // equally good lags a whole cycle away never win over the nearest one.
  const auto max_lag = static_cast<long>(std::min(max_lag_s / dt_s, static_cast<double>(n) / 2.0));
  double best = Correlation(a.data(), b.data(), n);
  for (long step = 1; step <= max_lag; ++step) {
    for (long lag : {step, -step}) {
      const std::size_t shift = static_cast<std::size_t>(step);
      const double* pa = lag > 0 ? a.data() : a.data() + shift;
      const double* pb = lag > 0 ? b.data() + shift : b.data();
      const double r = Correlation(pa, pb, n - shift);
      if (r > best + 1e-12) {
        best = r;
        c.phase_lag_s = static_cast<double>(lag) * dt_s;
      }
    }
  }
  return c;
}

WalkComparison CompareWalks(const Scenario& scenario, double seconds,
                            const std::vector<std::pair<int, const JointController*>>& swaps) {
  std::vector<int> joints;
  for (const auto& [j, _] : swaps) {
    if (std::find(joints.begin(), joints.end(), j) == joints.end()) joints.push_back(j);
  }
  WalkComparison out;
  out.dt_s = scenario.physics.dt_s;
  std::map<int, Trace> base, swapped;
  {
    Simulation sim(scenario);
    out.baseline = Run(sim, seconds, joints, base);
  }
  {
    Simulation sim(scenario);
    for (const auto& [j, controller] : swaps) sim.controllers().RequestSwap(j, controller->Clone());
    out.swapped = Run(sim, seconds, joints, swapped);
    out.swapped_divergence = sim.divergence();
  }
  for (int j : joints) {
    JointComparison& c = out.joints[j];
    c.angle = CompareSeries(base[j].angle, swapped[j].angle, out.dt_s);
    c.torque = CompareSeries(base[j].torque, swapped[j].torque, out.dt_s);
    c.foot_fz = CompareSeries(base[j].fz, swapped[j].fz, out.dt_s);
    const Trace& b = base[j];
    const Trace& w = swapped[j];
    const auto b_down = Touchdowns(b.contact, out.dt_s);
    const auto w_down = Touchdowns(w.contact, out.dt_s);
    c.angle_profile = CompareProfiles(b.angle, b_down, w.angle, w_down);
    c.torque_profile = CompareProfiles(b.torque, b_down, w.torque, w_down);
    c.foot_fz_profile = CompareProfiles(b.fz, b_down, w.fz, w_down);
    c.baseline_angle_deg = std::move(base[j].angle);
    c.swapped_angle_deg = std::move(swapped[j].angle);
    c.baseline_torque_nm = std::move(base[j].torque);
    c.swapped_torque_nm = std::move(swapped[j].torque);
    c.baseline_fz_n = std::move(base[j].fz);
    c.swapped_fz_n = std::move(swapped[j].fz);
  }
  return out;
}

}  // namespace hexapod
