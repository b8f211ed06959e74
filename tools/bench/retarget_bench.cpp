// Planning time of ONE six-axis re-target update (sixdof::plan_retarget), float and double, on
// this host: the firmware's planning limits (firmware/config/default.toml [motion] limits times
// firmware/motion.hpp's fractions: velocity 0.8, acceleration and jerk 0.25), mid-move states
// sampled from real rest-to-rest S-curve moves (Trajectory) between random poses of the default
// workspace, new random targets. Seeded; batches timed with std::chrono::steady_clock.
// Run: sixdof-bench-retarget [--updates N] [--json FILE]   (tools/sixdof bench retarget)
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <string>
#include <nlohmann/json.hpp>
#include <vector>

#include "platform/retarget_profile.hpp"
#include "platform/trajectory.hpp"
#include "tools/bench/figures_json.hpp"

namespace {

using namespace sixdof;

struct Rng {
  uint64_t s;
  uint64_t next() {
    s ^= s >> 12;
    s ^= s << 25;
    s ^= s >> 27;
    return s * 2685821657736338717ULL;
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53; }
};

// default.toml [workspace] (+- about home) and [motion].
constexpr double kRange[kAxes] = {0.10, 0.10, 0.08, 0.26, 0.26, 0.35};
constexpr double kV[kAxes] = {0.30, 0.30, 0.25, 0.60, 0.60, 0.70};
constexpr double kA[kAxes] = {2.0, 2.0, 2.0, 4.0, 4.0, 4.0};
constexpr double kJ[kAxes] = {20.0, 20.0, 20.0, 40.0, 40.0, 40.0};

template <class S>
struct Case {
  std::array<AxisSample<S>, kAxes> state;
  Vector6<S> target;
};

template <class S>
std::vector<Case<S>> make_cases(int n, std::array<AxisLimits<S>, kAxes>& lim) {
  for (int i = 0; i < kAxes; ++i) lim[size_t(i)] = AxisLimits<S>{S(0.8 * kV[i]), S(0.25 * kA[i]), S(0.25 * kJ[i])};
  Rng r{12345};
  auto pose = [&] {
    Vector6<S> p;
    for (int i = 0; i < kAxes; ++i) p(i) = S(r.uniform(-kRange[i], kRange[i]));
    return p;
  };
  std::vector<Case<S>> cases;
  cases.reserve(size_t(n));
  Trajectory<S> traj;
  while (int(cases.size()) < n) {
    if (traj.plan(pose(), pose(), lim, ProfileShape::SCurve) != PlanError::None) continue;
    const TrajectorySample<S> s = traj.at(S(r.uniform(0, 1)) * traj.duration());
    Case<S> c;
    for (int i = 0; i < kAxes; ++i)
      c.state[size_t(i)] = AxisSample<S>{s.position(i), s.velocity(i), s.acceleration(i)};
    c.target = pose();
    cases.push_back(c);
  }
  return cases;
}

template <class S>
nlohmann::json run(const char* name, int n) {
  std::array<AxisLimits<S>, kAxes> lim{};
  const std::vector<Case<S>> cases = make_cases<S>(n, lim);
  constexpr int kBatch = 16;  // updates per timed batch (one clock read per batch)
  std::vector<double> per_update;
  std::array<RetargetProfile<S>, kAxes> out{};
  int err = 0, failures = 0;
  double sink = 0;
  for (int rep = 0; rep < 2; ++rep) {  // first pass warms up
    per_update.clear();
    for (size_t b = 0; b + kBatch <= cases.size(); b += kBatch) {
      const auto t0 = std::chrono::steady_clock::now();
      for (size_t k = b; k < b + kBatch; ++k) {
        if (plan_retarget(cases[k].state, cases[k].target, lim, out, &err) != PlanError::None) ++failures;
        sink += double(out[0].duration());
      }
      const auto t1 = std::chrono::steady_clock::now();
      per_update.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / kBatch);
    }
  }
  std::vector<double> sorted = per_update;
  std::sort(sorted.begin(), sorted.end());
  double mean = 0;
  for (double x : per_update) mean += x;
  mean /= double(per_update.size());
  const double median = sorted[sorted.size() / 2];
  const double p99 = sorted[std::min(sorted.size() - 1, size_t(0.99 * double(sorted.size())))];
  std::printf("%-6s  updates %zu  per 6-axis update: median %.0f ns  p99 %.0f ns  mean %.0f ns  (mean per axis %.0f ns)"
              "  failures %d  [batches of %d; checksum %.3f]\n",
              name, cases.size(), median, p99, mean, mean / kAxes, failures / 2, kBatch, sink);
  return {{"updates", cases.size()}, {"median_ns", median}, {"p99_ns", p99}, {"mean_ns", mean},
          {"failures", failures / 2}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"sixdof-bench-retarget: planning time of one six-axis re-target update", "sixdof-bench-retarget"};
  int n = 20000;
  std::string json_path;
  cli.add_option("--updates", n, "mid-move states, each re-targeted once per pass")->check(CLI::Range(96, 10000000));
  cli.add_option("--json", json_path, "also write the figures to FILE (tools/bench/bench_report.py)");
  CLI11_PARSE(cli, argc, argv);
  std::printf("plan_retarget: one six-axis re-target update from a mid-move state (firmware planning limits)\n");
  nlohmann::json figures;
  figures["float"] = run<float>("float", n);
  figures["double"] = run<double>("double", n);
  try {
    sixdof::bench::write_figures(json_path, figures);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sixdof-bench-retarget: %s\n", e.what());
    return 1;
  }
  return figures["float"]["failures"] == 0 && figures["double"]["failures"] == 0 ? 0 : 1;
}
