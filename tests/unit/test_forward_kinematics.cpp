// Forward kinematics: round trips over the workspace in double and float,
// non-planar joints, failure reasons, and the Q7.24 fixed-point path.
#include <cmath>

#include "platform/fixed.hpp"
#include "platform/forward_kinematics.hpp"
#include "tests/support/default_platform.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;

namespace {

struct RoundTrip {
  int converged = 0;
  double worst_position = 0, worst_angle = 0, mean_iterations = 0;
};

/// FK(IK(pose)) from the compiled-in MPR seed for `count` workspace poses, solved in S.
template <class S>
RoundTrip round_trip(const Geometry<double>& gd, int count, const FkOptions<S>& options) {
  const Geometry<S> g = gd.template cast<S>();
  MprSeed<S> seed;
  seed.load(test::mpr_table());
  Rng rng(11);
  RoundTrip rt;
  long iterations = 0;
  for (int n = 0; n < count; ++n) {
    const Vector6<double> pose = test::workspace_pose(rng, gd);
    const Vector6<S> lengths = convert<S>(inverse_kinematics(gd, pose).lengths);
    const FkResult<S> r = forward_kinematics(g, lengths, seed(lengths), options);
    rt.converged += r.converged;
    iterations += r.iterations;
    const Vector6<double> e = convert<double>(r.pose) - pose;
    rt.worst_position = std::max(rt.worst_position, e.head<3>().cwiseAbs().maxCoeff());
    rt.worst_angle = std::max(rt.worst_angle, e.tail<3>().cwiseAbs().maxCoeff());
  }
  rt.mean_iterations = double(iterations) / count;
  return rt;
}

}  // namespace

TEST_GROUP(ForwardKinematics){};

TEST(ForwardKinematics, DoubleRoundTripOverTenThousandWorkspacePoses) {
  FkOptions<double> tight;
  tight.tolerance = 1e-11;
  const RoundTrip rt = round_trip<double>(test::default_geometry(), 10000, tight);
  CHECK_EQUAL(10000, rt.converged);
  CHECK_TRUE(rt.worst_position < 1e-9);
  CHECK_TRUE(rt.worst_angle < 1e-9);
}

TEST(ForwardKinematics, FloatRoundTripOverTenThousandWorkspacePoses) {
  const RoundTrip rt = round_trip<float>(test::default_geometry(), 10000, FkOptions<float>());
  CHECK_EQUAL(10000, rt.converged);
  // 1 µm on the lengths; the Jacobian's conditioning turns that into at most tens of µm / µrad.
  CHECK_TRUE(rt.worst_position < 5e-5);
  CHECK_TRUE(rt.worst_angle < 2e-4);
}

TEST(ForwardKinematics, NonPlanarJointsAndAnyGuess) {
  // Joints moved off their planes by up to ±40 mm: FK must not rely on planarity.
  Geometry<double> g = test::default_geometry();
  Rng rng(3);
  for (int i = 0; i < 6; ++i) {
    g.base_joints[i] += Vector3<double>(rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01), rng.uniform(-0.04, 0.04));
    g.platform_joints[i] +=
        Vector3<double>(rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01), rng.uniform(-0.04, 0.04));
  }
  FkOptions<double> tight;
  tight.tolerance = 1e-11;
  for (int n = 0; n < 2000; ++n) {
    const Vector6<double> pose = test::workspace_pose(rng, g);
    const FkResult<double> r = forward_kinematics(g, inverse_kinematics(g, pose).lengths, g.home, tight);
    CHECK_TRUE(r.converged);
    CHECK_TRUE((r.pose - pose).cwiseAbs().maxCoeff() < 1e-9);
  }
}

