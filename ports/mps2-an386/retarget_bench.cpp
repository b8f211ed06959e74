// Cortex-M4 instruction count of the re-target planner (platform/retarget_profile.hpp): a fixed,
// seeded set of 64 six-axis updates (sixdof::plan_retarget, float, the firmware's planning limits:
// [motion] limits of firmware/config/default.toml x 0.8 velocity, x 0.25 acceleration and jerk), each
// from a mid-move state of a rest-to-rest S-curve move between random workspace poses to a new random
// target. Each update is planned kRepeat times in a row and counted with SysTick, for resolution; the
// mean and max instructions per update are written by semihosting. Build and run:
//   cmake --preset mps2-an386 -B /work/build-retarget-mps2
//   cmake --build /work/build-retarget-mps2 -j2 --target sixdof-mps2-retarget-bench
//   timeout 120 qemu-system-arm -M mps2-an386 -nographic -semihosting-config enable=on,target=native
//     -icount shift=0 -kernel /work/build-retarget-mps2/ports/mps2-an386/sixdof-mps2-retarget-bench.elf
// With -icount shift=0 SysTick (25 MHz) counts one tick per 40 instructions (DESIGN §7).
#include <array>
#include <cstdint>

#include "platform/retarget_profile.hpp"
#include "platform/trajectory.hpp"
#include "ports/mps2-an386/semihosting.hpp"
#include "ports/mps2-an386/systick.hpp"

namespace {

using namespace sixdof;


struct Rng {
  uint32_t s;
  uint32_t next() {  // xorshift32
    s ^= s << 13;
    s ^= s >> 17;
    s ^= s << 5;
    return s;
  }
  float uniform(float lo, float hi) { return lo + (hi - lo) * float(next() >> 8) * (1.0f / 16777216.0f); }
};

constexpr int kUpdates = 64;
constexpr int kRepeat = 10;
constexpr uint32_t kPerTick = 40;
constexpr float kRange[kAxes] = {0.10f, 0.10f, 0.08f, 0.26f, 0.26f, 0.35f};
constexpr float kV[kAxes] = {0.30f, 0.30f, 0.25f, 0.60f, 0.60f, 0.70f};
constexpr float kA[kAxes] = {2.0f, 2.0f, 2.0f, 4.0f, 4.0f, 4.0f};
constexpr float kJ[kAxes] = {20.0f, 20.0f, 20.0f, 40.0f, 40.0f, 40.0f};

std::array<AxisLimits<float>, kAxes> g_limits;
std::array<AxisSample<float>, kAxes> g_state[kUpdates];
Vector6<float> g_target[kUpdates];
std::array<RetargetProfile<float>, kAxes> g_out;
Trajectory<float> g_traj;

void print_u(const char* label, uint32_t v) {
  char buf[16];
  int n = 15;
  buf[n] = '\0';
  buf[--n] = '\n';
  do {
    buf[--n] = char('0' + v % 10u);
    v /= 10u;
  } while (v != 0 && n > 0);
  mps2::write(label);
  mps2::write(buf + n);
}

}  // namespace

int main() {
  sixdof::mps2::start_ticks();
  for (int i = 0; i < kAxes; ++i)
    g_limits[unsigned(i)] = AxisLimits<float>{0.8f * kV[i], 0.25f * kA[i], 0.25f * kJ[i]};
  Rng r{0x12345u};
  auto pose = [&] {
    Vector6<float> p;
    for (int i = 0; i < kAxes; ++i) p(i) = r.uniform(-kRange[i], kRange[i]);
    return p;
  };
  for (int k = 0; k < kUpdates;) {
    if (g_traj.plan(pose(), pose(), g_limits, ProfileShape::SCurve) != PlanError::None) continue;
    const TrajectorySample<float> s = g_traj.at(r.uniform(0.0f, 1.0f) * g_traj.duration());
    for (int i = 0; i < kAxes; ++i)
      g_state[k][unsigned(i)] = AxisSample<float>{s.position(i), s.velocity(i), s.acceleration(i)};
    g_target[k] = pose();
    ++k;
  }
  uint64_t total = 0;
  uint32_t worst = 0;
  int failures = 0;
  int err = 0;
  for (int k = 0; k < kUpdates; ++k) {
    const uint32_t t0 = mps2::ticks();
    for (int rep = 0; rep < kRepeat; ++rep)
      if (plan_retarget(g_state[k], g_target[k], g_limits, g_out, &err) != PlanError::None) ++failures;
    const uint32_t per = (mps2::ticks() - t0) * kPerTick / kRepeat;
    total += per;
    if (per > worst) worst = per;
  }
  mps2::write("plan_retarget (float), Cortex-M4 instructions per six-axis update (SysTick x 40, 10 repeats):\n");
  print_u("updates ", kUpdates);
  print_u("mean ", static_cast<uint32_t>(total / kUpdates));
  print_u("max ", worst);
  print_u("failures ", static_cast<uint32_t>(failures));
  mps2::exit(failures == 0);
}
