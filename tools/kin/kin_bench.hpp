// `sixdof-kin bench`: FK iterations and times for the three starts, in double
// and float, and IK/Jacobian times, printed as one table from one run; then FK
// from poor seeds, plain Newton–Raphson beside the damped default.
#pragma once

#include <iosfwd>

#include "tools/common/platform_config.hpp"

namespace sixdof {

void run_kin_bench(const PlatformConfig& config, int repeats, std::ostream& out);
/// The poor-seed table alone (run_kin_bench ends with it).
void run_poor_seed_bench(const PlatformConfig& config, std::ostream& out);

}  // namespace sixdof
