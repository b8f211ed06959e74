#include "tools/kin/kin_bench.hpp"

#include <chrono>
#include <cstdio>
#include <ostream>
#include <vector>

#include "platform/fixed.hpp"
#include "platform/forward_kinematics.hpp"
#include "tools/common/mpr_fit.hpp"
#include "tools/common/workspace.hpp"

namespace sixdof {
namespace {

constexpr int kPoses = 2000;
/// The warm start is the pose one control period earlier (250 Hz) with every
/// axis moving at its configured maximum speed in a random direction.
constexpr double kWarmPeriod = 0.004;

struct Case {
  Vector6<double> pose, lengths, warm, home, mpr;  ///< truth, measurement and three starts
};

struct FkStats {
  double mean_iterations = 0;
  int max_iterations = 0;
  double converged_percent = 0;
  double ns_per_solve = 0;
};

volatile double g_sink;  // keeps the optimiser from dropping the timed work

template <class F>
double best_ns_per_call(int repeats, int calls, F&& body) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    body();
    const auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double, std::nano>(t1 - t0).count() / calls);
  }
  return best;
}

template <class S>
FkStats bench_fk(const Geometry<S>& g, const std::vector<Case>& cases, Vector6<double> Case::*start, int repeats) {
  std::vector<Vector6<S>> lengths, starts;
  for (const Case& c : cases) {
    lengths.push_back(convert<S>(c.lengths));
    starts.push_back(convert<S>(c.*start));
  }
  FkStats st;
  int converged = 0;
  long total = 0;
  for (size_t i = 0; i < cases.size(); ++i) {
    const FkResult<S> r = forward_kinematics(g, lengths[i], starts[i]);
    converged += r.converged;
    total += r.iterations;
    st.max_iterations = std::max(st.max_iterations, r.iterations);
  }
  st.mean_iterations = double(total) / double(cases.size());
  st.converged_percent = 100.0 * converged / double(cases.size());
  st.ns_per_solve = best_ns_per_call(repeats, int(cases.size()), [&] {
    double acc = 0;
    for (size_t i = 0; i < cases.size(); ++i) acc += double(forward_kinematics(g, lengths[i], starts[i]).pose(0));
    g_sink = acc;
  });
  return st;
}

/// ns per call of f(geometry, pose) over the cases' poses in scalar S; f returns one number to keep.
template <class S, class F>
double bench_per_pose(const Geometry<S>& g, const std::vector<Case>& cases, int repeats, F f) {
  std::vector<Vector6<S>> poses;
  for (const Case& c : cases) poses.push_back(convert<S>(c.pose));
  return best_ns_per_call(repeats, int(poses.size()), [&] {
    double acc = 0;
    for (const auto& p : poses) acc += static_cast<double>(f(g, p));
    g_sink = acc;
  });
}

template <class S>
double bench_ik(const Geometry<S>& g, const std::vector<Case>& cases, int repeats) {
  return bench_per_pose(g, cases, repeats, [](const Geometry<S>& gg, const Vector6<S>& p) {
    return inverse_kinematics(gg, p).lengths(0);
  });
}

template <class S>
double bench_jacobian(const Geometry<S>& g, const std::vector<Case>& cases, int repeats) {
  return bench_per_pose(g, cases, repeats,
                        [](const Geometry<S>& gg, const Vector6<S>& p) { return checked_jacobian(gg, p).condition; });
}

/// FK from a poor seed: for each case a seed drawn uniformly from the workspace box scaled by `spread`
/// about home (any attitude and offset in it, reachable or not), plain Newton–Raphson against the damped
/// default. Converged counts the solves that met the tolerance; "right pose" those that found the case's
/// pose (to 1 µm, 1 µrad) rather than another assembly of the same leg lengths.
void poor_seed_table(const Geometry<double>& g, const Vector6<double>& half_range, const char* name,
                     const std::vector<Case>& cases, double spread, Rng& rng, std::ostream& out) {
  std::vector<Vector6<double>> seeds;
  for (size_t i = 0; i < cases.size(); ++i) {
    Vector6<double> seed;
    for (int k = 0; k < 6; ++k) seed(k) = g.home(k) + spread * half_range(k) * rng.uniform(-1, 1);
    seeds.push_back(seed);
  }
  char line[200];
  for (int damped = 0; damped < 2; ++damped) {
    FkOptions<double> o;
    o.max_backtracks = damped ? FkOptions<double>().max_backtracks : 0;
    int converged = 0, right = 0, backtracked = 0;
    long iterations = 0;
    for (size_t i = 0; i < cases.size(); ++i) {
      const FkResult<double> r = forward_kinematics(g, cases[i].lengths, seeds[i], o);
      converged += r.converged;
      iterations += r.iterations;
      backtracked += r.backtracks > 0;
      const Vector6<double> d = r.pose - cases[i].pose;
      right += r.converged && d.head<3>().cwiseAbs().maxCoeff() < 1e-6 && d.tail<3>().cwiseAbs().maxCoeff() < 1e-6;
    }
    std::snprintf(line, sizeof line, "%-26s %5.1fx box  %-7s %9.1f%% %11.1f%% %10.2f %12.1f%%\n", name, spread,
                  damped ? "damped" : "plain", 100.0 * converged / double(cases.size()),
                  100.0 * right / double(cases.size()), double(iterations) / double(cases.size()),
                  100.0 * backtracked / double(cases.size()));
    out << line;
  }
}

