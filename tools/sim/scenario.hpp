// A simulation scenario (TOML): which platform and plant, the controller and its
// gains, and the moves to make. tools/scenarios/paper.toml documents every key.
#pragma once

#include <string>
#include <vector>

#include "platform/gain_table.hpp"
#include "platform/workspace_controller.hpp"
#include "ports/sim/plant.hpp"
#include "tools/common/mpr_fit.hpp"
#include "tools/common/platform_config.hpp"

namespace sixdof {

/// A circle streamed set-point by set-point, as sixdof-ctl stream sends one: every control period the
/// controller holds the next point (no plan, no reference velocity: what the firmware's stream does).
/// In the x–y plane, starting and ending (after whole turns) at the pose the move starts from, the
/// centre `radius` back along x.
struct StreamedCircle {
  double radius = 0;     ///< m; 0: not a circle
  double frequency = 0;  ///< Hz
  int turns = 0;
  double duration() const { return double(turns) / frequency; }
  /// The set-point `t` s after the start.
  Vector6<double> at(const Vector6<double>& start, double t) const;
};

struct Move {
  std::string name;        ///< for reports; default "move N"
  Vector6<double> target;  ///< absolute pose, m and rad
  double hold = 0;         ///< s after the move ends before the next starts
  ProfileShape profile = ProfileShape::Trapezoidal;  ///< default: the scenario's
  StreamedCircle circle;   ///< radius > 0: a streamed circle instead of a planned move (target = its start)
};

struct Scenario {
  std::string source;
  PlatformConfig platform;
  MotionLimits planning;  ///< trajectory limits of this scenario (default: the platform's [motion])
  MprFit mpr;             ///< the FK seed, fitted from the platform file when the scenario is loaded
  sim::PlantParams plant;
  double ts = 0.1;
  ControllerKind controller = ControllerKind::Mpc;
  VelocityLaw law = VelocityLaw::Paper;
  ProfileShape profile = ProfileShape::Trapezoidal;
  std::string gains_path;  ///< binary gain table; empty: none given
  PiGains<double> pi[kAxes] = {};
  double settle = 1.0;  ///< s simulated after the last move
  std::vector<Move> moves;
  /// Calibration error (not in TOML; the robustness study sets it): added to every measured leg length,
  /// so the controller's kinematics see legs this much longer than they are, m.
  Vector6<double> leg_offset = Vector6<double>::Zero();
};

/// The longest settle and hold a scenario may ask for, s.
constexpr double kMaxSettleOrHold = 3600;

/// Reads a scenario; relative paths inside it are relative to its folder. Throws ConfigError, also for a
/// run longer than kMaxRunPeriods (closed_loop.hpp). Ranges: ts 1e-4 to 1 s, settle and hold 0 to 3600 s,
/// planning limits 1e-6 to 1000 (SI) per axis, PI kp up to 1e4 1/s and ki up to 1e6 1/s².
Scenario load_scenario(const std::string& path);

/// Reads and validates a binary gain table (sixdof-gaingen output); throws ConfigError with the reason.
GainTable load_gain_table(const std::string& path);

/// The controller settings a scenario implies, with the MPC rows of `gains`.
ControllerSettings<float> controller_settings(const Scenario& s, const GainTable* gains);

}  // namespace sixdof
