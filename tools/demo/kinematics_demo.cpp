// `sixdof-demo kinematics`: plans a six-axis move on the default platform,
// follows it the way the firmware does (float, forward kinematics warm-started
// from the previous cycle), and prints what a commissioning engineer checks:
// reference pose, leg lengths, FK iterations and error, Jacobian condition, and
// the planned peaks against the limits.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>

#include "platform/forward_kinematics.hpp"
#include "platform/trajectory.hpp"
#include "tools/common/mpr_fit.hpp"
#include "tools/demo/demos.hpp"

namespace sixdof {
namespace {

constexpr double kDeg = 180.0 / M_PI;

std::array<AxisLimits<double>, kAxes> axis_limits(const MotionLimits& m) {
  std::array<AxisLimits<double>, kAxes> l{};
  for (size_t i = 0; i < kAxes; ++i) l[i] = {m.velocity[i], m.acceleration[i], m.jerk[i]};
  return l;
}

}  // namespace

void add_kinematics_demo(CLI::App& app, KinematicsDemoOptions& o) {
  CLI::App* k = app.add_subcommand("kinematics", "plan a move and follow it through the FK, as a table");
  k->add_option("--geometry", o.config_path, "platform TOML file")->check(CLI::ExistingFile);
  k->add_option("--shape", o.shape_name, "trajectory profile: scurve or trapezoid")
      ->check(CLI::IsMember({"scurve", "trapezoid"}));
  k->add_option("--move", o.offset, "target relative to home: x y z (m) roll pitch yaw (rad)")->expected(6);
  k->add_option("--period", o.period, "control period, s (the FK runs every period)")->check(CLI::Range(1e-4, 0.1));
}

int run_kinematics_demo(const KinematicsDemoOptions& o) {
  const std::string& config_path = o.config_path;
  const std::string& shape_name = o.shape_name;
  const double period = o.period, print_every = 0.05;
  const std::vector<double>& offset = o.offset;

  PlatformConfig config;
  try {
    config = load_platform_config(config_path);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "sixdof-demo: %s\n", e.what());
    return 2;
  }
  const Geometry<double>& g = config.geometry;
  const Geometry<float> gf = g.cast<float>();
  const ProfileShape shape = shape_name == "scurve" ? ProfileShape::SCurve : ProfileShape::Trapezoidal;
  const Vector6<double> target = g.home + Eigen::Map<const Vector6<double>>(offset.data());
  const IkResult<double> end = inverse_kinematics(g, target);
  if (!end.reachable()) {
    std::fprintf(stderr, "sixdof-demo: the target pose is not reachable\n");
    return 1;
  }

  Trajectory<double> traj;
  const PlanError err = traj.plan(g.home, target, axis_limits(config.motion), shape);
  if (err != PlanError::None) {
    std::fprintf(stderr, "sixdof-demo: planning failed: %s\n", to_string(err));
    return 1;
  }
  const MprFit fit = fit_mpr(config, config.mpr);
  MprSeed<float> seed;
  seed.load(fit.table());

  std::printf("sixdof demo: %s\n", config.source.c_str());
  std::printf(
      "move from home to x %+.0f y %+.0f z %+.0f mm, roll %+.1f pitch %+.1f yaw %+.1f deg; %s profile, "
      "%.3f s, all axes synchronised\n",
      offset[0] * 1e3, offset[1] * 1e3, offset[2] * 1e3, offset[3] * kDeg, offset[4] * kDeg, offset[5] * kDeg,
      shape_name.c_str(), traj.duration());
  std::printf(
      "forward kinematics in float every %.0f ms, warm-started from the previous cycle "
      "(cold start: MPR seed, degree %d, rms error %.2f mm)\n\n",
      period * 1e3, fit.degree, fit.error.rms_position * 1e3);
  std::printf("%6s | %7s %7s %7s %6s %6s %6s | %6s %6s %6s %6s %6s %6s | %4s %7s | %5s\n", "t [s]", "x [mm]", "y [mm]",
              "z [mm]", "roll", "pitch", "yaw", "l1", "l2", "l3", "l4", "l5", "l6", "FK", "err", "cond");
  std::printf("%6s | %7s %7s %7s %6s %6s %6s | %41s | %4s %7s |\n", "", "", "", "", "[deg]", "[deg]", "[deg]",
              "leg lengths [mm]", "iter", "[um]");

