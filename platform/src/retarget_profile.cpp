// Explicit instantiations of the state-to-rest re-targeting planner for the host (double) and the
// firmware (float) scalars.
#include "platform/retarget_profile.hpp"

namespace sixdof {

template class RetargetProfile<float>;
template class RetargetProfile<double>;
template PlanError plan_retarget<float>(const std::array<AxisSample<float>, kAxes>&, const Vector6<float>&,
                                        const std::array<AxisLimits<float>, kAxes>&,
                                        std::array<RetargetProfile<float>, kAxes>&, int*);
template PlanError plan_retarget<double>(const std::array<AxisSample<double>, kAxes>&, const Vector6<double>&,
                                         const std::array<AxisLimits<double>, kAxes>&,
                                         std::array<RetargetProfile<double>, kAxes>&, int*);

}  // namespace sixdof
