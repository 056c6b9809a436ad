#include "sim/physics/limb_rig.hpp"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/physics/hexapod_world.hpp"
#include "sim/physics/ode_support.hpp"

namespace hexapod {

void LimbRigSpec::Validate() const {
  const std::pair<const char*, double> positive[] = {
      {"length_m", length_m}, {"radius_m", radius_m}, {"mass_kg", mass_kg}, {"dt_s", dt_s}};
  for (const auto& [name, v] : positive) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw std::invalid_argument(std::string("limb rig: ") + name + " must be positive, got " +
                                  std::to_string(v));
    }
  }
  if (length_m <= 2.0 * radius_m) throw std::invalid_argument("limb rig: bar shorter than thick");
  if (!hinge.allFinite() || hinge.z() <= length_m) {
    throw std::invalid_argument("limb rig: the hinge must be higher than the bar is long");
  }
  if (!std::isfinite(gravity_z)) throw std::invalid_argument("limb rig: gravity must be finite");
}

double LimbRigSpec::InertiaAboutHinge() const {
  dMass m;
  dMassSetCapsuleTotal(&m, mass_kg, 3, radius_m, length_m - 2.0 * radius_m);
  // I about the bar's own centre (an axis across it) plus the parallel-axis term.
  return m.I[0] + mass_kg * 0.25 * length_m * length_m;
}

struct LimbRig::Impl {
  std::unique_ptr<PrivateStepThreading> threading;  // outlives the world (destroyed below)
  dWorldID world = nullptr;
  dBodyID bar = nullptr;
  dJointID hinge = nullptr;
  double dt_s = 0.005;
  double half_length = 0.0;
  ~Impl() {
    if (world) dWorldDestroy(world);
  }
};

LimbRig::LimbRig(const LimbRigSpec& spec) : impl_(std::make_unique<Impl>()) {
  spec.Validate();
  EnsureOdeForThisThread();
  Impl& r = *impl_;
  r.dt_s = spec.dt_s;
  r.half_length = 0.5 * spec.length_m;
  r.world = dWorldCreate();
  r.threading = std::make_unique<PrivateStepThreading>(r.world);
  dWorldSetGravity(r.world, 0, 0, spec.gravity_z);
  dWorldSetAutoDisableFlag(r.world, 0);
  r.bar = dBodyCreate(r.world);
  dMass m;
  dMassSetCapsuleTotal(&m, spec.mass_kg, 3, spec.radius_m, spec.length_m - 2.0 * spec.radius_m);
  dBodySetMass(r.bar, &m);
  // The capsule's local Z along the bar; hanging straight down from the hinge.
  dBodySetPosition(r.bar, spec.hinge.x(), spec.hinge.y(), spec.hinge.z() - r.half_length);
  r.hinge = dJointCreateHinge(r.world, nullptr);
  dJointAttach(r.hinge, r.bar, nullptr);  // body 0: fixed to the world, as a held body
  dJointSetHingeAnchor(r.hinge, spec.hinge.x(), spec.hinge.y(), spec.hinge.z());
  // +Y: a positive turn takes the lower end (−Z) toward −X, outward for Leg-5.
  dJointSetHingeAxis(r.hinge, 0, 1, 0);
}

LimbRig::~LimbRig() = default;

void LimbRig::Step(double torque_nm) {
  dJointAddHingeTorque(impl_->hinge, torque_nm);
  dWorldStep(impl_->world, impl_->dt_s);
}

double LimbRig::angle() const { return dJointGetHingeAngle(impl_->hinge); }
double LimbRig::rate() const { return dJointGetHingeAngleRate(impl_->hinge); }

Eigen::Vector3d LimbRig::FreeEnd() const {
  dVector3 p;
  dBodyGetRelPointPos(impl_->bar, 0, 0, -impl_->half_length, p);
  return {p[0], p[1], p[2]};
}

}  // namespace hexapod
