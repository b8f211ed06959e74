// Explicit instantiations of the kinematics for the three scalars and of the
// float control period, so that the cross build compiles (and sizes) every path
// the firmware can use.
#include "platform/fixed.hpp"
#include "platform/forward_kinematics.hpp"
#include "platform/mpr_seed.hpp"
#include "platform/workspace_controller.hpp"

namespace sixdof {

#define SIXDOF_INSTANTIATE_KINEMATICS(S)                                                             \
  template struct LegVectors<S>;                                                                     \
  template IkResult<S> inverse_kinematics(const Geometry<S>&, const non_deduced_t<Vector6<S>>&);     \
  template Matrix6<S> jacobian(const LegVectors<S>&);                                                \
  template JacobianResult<S> checked_jacobian(const Geometry<S>&, const non_deduced_t<Vector6<S>>&); \
  template FkResult<S> forward_kinematics(const Geometry<S>&, const non_deduced_t<Vector6<S>>&,      \
                                          const non_deduced_t<Vector6<S>>&, const FkOptions<S>&,     \
                                          NewtonStep<S>*, const NewtonStep<S>*);                      \
  template class MprSeed<S, 2>;                                                                      \
  template Geometry<S> symmetric_geometry(S, S, S, S, S, S, const non_deduced_t<Vector6<S>>&);

SIXDOF_INSTANTIATE_KINEMATICS(double)
SIXDOF_INSTANTIATE_KINEMATICS(float)
SIXDOF_INSTANTIATE_KINEMATICS(Q7_24)

#undef SIXDOF_INSTANTIATE_KINEMATICS

// The control period as the firmware runs it (float).
template class WorkspaceController<float>;
template class PiController<float>;

}  // namespace sixdof