TEST(ForwardKinematics, WarmStartTakesFewIterations) {
  const Geometry<double>& g = test::default_geometry();
  const Vector6<double> pose = g.home + (Vector6<double>() << 0.05, -0.03, 0.02, 0.1, -0.05, 0.12).finished();
  const Vector6<double> lengths = inverse_kinematics(g, pose).lengths;
  // Already there: no step at all.
  FkResult<double> r = forward_kinematics(g, lengths, pose);
  CHECK_EQUAL(0, r.iterations);
  CHECK_TRUE(r.reason == FkReason::Converged);
  DOUBLES_EQUAL(0.0, r.residual, 1e-12);
  // One control period away (about 1 mm, 2 mrad): Newton converges quadratically.
  const Vector6<double> near = pose + (Vector6<double>() << 1e-3, -1e-3, 1e-3, 2e-3, 2e-3, -2e-3).finished();
  r = forward_kinematics(g, lengths, near);
  CHECK_TRUE(r.converged);
  CHECK_TRUE(r.iterations <= 2);
  CHECK_TRUE(r.residual <= 1e-6);
}

TEST(ForwardKinematics, ReportsWhyItFailed) {
  const Geometry<double>& g = test::default_geometry();
  Vector6<double> lengths = inverse_kinematics(g, g.home).lengths;

  Vector6<double> bad = lengths;
  bad(2) = -0.5;
  FkResult<double> r = forward_kinematics(g, bad, g.home);
  CHECK_TRUE(r.reason == FkReason::InvalidInput);
  CHECK_FALSE(r.converged);
  bad(2) = NAN;
  CHECK_TRUE(forward_kinematics(g, bad, g.home).reason == FkReason::InvalidInput);

  // Lengths no pose can have: one leg 0.1 m, the others 1.5 m.
  Vector6<double> impossible = Vector6<double>::Constant(1.5);
  impossible(0) = 0.1;
  r = forward_kinematics(g, impossible, g.home);
  CHECK_FALSE(r.converged);
  CHECK_TRUE(r.reason == FkReason::Diverged || r.reason == FkReason::MaxIterations);
  CHECK_TRUE(r.residual > 1e-3);

  // Too few iterations allowed for a cold start from far away.
  FkOptions<double> one;
  one.max_iterations = 1;
  const Vector6<double> far = g.home + (Vector6<double>() << 0.08, 0.08, -0.06, 0.2, 0.2, 0.3).finished();
  r = forward_kinematics(g, inverse_kinematics(g, far).lengths, g.home, one);
  CHECK_TRUE(r.reason == FkReason::MaxIterations);
  CHECK_EQUAL(1, r.iterations);

  // A geometry whose legs are all vertical is singular at its home pose.
  Geometry<double> vertical = g;
  vertical.platform_joints = vertical.base_joints;
  r = forward_kinematics(vertical, Vector6<double>::Constant(0.6), Vector6<double>::Zero());
  CHECK_TRUE(r.reason == FkReason::Singular);
  STRCMP_EQUAL("singular", to_string(r.reason));
}

TEST_GROUP(FixedPointKinematics){};

TEST(FixedPointKinematics, InverseKinematicsWithinOneMicrometreOfDouble) {
  const Geometry<double>& g = test::default_geometry();
  const Geometry<Q7_24> gq = g.cast<Q7_24>();
  Rng rng(5);
  double worst = 0;
  clear_fixed_overflow();
  for (int n = 0; n < 10000; ++n) {
    const Vector6<double> pose = test::workspace_pose(rng);
    const IkResult<Q7_24> q = inverse_kinematics(gq, convert<Q7_24>(pose));
    const IkResult<double> d = inverse_kinematics(g, pose);
    worst = std::max(worst, (convert<double>(q.lengths) - d.lengths).cwiseAbs().maxCoeff());
    CHECK_EQUAL(d.reachable(), q.reachable());
  }
  CHECK_FALSE(fixed_overflow());
  CHECK_TRUE(worst < 1e-6);
}

TEST(FixedPointKinematics, JacobianWithinStatedBoundOfDouble) {
  // Stated bound: every entry within 2e-6 of double (entries are of order 0.1–1).
  const Geometry<double>& g = test::default_geometry();
  const Geometry<Q7_24> gq = g.cast<Q7_24>();
  Rng rng(6);
  double worst = 0;
  for (int n = 0; n < 2000; ++n) {
    const Vector6<double> pose = test::workspace_pose(rng);
    const Matrix6<double> jq = convert<double>(jacobian(LegVectors<Q7_24>(gq, convert<Q7_24>(pose))));
    worst = std::max(worst, (jq - jacobian(LegVectors<double>(g, pose))).cwiseAbs().maxCoeff());
  }
  CHECK_TRUE(worst < 2e-6);
}

