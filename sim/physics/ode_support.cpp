#include "sim/physics/ode_support.hpp"

#include <ode/ode.h>

namespace hexapod {

PrivateStepThreading::PrivateStepThreading(dxWorld* world)
    : impl_(dThreadingAllocateSelfThreadedImplementation()) {
  dWorldSetStepThreadingImplementation(world, dThreadingImplementationGetFunctions(impl_), impl_);
}

PrivateStepThreading::~PrivateStepThreading() { dThreadingFreeImplementation(impl_); }

}  // namespace hexapod
