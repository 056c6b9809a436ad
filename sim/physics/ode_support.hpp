#pragma once
// ODE plumbing shared by the worlds in sim/physics. ODE types are only forward-declared here so
// that no header outside the .cpp files includes <ode/ode.h>.

struct dxWorld;
struct dxThreadingImplementation;

namespace hexapod {

/// Gives one ODE world its own single-threaded step implementation. ODE's default one is shared
/// by every world in the process and corrupts its job list when two threads step worlds at once
/// ("ODE INTERNAL ERROR 1 ... ReleaseAJob"). Destroy the world before this.
class PrivateStepThreading {
 public:
  explicit PrivateStepThreading(dxWorld* world);
  ~PrivateStepThreading();
  PrivateStepThreading(const PrivateStepThreading&) = delete;
  PrivateStepThreading& operator=(const PrivateStepThreading&) = delete;

 private:
  dxThreadingImplementation* impl_;
};

}  // namespace hexapod
