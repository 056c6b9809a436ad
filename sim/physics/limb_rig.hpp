#pragma once
// The single-limb rig of SPEC §8.1: Leg-5 as one straight bar hanging from a hinge at the rim,
// axis parallel to world Y, the body held fixed (the hinge is fixed to the world), no ground.

#include <Eigen/Core>
#include <memory>

namespace hexapod {

struct LimbRigSpec {
  double length_m = 0.45;  ///< coxa + femur + tibia laid out straight, about
  double radius_m = 0.02;
  double mass_kg = 0.6;  ///< one leg's mass
  /// Hinge point: Leg-5's rim point (φ = 180°), high enough that the bar never reaches z = 0.
  Eigen::Vector3d hinge{-0.5, 0.0, 1.0};
  double gravity_z = -9.81;
  double dt_s = 0.005;

  /// Throws std::invalid_argument naming the bad field.
  void Validate() const;
  /// Moment of inertia of the bar about the hinge (kg·m²), as ODE's capsule mass gives it.
  double InertiaAboutHinge() const;
};

/// One ODE world with the bar in it, stepped with dWorldStep. Angle 0 hangs straight down;
/// positive lifts the bar outward (its lower end moves toward −X and up). Owned by one thread.
class LimbRig {
 public:
  explicit LimbRig(const LimbRigSpec& spec);
  ~LimbRig();
  LimbRig(const LimbRig&) = delete;
  LimbRig& operator=(const LimbRig&) = delete;

  /// Applies `torque_nm` about the hinge for one time step.
  void Step(double torque_nm);
  double angle() const;  ///< rad
  double rate() const;   ///< rad/s
  /// The free end of the bar (world frame, m): it hangs lowest, at hinge − length·Z, at angle 0.
  Eigen::Vector3d FreeEnd() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hexapod
