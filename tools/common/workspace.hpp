// Sampling the workspace of a platform file: the core's sampler (platform/workspace.hpp) on the
// file's geometry and [workspace] box (centred on home), with a ConfigError for a box that is almost
// never reachable. Used by the MPR fit, the tool tests and the benchmarks.
#pragma once

#include <cstdint>
#include <string>

#include "platform/workspace.hpp"
#include "tools/common/platform_config.hpp"

namespace sixdof {

inline bool in_workspace(const PlatformConfig& c, const Vector6<double>& pose) {
  return in_workspace(c.geometry, c.workspace.half_range, pose);
}

/// Legs (bit i: leg i) that do not point up from their base joint at `pose`: the platform is at or below
/// the base, a mirror assembly of the same leg lengths (the loader requires every leg to point up at home).
inline uint8_t legs_below_base(const Geometry<double>& g, const Vector6<double>& pose) {
  const LegVectors<double> legs(g, pose);
  uint8_t mask = 0;
  for (int i = 0; i < kLegs; ++i) {
    if (!(legs.unit[size_t(i)](2) > 0)) mask = uint8_t(mask | (1u << i));
  }
  return mask;
}

/// A uniformly drawn workspace pose (rejection sampling of the box, at most kWorkspaceSampleAttempts draws).
inline Vector6<double> sample_workspace_pose(const PlatformConfig& c, Rng& rng) {
  const WorkspaceSample<double> s = sample_workspace_pose(c.geometry, c.workspace.half_range, rng);
  if (!s.found) {
    throw ConfigError(c.source + ": [workspace]: almost no pose in the box is reachable; shrink the ranges");
  }
  return s.pose;
}

/// The host samplers' bound on work: once kWorkspaceProbeDraws poses have been drawn from the box, at least
/// one draw in kWorkspaceMinYield must have landed in the workspace, or the box is refused. So n poses
/// cost at most max(kWorkspaceProbeDraws, kWorkspaceMinYield · n) draws (about 1 µs each), whatever the box.
constexpr long kWorkspaceProbeDraws = 10000;
constexpr long kWorkspaceMinYield = 100;

/// Draws workspace poses one after the other, as sample_workspace_pose() does (the same numbers from
/// `rng`, so the same poses), under the bound above; throws ConfigError naming the file's [workspace].
class WorkspaceSampler {
 public:
  WorkspaceSampler(const PlatformConfig& c, Rng& rng) : WorkspaceSampler(c, c.geometry, rng) {}
  /// The same box about g.home on another geometry (the benchmarks' irregular layout).
  WorkspaceSampler(const PlatformConfig& c, const Geometry<double>& g, Rng& rng) : c_(c), g_(g), rng_(rng) {}

  Vector6<double> next() {
    const Vector6<double>& half = c_.workspace.half_range;
    Vector6<double> pose;
    for (;;) {
      for (int i = 0; i < 6; ++i) pose(i) = g_.home(i) + rng_.uniform(-1, 1) * half(i);
      ++draws_;
      if (in_workspace(g_, half, pose)) {
        ++accepted_;
        return pose;
      }
      if (draws_ >= kWorkspaceProbeDraws && accepted_ * kWorkspaceMinYield < draws_) {
        throw ConfigError(c_.source + ": [workspace]: only " + std::to_string(accepted_) + " of " +
                          std::to_string(draws_) + " poses drawn from the box are reachable and well conditioned (" +
                          readable(100.0 * double(accepted_) / double(draws_)) + " %); sampling needs at least " +
                          readable(100.0 / double(kWorkspaceMinYield)) +
                          " %: shrink translation and rotation, or check [limits] and [home]");
      }
    }
  }
  long draws() const { return draws_; }
  long accepted() const { return accepted_; }

 private:
  const PlatformConfig& c_;
  const Geometry<double>& g_;
  Rng& rng_;
  long draws_ = 0, accepted_ = 0;
};

}  // namespace sixdof
