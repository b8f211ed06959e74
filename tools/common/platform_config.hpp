// The platform description shared by every host tool, read from TOML
// (firmware/config/default.toml documents every key).
#pragma once

#include <array>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "platform/geometry.hpp"
#include "tools/common/readable.hpp"
#include "platform/mpr_seed.hpp"

namespace sixdof {

/// A configuration file that cannot be used; what() names the file, the key and the problem.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};


/// The poses the controller accepts: a box about home, intersected with the
/// reachable set (every IK limit met) and the well-conditioned set (platform/workspace.hpp).
struct Workspace {
  Vector6<double> half_range = Vector6<double>::Zero();  ///< m, m, m, rad, rad, rad
};

struct MotionLimits {
  std::array<double, 6> velocity{}, acceleration{}, jerk{};  ///< per axis, SI
  double leg_velocity = 0;                                   ///< the drives' speed limit, m/s
};

struct MprSettings {
  int degree = 2;
  int samples = 4000;
  uint64_t seed = 1;
};

/// Bounds of [mpr] samples: the fit draws this many workspace poses and validates on as many more, and its
/// least-squares matrix has samples × terms entries (100000 × 210 at degree 4: 168 MB, seconds of QR).
constexpr int kMprMinSamples = 100, kMprMaxSamples = 100000;
/// Fitting poses per polynomial term a fit needs at least (degree 3: 420 samples, degree 4: 1050).
constexpr int kMprSamplesPerTerm = 5;
constexpr int mpr_min_samples(int degree) {
  return kMprSamplesPerTerm * mpr_term_count(degree) > kMprMinSamples ? kMprSamplesPerTerm * mpr_term_count(degree)
                                                                       : kMprMinSamples;
}

/// The leg drives: CANopen node-ids and the counts ↔ metres scaling (leg i is drive i).
struct DrivesConfig {
  std::array<int, 6> node_id{1, 2, 3, 4, 5, 6};
  std::array<double, 6> counts_per_metre{1e6, 1e6, 1e6, 1e6, 1e6, 1e6};
  std::array<double, 6> offset_m{};  ///< leg length at position actual 0
  int heartbeat_ms = 50;
  int tpdo_missing_cycles = 2;  ///< consecutive SYNCs without a drive's TPDO before the master faults
};

/// Rates and the bus.
struct ControlConfig {
  double ts = 0.004;                      ///< control period, s
  int bitrate = 1000000;                  ///< bit/s
  double bus_load_limit = 0.5;
  int supervisor_heartbeat_timeout_ms = 200;  ///< 0: not supervised
  int telemetry_divider = 5;              ///< telemetry every n-th cycle
  std::array<double, 6> pi_kp{8, 8, 8, 8, 8, 8};  ///< the firmware's PI baseline, 1/s
  std::array<double, 6> pi_ki{1, 1, 1, 1, 1, 1};  ///< 1/s²
  double homing_speed = 0.2;                       ///< homing moves at this fraction of the [motion] limits
};

struct PlatformConfig {
  std::string source;  ///< the file it came from
  Geometry<double> geometry;
  /// [geometry] pivot: the centre of rotation of the operator's moves, a point fixed to the platform, in
  /// platform-frame coordinates (m); each component within ±0.5 m; default the platform origin.
  Vector3<double> pivot = Vector3<double>::Zero();
  Workspace workspace;
  MotionLimits motion;
  MprSettings mpr;
  DrivesConfig drives;
  ControlConfig control;
};

/// Reads and validates a platform file; throws ConfigError.
PlatformConfig load_platform_config(const std::string& path);

/// The project's default platform (firmware/config/default.toml).
std::string default_config_path();

}  // namespace sixdof