TEST(FixedPointKinematics, ForwardKinematicsConverges) {
  const Geometry<double>& g = test::default_geometry();
  FkOptions<Q7_24> options;
  options.tolerance = Q7_24(2e-6);
  const RoundTrip rt = round_trip<Q7_24>(g, 500, options);
  CHECK_EQUAL(500, rt.converged);
  CHECK_TRUE(rt.worst_position < 1e-4);
}

TEST(ForwardKinematics, TheDampedStepConvergesFromSeedsWherePlainNewtonDiverges) {
  // Seeds drawn from the workspace box scaled 3× about home (attitudes to 0.8–1 rad): plain Newton–Raphson
  // leaves the plausible region from about half of them; halving the steps that do not reduce the residual
  // finds the pose from most (sixdof-kin bench: 55 % against 87 % right poses over 2000).
  const Geometry<double>& g = test::default_geometry();
  const Vector6<double>& half = test::workspace_half_range();
  Rng rng(21);
  FkOptions<double> plain;
  plain.max_backtracks = 0;
  const FkOptions<double> damped;
  int plain_right = 0, damped_right = 0, both = 0;
  const int count = 300;
  for (int n = 0; n < count; ++n) {
    const Vector6<double> pose = test::workspace_pose(rng, g);
    Vector6<double> seed;
    for (int k = 0; k < 6; ++k) seed(k) = g.home(k) + 3 * half(k) * rng.uniform(-1, 1);
    const Vector6<double> lengths = inverse_kinematics(g, pose).lengths;
    const FkResult<double> p = forward_kinematics(g, lengths, seed, plain);
    const FkResult<double> d = forward_kinematics(g, lengths, seed, damped);
    auto right = [&](const FkResult<double>& r) { return r.converged && (r.pose - pose).cwiseAbs().maxCoeff() < 1e-6; };
    plain_right += right(p);
    damped_right += right(d);
    both += right(p) && right(d);
    // Bounded work: max_iterations solves, each with at most max_backtracks halvings.
    CHECK_TRUE(d.iterations <= damped.max_iterations);
    CHECK_TRUE(d.backtracks <= damped.max_iterations * damped.max_backtracks);
    // Where no step needed damping, the damped solve is plain Newton's, step for step.
    if (d.backtracks == 0 && p.converged) {
      CHECK_EQUAL(p.iterations, d.iterations);
      CHECK_TRUE(p.pose == d.pose);
    }
  }
  CHECK_TRUE(plain_right < 0.7 * count);
  CHECK_TRUE(damped_right > 0.8 * count);
  CHECK_TRUE(both >= plain_right - count / 50);  // damping loses (almost) none that plain Newton finds
}

TEST(ForwardKinematics, OneRefiningStepLeavesNoOffsetInsideTheTolerance) {
  // A guess whose legs already match within the 1 µm tolerance is accepted as it is by default; with
  // min_iterations = 1 (the control cycle's) one Newton step takes it to the float's resolution.
  const Geometry<float> g = test::default_geometry().cast<float>();
  Rng rng(3);
  const Vector6<double> pose = test::workspace_pose(rng);
  const Vector6<float> lengths = convert<float>(inverse_kinematics(test::default_geometry(), pose).lengths);
  Vector6<float> guess = convert<float>(pose);
  guess(0) += 1.5e-6f;  // x off by 1.5 µm: the legs by less than 1 µm
  const FkResult<float> as_is = forward_kinematics(g, lengths, guess);
  CHECK_TRUE(as_is.converged);
  CHECK_EQUAL(0, as_is.iterations);
  FkOptions<float> refine;
  refine.min_iterations = 1;
  const FkResult<float> refined = forward_kinematics(g, lengths, guess, refine);
  CHECK_TRUE(refined.converged);
  CHECK_EQUAL(1, refined.iterations);
  CHECK_TRUE(std::fabs(double(as_is.pose(0)) - pose(0)) > 1e-6);
  CHECK_TRUE((convert<double>(refined.pose) - pose).head<3>().cwiseAbs().maxCoeff() < 3e-7);
}
