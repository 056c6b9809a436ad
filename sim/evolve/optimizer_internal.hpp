#pragma once
// Internals shared by the optimisers (not part of the public API): a portable random source,
// fitness-to-score conversion and the per-kind factories used by MakeOptimizer.

#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/evolve/optimizer.hpp"

namespace hexapod::evolve_internal {

/// Random numbers from std::mt19937_64 with our own transforms: std:: distributions are
/// implementation-defined, and every run must be reproducible bit for bit from its seed.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

  /// Integer uniform in [lo, hi] (inclusive); the bias of the scaling is < 2^-40 here.
  int UniformInt(int lo, int hi) {
    const double span = static_cast<double>(hi - lo + 1);
    return lo + static_cast<int>(Uniform() * span);
  }

  /// Standard normal by Box–Muller; the second value of each pair is kept for the next call.
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - Uniform();  // (0, 1]: log stays finite
    const double u2 = Uniform();
    const double radius = std::sqrt(-2.0 * std::log(u1));
    const double angle = 2.0 * 3.14159265358979323846 * u2;
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }

  /// A vector uniform in the box [lower, upper].
  Eigen::VectorXd UniformInBox(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) {
    Eigen::VectorXd x(lower.size());
    for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = Uniform(lower[i], upper[i]);
    return x;
  }

  /// Everything that decides the next numbers: the engine and Box–Muller's kept value.
  void Save(OptimizerState& state) const {
    std::ostringstream text;
    text << engine_;
    state.rng_engine = text.str();
    state.values["rng.spare"] = {has_spare_ ? 1.0 : 0.0, spare_};
  }
  /// Throws std::invalid_argument when the saved engine text does not parse.
  void Restore(const OptimizerState& state) {
    std::istringstream text(state.rng_engine);
    std::mt19937_64 engine;
    text >> engine;
    const auto spare = state.values.find("rng.spare");
    if (!text || spare == state.values.end() || spare->second.size() != 2) {
      throw std::invalid_argument("optimizer state: bad random engine state");
    }
    engine_ = engine;
    has_spare_ = spare->second[0] != 0.0;
    spare_ = spare->second[1];
  }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

/// Higher is better whatever the direction; NaN ranks below everything.
inline double Score(Direction direction, double fitness) {
  if (std::isnan(fitness)) return -std::numeric_limits<double>::infinity();
  return direction == Direction::kMaximise ? fitness : -fitness;
}

/// The worst possible fitness for a direction (BestFitness() before any Tell()).
inline double WorstFitness(Direction direction) {
  return direction == Direction::kMaximise ? -std::numeric_limits<double>::infinity()
                                           : std::numeric_limits<double>::infinity();
}

/// Writes named values into an OptimizerState (see there for the layout).
class StateWriter {
 public:
  explicit StateWriter(OptimizerState& state) : state_(state) {}
  void Put(const std::string& name, double v) { state_.values[name] = {v}; }
  void Put(const std::string& name, const Eigen::MatrixXd& m) {
    state_.values[name].assign(m.data(), m.data() + m.size());
    state_.values[name + ".shape"] = {static_cast<double>(m.rows()), static_cast<double>(m.cols())};
  }
  void Put(const std::string& name, const Eigen::VectorXd& v) { Put(name, Eigen::MatrixXd(v)); }
  void Put(const std::string& name, const std::vector<double>& v) { state_.values[name] = v; }
  void Put(const std::string& name, const std::deque<double>& v) {
    state_.values[name].assign(v.begin(), v.end());
  }
  /// Equal-sized vectors side by side as the columns of one matrix.
  void Put(const std::string& name, const std::vector<Eigen::VectorXd>& list, Eigen::Index size) {
    Eigen::MatrixXd m(size, static_cast<Eigen::Index>(list.size()));
    for (std::size_t i = 0; i < list.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = list[i];
    Put(name, m);
  }

 private:
  OptimizerState& state_;
};

/// Reads what StateWriter wrote; every miss or size mismatch throws std::invalid_argument.
class StateReader {
 public:
  explicit StateReader(const OptimizerState& state) : state_(state) {}
  const std::vector<double>& Raw(const std::string& name) const {
    const auto it = state_.values.find(name);
    if (it == state_.values.end()) Fail("missing '" + name + "'");
    return it->second;
  }
  double Scalar(const std::string& name) const {
    const auto& v = Raw(name);
    if (v.size() != 1) Fail("'" + name + "' must be one number");
    return v[0];
  }
  std::int64_t Integer(const std::string& name) const {
    const double v = Scalar(name);
    if (!(v == std::floor(v)) || std::abs(v) > 9.0e15) Fail("'" + name + "' must be an integer");
    return static_cast<std::int64_t>(v);
  }
  /// A matrix; rows/cols < 0 accept any size.
  Eigen::MatrixXd Matrix(const std::string& name, Eigen::Index rows, Eigen::Index cols) const {
    const auto& shape = Raw(name + ".shape");
    const auto& v = Raw(name);
    if (shape.size() != 2 || shape[0] < 0 || shape[1] < 0 ||
        static_cast<double>(v.size()) != shape[0] * shape[1] ||
        (rows >= 0 && shape[0] != static_cast<double>(rows)) ||
        (cols >= 0 && shape[1] != static_cast<double>(cols))) {
      Fail("'" + name + "' has the wrong shape");
    }
    Eigen::MatrixXd m(static_cast<Eigen::Index>(shape[0]), static_cast<Eigen::Index>(shape[1]));
    std::copy(v.begin(), v.end(), m.data());
    return m;
  }
  Eigen::VectorXd Vector(const std::string& name, Eigen::Index size) const {
    return Matrix(name, size, 1).col(0);
  }
  std::vector<Eigen::VectorXd> List(const std::string& name, Eigen::Index size) const {
    const Eigen::MatrixXd m = Matrix(name, size, -1);
    std::vector<Eigen::VectorXd> list;
    for (Eigen::Index c = 0; c < m.cols(); ++c) list.push_back(m.col(c));
    return list;
  }
  [[noreturn]] static void Fail(const std::string& what) {
    throw std::invalid_argument("optimizer state: " + what);
  }

 private:
  const OptimizerState& state_;
};

/// Throws std::invalid_argument unless `state` was saved by an optimiser named `kind`.
inline void ExpectKind(const OptimizerState& state, const std::string& kind) {
  if (state.kind != kind) {
    throw std::invalid_argument("optimizer state: saved by '" + state.kind + "', not '" + kind +
                                "'");
  }
}

std::unique_ptr<Optimizer> MakeStudyGa(const OptimizerConfig& config, const Problem& problem);
std::unique_ptr<Optimizer> MakeDifferentialEvolution(const OptimizerConfig& config,
                                                     const Problem& problem);
std::unique_ptr<Optimizer> MakeCmaEs(const OptimizerConfig& config, const Problem& problem);

}  // namespace hexapod::evolve_internal
