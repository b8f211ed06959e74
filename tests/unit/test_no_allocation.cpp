// The control period allocates nothing. This executable is linked with
// -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc, so every heap request from its
// own code, Eigen and CppUTest's operator new is counted; the window around the
// cycle must see none: the controller with the drive master alone, and the
// firmware App's whole cycle on the simulated drives with commands and faults.
#include <atomic>
#include <cstdlib>

#include "firmware/app.hpp"
#include "firmware/default_image.hpp"
#include "firmware/drive_master.hpp"
#include "platform/workspace_controller.hpp"
#include "ports/sim/simulated_platform.hpp"
#include "tests/support/test_config.hpp"
#include "tools/common/mpr_fit.hpp"
#include "tools/rig/firmware_rig.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

extern "C" {
void* __real_malloc(size_t);
void* __real_calloc(size_t, size_t);
void* __real_realloc(void*, size_t);
void* __wrap_malloc(size_t n) {
  ++g_allocations;
  return __real_malloc(n);
}
void* __wrap_calloc(size_t n, size_t size) {
  ++g_allocations;
  return __real_calloc(n, size);
}
void* __wrap_realloc(void* p, size_t n) {
  ++g_allocations;
  return __real_realloc(p, n);
}
}

#include <CppUTest/TestHarness.h>

using namespace sixdof;

namespace {

class NullBus final : public hal::CanBus {
 public:
  hal::CanResult send(const hal::CanFrame&) override { return hal::CanResult::Ok; }
  hal::CanResult receive(hal::CanFrame*) override { return hal::CanResult::Empty; }
  hal::CanBusState state() const override { return hal::CanBusState::ErrorActive; }
  hal::CanErrorCounters error_counters() const override { return {}; }
  hal::CanResult set_filters(const hal::CanFilter*, size_t) override { return hal::CanResult::Ok; }
  hal::CanResult recover() override { return hal::CanResult::Ok; }
};

}  // namespace

TEST_GROUP(NoAllocation){};

namespace {
void* volatile g_keep = nullptr;  // stops the optimiser from eliding the probe allocations
}

TEST(NoAllocation, CountingHooksSeeAllocations) {
  const long before = g_allocations;
  g_keep = std::malloc(24);
  std::free(g_keep);
  Eigen::MatrixXd dynamic = Eigen::MatrixXd::Random(7, 7);  // Eigen's heap path is counted too
  g_keep = dynamic.data();
  const long after = g_allocations;
  CHECK_EQUAL(before + 2, after);
}

TEST(NoAllocation, ControlPeriodAndDriveTrafficAllocateNothing) {
  const PlatformConfig& c = test::default_config();
  const Geometry<float> g = c.geometry.cast<float>();
  const MprFit fit = fit_mpr(c, c.mpr);
  MprSeed<float> seed;
  seed.load(fit.table());
  ControllerSettings<float> settings;
  for (int i = 0; i < kAxes; ++i) {
    settings.limits[i] = {0.3f, 2.0f};
    settings.mpc[i].horizon = 10;
    settings.mpc[i].kx[0] = -30;
    settings.mpc[i].kx[1] = -10;
    settings.mpc[i].kr[20] = 30;
    settings.pi[i] = {8, 1};
  }
  std::array<AxisLimits<float>, kAxes> limits;
  for (auto& l : limits) l = {0.1f, 0.5f, 5.0f};
  Trajectory<float> move;
  Vector6<float> target = g.home;
  target(0) += 0.05f;
  target(5) += 0.1f;
  move.plan(g.home, target, limits, ProfileShape::SCurve);

  WorkspaceController<float> ctl;
  ctl.reset(g, &seed, g.home);
  NullBus bus;
  DriveMasterConfig mc;
  for (int i = 0; i < kDrives; ++i) mc.drives[i].node_id = uint8_t(i + 1);
  DriveMaster master(bus, mc);
  master.start(0);

  const long before = g_allocations;
  ctl.follow(move, 0.0f);
  Vector6<float> lengths = inverse_kinematics(g, g.home).lengths;
  for (int k = 0; k < 2000; ++k) {
    const float t = 0.004f * float(k);
    const CycleResult<float> r =
        ctl.step(settings, lengths, Vector6<float>::Zero(), t);  // the controller's whole period
    lengths += r.leg_velocity * 0.004f;                          // an ideal plant
    for (int i = 0; i < kDrives; ++i) master.set_leg_velocity(i, double(r.leg_velocity(i)));
    hal::CanFrame tpdo;
    tpdo.id = canopen::kTpdo1Base + 1;
    tpdo.dlc = 8;
    master.on_frame(tpdo, uint64_t(k) * 4000);
    master.poll(uint64_t(k) * 4000);
    master.send_commands_and_sync(uint64_t(k) * 4000);
  }
  settings.kind = ControllerKind::Pi;
  for (int k = 0; k < 200; ++k) ctl.step(settings, lengths, Vector6<float>::Zero(), 8.0f + 0.004f * float(k));
  CHECK_EQUAL(before, long(g_allocations));
}