  const int steps = int(std::ceil(traj.duration() / period));
  const int stride = std::max(1, int(std::lround(print_every / period)));
  Vector6<float> estimate = seed(inverse_kinematics(gf, g.home.cast<float>()).lengths);
  long total_iterations = 0;
  int worst_iterations = 0, failures = 0;
  double worst_error = 0, worst_condition = 0;
  Vector6<double> peak_velocity = Vector6<double>::Zero();
  for (int k = 0; k <= steps; ++k) {
    const double t = std::min(k * period, traj.duration());
    const TrajectorySample<double> ref = traj.at(t);
    const IkResult<double> ik = inverse_kinematics(g, ref.position);
    // What the firmware sees: float leg lengths from the drives, FK warm-started.
    const Vector6<float> measured = ik.lengths.cast<float>();
    const FkResult<float> fk = forward_kinematics(gf, measured, estimate);
    if (fk.converged) {
      estimate = fk.pose;
    } else {
      ++failures;
      estimate = seed(measured);
    }
    const double error = (fk.pose.cast<double>() - ref.position).head<3>().cwiseAbs().maxCoeff();
    const double c = checked_jacobian(g, ref.position).condition;
    const double condition = c > 0 ? c : HUGE_VAL;  // 0 means singular: infinitely ill-conditioned
    total_iterations += fk.iterations;
    worst_iterations = std::max(worst_iterations, fk.iterations);
    worst_error = std::max(worst_error, error);
    worst_condition = std::max(worst_condition, condition);
    peak_velocity = peak_velocity.cwiseMax(ref.velocity.cwiseAbs());
    if (k % stride == 0 || k == steps) {
      const Vector6<double>& p = ref.position;
      std::printf(
          "%6.3f | %7.2f %7.2f %7.2f %6.2f %6.2f %6.2f | %6.1f %6.1f %6.1f %6.1f %6.1f %6.1f | %4d %7.2f | %5.1f%s\n",
          t, p(0) * 1e3, p(1) * 1e3, p(2) * 1e3, p(3) * kDeg, p(4) * kDeg, p(5) * kDeg, ik.lengths(0) * 1e3,
          ik.lengths(1) * 1e3, ik.lengths(2) * 1e3, ik.lengths(3) * 1e3, ik.lengths(4) * 1e3, ik.lengths(5) * 1e3,
          fk.iterations, error * 1e6, condition, ik.reachable() ? "" : "  UNREACHABLE");
    }
  }

  std::printf("\nplanned peaks against the limits (%s profile; mm or deg, per s and per s^2)\n", shape_name.c_str());
  std::printf("%-6s %-5s %9s %9s %9s %9s %9s\n", "axis", "unit", "distance", "peak vel", "limit", "peak acc", "limit");
  const char* names[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
  for (int i = 0; i < 6; ++i) {
    const AxisProfile<double>& a = traj.axis(i);
    const double unit = i < 3 ? 1e3 : kDeg;
    std::printf("%-6s %-5s %9.2f %9.2f %9.2f %9.1f %9.1f\n", names[i], i < 3 ? "mm" : "deg", a.distance() * unit,
                a.peak_velocity() * unit, config.motion.velocity[size_t(i)] * unit, a.peak_acceleration() * unit,
                config.motion.acceleration[size_t(i)] * unit);
  }
  std::printf(
      "\n%d cycles: FK %.2f iterations on average, at most %d, %d failures; worst position error %.2f um; "
      "worst Jacobian condition %.1f (limit %.0f)\n",
      steps + 1, double(total_iterations) / (steps + 1), worst_iterations, failures, worst_error * 1e6, worst_condition,
      g.max_condition);
  return failures == 0 ? 0 : 1;
}

}  // namespace sixdof