/// An unusual 6-6 layout: every joint of the default geometry moved by up to 15 % of its radius in x, y
/// (and 2 cm in z), seed fixed; its cases are the workspace poses it can still reach.
Geometry<double> irregular_geometry(const Geometry<double>& g, Rng& rng) {
  Geometry<double> out = g;
  for (int i = 0; i < kLegs; ++i) {
    const double rb = g.base_joints[size_t(i)].head<2>().norm(), rp = g.platform_joints[size_t(i)].head<2>().norm();
    out.base_joints[size_t(i)] += Vector3<double>(0.15 * rb * rng.uniform(-1, 1), 0.15 * rb * rng.uniform(-1, 1),
                                                  0.02 * rng.uniform(-1, 1));
    out.platform_joints[size_t(i)] += Vector3<double>(0.15 * rp * rng.uniform(-1, 1), 0.15 * rp * rng.uniform(-1, 1),
                                                      0.02 * rng.uniform(-1, 1));
  }
  return out;
}

}  // namespace

void run_poor_seed_bench(const PlatformConfig& config, std::ostream& out) {
  Rng rng(77);
  char line[200];
  out << "FK from a poor seed (" << kPoses << " workspace poses each, seed uniform in the workspace box scaled about "
         "home;\nright pose: the case's own pose to 1 um / 1 urad, not another assembly of the same legs)\n";
  std::snprintf(line, sizeof line, "%-26s %-10s %-7s %10s %12s %10s %13s\n", "geometry", "seed", "FK",
                "converged", "right pose", "mean iter", "backtracked");
  out << line;
  const Geometry<double> irregular = irregular_geometry(config.geometry, rng);
  for (const Geometry<double>* g : {&config.geometry, &irregular}) {
    std::vector<Case> cases;
    WorkspaceSampler sampler(config, *g, rng);  // bounded: see kWorkspaceMinYield
    for (int k = 0; k < kPoses; ++k) {
      const Vector6<double> pose = sampler.next();
      cases.push_back(Case{pose, inverse_kinematics(*g, pose).lengths, pose, pose, pose});
    }
    for (double spread : {1.0, 3.0})
      poor_seed_table(*g, config.workspace.half_range, g == &irregular ? "irregular 6-6 (seed 77)" : "default",
                      cases, spread, rng, out);
  }
}

void run_kin_bench(const PlatformConfig& config, int repeats, std::ostream& out) {
  const MprFit fit = fit_mpr(config, config.mpr);
  MprSeed<double> seed;
  seed.load(fit.table());
  Rng rng(2024);
  std::vector<Case> cases(kPoses);
  WorkspaceSampler sampler(config, rng);
  for (Case& c : cases) {
    c.pose = sampler.next();
    c.lengths = inverse_kinematics(config.geometry, c.pose).lengths;
    c.mpr = seed(c.lengths);
    c.home = config.geometry.home;
    for (int i = 0; i < 6; ++i)
      c.warm(i) = c.pose(i) + (rng.uniform() < 0.5 ? -1 : 1) * config.motion.velocity[size_t(i)] * kWarmPeriod;
  }
  const Geometry<float> gf = config.geometry.cast<float>();
  const Geometry<Q7_24> gq = config.geometry.cast<Q7_24>();

  char line[160];
  out << "sixdof-kin bench: " << config.source << "\n"
      << kPoses << " random workspace poses, tolerance 1 um on the leg lengths, best of " << repeats << " timing runs\n"
      << "warm start = the pose one 4 ms period earlier at maximum speed on every axis; MPR degree " << fit.degree
      << "\n\n";
  std::snprintf(line, sizeof line, "%-22s %-7s %10s %9s %11s %11s\n", "forward kinematics", "scalar", "mean iter",
                "max iter", "converged", "ns/solve");
  out << line;
  struct Start {
    const char* name;
    Vector6<double> Case::*member;
  };
  const Start starts[] = {
      {"warm start", &Case::warm}, {"cold start, home", &Case::home}, {"cold start, MPR seed", &Case::mpr}};
  for (const Start& s : starts) {
    const FkStats d = bench_fk(config.geometry, cases, s.member, repeats);
    const FkStats f = bench_fk(gf, cases, s.member, repeats);
    for (auto [name, st] : {std::pair{"double", d}, std::pair{"float", f}}) {
      std::snprintf(line, sizeof line, "%-22s %-7s %10.2f %9d %10.1f%% %11.0f\n", s.name, name, st.mean_iterations,
                    st.max_iterations, st.converged_percent, st.ns_per_solve);
      out << line;
    }
  }
  out << "\n";
  std::snprintf(line, sizeof line, "%-22s %-7s %11s\n", "per call", "scalar", "ns/call");
  out << line;
  const double ik[3] = {bench_ik(config.geometry, cases, repeats), bench_ik(gf, cases, repeats),
                        bench_ik(gq, cases, repeats)};
  const double jac[3] = {bench_jacobian(config.geometry, cases, repeats), bench_jacobian(gf, cases, repeats),
                         bench_jacobian(gq, cases, repeats)};
  const char* names[3] = {"double", "float", "Q7.24"};
  for (int i = 0; i < 3; ++i) {
    std::snprintf(line, sizeof line, "%-22s %-7s %11.0f\n", "inverse kinematics", names[i], ik[i]);
    out << line;
  }
  for (int i = 0; i < 3; ++i) {
    std::snprintf(line, sizeof line, "%-22s %-7s %11.0f\n", "Jacobian + condition", names[i], jac[i]);
    out << line;
  }
  out << "\n";
  run_poor_seed_bench(config, out);
}

}  // namespace sixdof