TEST(NoAllocation, TheAppsWholeCycleAllocatesNothing) {
  const AppImage image = default_image();
  const Geometry<double> g = geometry(image.config);
  static sim::SimulatedPlatform platform(simulated_platform_params(image.config));
  sim::SimCanEndpoint* supervisor = platform.network().attach();
  CHECK_TRUE(platform.reset(g, g.home, 0) == sim::ResetStatus::Ok);
  static App app(platform.controller_bus(), image);
  hal::CanFrame f;
  auto command = [&](const auto& m) {
    protocol::encode(m, &f);
    supervisor->send(f);
  };
  uint64_t t = 0;
  uint8_t counter = 0;
  auto run = [&](double seconds) {
    for (const uint64_t end = t + uint64_t(seconds * 1e6); t < end;) {
      t += 4000;
      platform.step(t);
      app.poll(t);
      app.tick(t);
      if (t % 48000 == 0) command(protocol::SupervisorHeartbeat{counter++});
      while (supervisor->receive(&f) == hal::CanResult::Ok) {
      }
    }
  };
  SupervisorState reached[4];

  const long before = g_allocations;
  app.start(0);
  run(1.0);  // bring-up and homing
  reached[0] = app.supervisor().state();
  command(protocol::ModeCommand{protocol::ModeCommandCode::Arm, counter++});
  command(protocol::MoveTargetPosition{0.03f, -0.02f, float(g.home(2)) + 0.02f, 1});
  command(protocol::MoveTargetOrientation{0.05f, -0.04f, 0.06f, 1});
  command(protocol::MoveExecute{1, protocol::MotionProfile::SCurve, 1.0f, 1.0f, 1.0f});
  run(0.2);
  reached[1] = app.supervisor().state();
  run(2.0);
  command(protocol::ModeCommand{protocol::ModeCommandCode::SelectPi, counter++});
  for (uint8_t k = 0; k < 100; ++k) {  // a stream with PI
    command(protocol::StreamSetpointPosition{0.03f - 0.0002f * k, -0.02f, float(g.home(2)) + 0.02f, k});
    command(protocol::StreamSetpointOrientation{0.05f, -0.04f, 0.06f, k});
    run(0.004);
  }
  reached[2] = app.supervisor().state();
  const bool streamed = app.streaming();
  command(protocol::EStop{protocol::EStopReason::OperatorButton, 0});
  run(0.1);
  reached[3] = app.supervisor().state();
  command(protocol::ModeCommand{protocol::ModeCommandCode::ResetFault, counter++});
  run(1.0);
  const long during = long(g_allocations) - before;

  CHECK_EQUAL(0L, during);
  CHECK_TRUE(reached[0] == SupervisorState::Idle);
  CHECK_TRUE(reached[1] == SupervisorState::Running);
  CHECK_TRUE(reached[2] == SupervisorState::Running && streamed);
  CHECK_TRUE(reached[3] == SupervisorState::EStop);
  CHECK_TRUE(app.supervisor().state() == SupervisorState::Homing || app.supervisor().state() == SupervisorState::Idle);
}
