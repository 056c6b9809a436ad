#pragma once
// Settings of the physical world (SPEC §1, §3). Plain data: no ODE types leak out of sim/physics.

#include <cstdint>
#include <string_view>

namespace hexapod {

enum class Solver {
  kStep,   ///< dWorldStep: exact LCP, deterministic, shares stance load evenly
  kQuick,  ///< dWorldQuickStep: iterative, ~2× cheaper, uses ODE's process-global RNG
};
std::string_view SolverName(Solver solver);

/// Surface parameters of every robot–ground contact, documented in docs/architecture.md.
struct ContactParams {
  double mu = 1.0;          ///< Coulomb friction coefficient (dContactApprox1)
  double soft_erp = 0.2;    ///< contact error reduction; 0.2 with soft_cfm 1e-5 sinks < 0.5 mm
  double soft_cfm = 1e-5;   ///< contact constraint force mixing (softness)
  double bounce = 0.0;      ///< restitution 0..1; 0 turns bounce off
  double bounce_vel = 0.1;  ///< minimum incoming speed for a bounce (m/s)
  int max_contacts = 4;     ///< contact points per geom pair
};

struct PhysicsConfig {
  double dt_s = 0.005;  ///< fixed time step (200 Hz)
  Solver solver = Solver::kStep;
  int quick_iterations = 20;  ///< iterations of dWorldQuickStep
  double gravity_z = -9.81;
  double world_erp = 0.2;
  double world_cfm = 1e-10;
  ContactParams contact;
  double contact_threshold_n = 0.01;  ///< foot "in contact" when its vertical force exceeds this
  std::uint32_t seed = 1;             ///< seeds ODE's RNG (QuickStep constraint order)

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

}  // namespace hexapod
