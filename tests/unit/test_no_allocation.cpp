// The control period allocates nothing. This executable is linked with
// -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc, so every heap request from its
// own code, Eigen and CppUTest's operator new is counted; the window around the
// cycle must see none: the controller with the drive master alone, and the
// sim board — the firmware App's whole cycle on the simulated drives, with
// commands and faults, and the board's own launch and supervisor.
#include <cstdlib>

#include "firmware/default_image.hpp"
#include "firmware/drive_master.hpp"
#include "platform/workspace_controller.hpp"
#include "ports/sim/sim_board.hpp"

#include "tests/support/allocation_counter.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;

namespace {

class NullBus final : public hal::CanBus {
 public:
  hal::CanResult send(const hal::CanFrame&) override { return hal::CanResult::Ok; }
  hal::CanResult receive(hal::CanFrame*) override { return hal::CanResult::Empty; }
  hal::CanBusStatus status() const override { return {}; }
  hal::CanResult set_filters(const hal::CanFilter*, size_t) override { return hal::CanResult::Ok; }
  hal::CanResult recover() override { return hal::CanResult::Ok; }
};

void* volatile g_keep = nullptr;  // stops the optimiser from eliding the probe allocations

}  // namespace

TEST_GROUP(NoAllocation){};

TEST(NoAllocation, CountingHooksSeeAllocations) {
  const long before = test::allocations();
  g_keep = std::malloc(24);
  std::free(g_keep);
  Eigen::MatrixXd dynamic = Eigen::MatrixXd::Random(7, 7);  // Eigen's heap path is counted too
  g_keep = dynamic.data();
  const long after = test::allocations();
  CHECK_EQUAL(before + 2, after);
}

TEST(NoAllocation, ControlPeriodAndDriveTrafficAllocateNothing) {
  const AppImage image = default_image();
  const Geometry<float> g = geometry(image.config);
  MprSeed<float> seed;
  CHECK_TRUE(seed.load(image.mpr));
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

  const long before = test::allocations();
  ctl.follow(move, 0.0f);
  Vector6<float> lengths = inverse_kinematics(g, g.home).lengths;
  for (int k = 0; k < 2000; ++k) {
    const float t = 0.004f * float(k);
    const CycleResult<float> r =
        ctl.step(settings, lengths, Vector6<float>::Zero(), t);  // the controller's whole period
    lengths += r.leg_velocity * 0.004f;                          // an ideal plant
    for (int i = 0; i < kDrives; ++i) master.set_leg_velocity(i, r.leg_velocity(i));
    hal::CanFrame tpdo;
    tpdo.id = canopen::kTpdo1Base + 1;
    tpdo.dlc = 8;
    master.on_frame(tpdo, uint64_t(k) * 4000);
    master.poll(uint64_t(k) * 4000);
    master.send_commands_and_sync(uint64_t(k) * 4000);
  }
  settings.kind = ControllerKind::Pi;
  for (int k = 0; k < 200; ++k) ctl.step(settings, lengths, Vector6<float>::Zero(), 8.0f + 0.004f * float(k));
  CHECK_EQUAL(before, long(test::allocations()));
}

TEST(NoAllocation, TheSimBoardAndTheAppsWholeCycleAllocateNothing) {
  static sim::SimBoard board(default_image());  // ~30 KiB of fixed buffers: not on the test's stack
  sim::SupervisorNode& supervisor = board.supervisor();
  const Vector6<double>& home = board.geometry().home;
  auto run = [&](double seconds) {
    for (const uint64_t end = board.now() + uint64_t(seconds * 1e6); board.now() < end;) board.cycle();
  };
  SupervisorState reached[6];

  const long before = test::allocations();
  board.launch(home);
  run(1.0);  // bring-up and homing
  reached[0] = board.app().supervisor().state();
  supervisor.send(supervisor.mode_frame(protocol::ModeCommandCode::Arm));
  supervisor.send(protocol::MoveTargetPosition{0.03f, -0.02f, float(home(2)) + 0.02f, 1});
  supervisor.send(protocol::MoveTargetOrientation{0.05f, -0.04f, 0.06f, 1});
  supervisor.send(supervisor.execute_frame(1, 1.0f, protocol::MotionProfile::SCurve));
  run(0.2);
  reached[1] = board.app().supervisor().state();
  run(2.0);
  supervisor.send(supervisor.mode_frame(protocol::ModeCommandCode::SelectPi));
  for (uint8_t k = 0; k < 100; ++k) {  // a stream with PI
    Vector6<float> p;
    p << 0.03f - 0.0002f * k, -0.02f, float(home(2)) + 0.02f, 0.05f, -0.04f, 0.06f;
    supervisor.stream(p, k);
    run(0.004);
  }
  reached[2] = board.app().supervisor().state();
  const bool streamed = board.app().streaming();
  supervisor.send(protocol::EStop{protocol::EStopReason::OperatorButton, 0});
  run(0.1);
  reached[3] = board.app().supervisor().state();
  supervisor.send(supervisor.mode_frame(protocol::ModeCommandCode::ResetFault));
  run(1.0);
  reached[4] = board.app().supervisor().state();
  board.launch(home);  // a second App in the same place
  run(1.0);
  reached[5] = board.app().supervisor().state();
  const long during = long(test::allocations()) - before;

  CHECK_EQUAL(0L, during);
  CHECK_TRUE(reached[0] == SupervisorState::Idle);
  CHECK_TRUE(reached[1] == SupervisorState::Running);
  CHECK_TRUE(reached[2] == SupervisorState::Running && streamed);
  CHECK_TRUE(reached[3] == SupervisorState::EStop);
  CHECK_TRUE(reached[4] == SupervisorState::Homing || reached[4] == SupervisorState::Idle);
  CHECK_TRUE(reached[5] == SupervisorState::Idle);
}
