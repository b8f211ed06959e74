// sixdof-bench-mpc: figures for two DESIGN §8 targets.
//   Part 1  MPC step, 6 axes: the precomputed gain rows (platform/mpc.hpp, the firmware's work per
//           cycle) against solving eq. 12 online (tools/bench/mpc_online.hpp), in float, for several
//           horizons: time per step, floating-point operations (analytic, checked by an instrumented
//           scalar) and agreement of the two accelerations.
//   Part 2  Gain-table generation for the default configuration: tune(firmware/config/tuning.toml)
//           with one thread and with all cores, wall time, evaluations, identical tables.
// A benchmark, not a test: it prints, and exits 0 unless it could not run.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <ctime>
#include <exception>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include "platform/mpc.hpp"
#include "platform/random.hpp"
#include "tools/bench/figures_json.hpp"
#include "tools/bench/mpc_online.hpp"
#include "tools/bench/report.hpp"
#include "tools/gaingen/gain_table_io.hpp"
#include "tools/gaingen/mpc_gains.hpp"
#include "tools/gaingen/tune.hpp"

namespace sixdof::bench {
namespace {

const std::string kSourceDir = SIXDOF_SOURCE_DIR;
constexpr int kAxes6 = 6;
constexpr int kHorizons[] = {3, 10, 20, kMpcMaxHorizon};
/// Reference windows are drawn from a pool this small so that the data of the timed loops stays in
/// L1/L2, as on the firmware, where the window is written just before it is used.
constexpr int kWindowPool = 64;
/// The target of DESIGN §8: gain rows need at least this many times fewer operations.
constexpr double kOpsTarget = 20;
/// Largest relative difference between the two accelerations that counts as "the same u".
constexpr double kAgreeTolerance = 1e-3;

volatile double g_sink;  // keeps the optimiser from dropping the timed work

// ---- an operation-counting scalar, to check the analytic counts ----------------------------------

long g_ops = 0;

struct Counted {
  float v = 0;
  Counted() = default;
  Counted(float x) : v(x) {}  // NOLINT: implicit, so the templates' S(1), S(0.5) work
};
inline Counted operator+(Counted a, Counted b) { return ++g_ops, Counted(a.v + b.v); }
inline Counted operator-(Counted a, Counted b) { return ++g_ops, Counted(a.v - b.v); }
inline Counted operator*(Counted a, Counted b) { return ++g_ops, Counted(a.v * b.v); }
inline Counted operator/(Counted a, Counted b) { return ++g_ops, Counted(a.v / b.v); }
inline Counted& operator+=(Counted& a, Counted b) { return a = a + b; }
inline Counted& operator-=(Counted& a, Counted b) { return a = a - b; }
inline bool operator>(Counted a, Counted b) { return a.v > b.v; }
inline Counted sqrt(Counted a) { return ++g_ops, Counted(std::sqrt(a.v)); }

// ---- part 1 -------------------------------------------------------------------------------------

struct Axis {
  MpcWeights w;  ///< double, for the host's gain rows; N is set per horizon
};

/// One axis's random state and the reference window it tracks.
struct Cases {
  int samples;
  std::vector<double> s, v;    ///< [sample][axis]
  std::vector<double> window;  ///< [pool][axis][kMpcMaxReference]
  const double* yr(int sample, int axis) const {
    return &window[(size_t(sample % kWindowPool) * kAxes6 + size_t(axis)) * kMpcMaxReference];
  }
};

/// Reference windows: a point moving with random velocity and acceleration (m, m/s, m/s² or rad…),
/// sampled every ts; the state starts a random tracking error away from the window's first point.
Cases make_cases(int samples, double ts, uint64_t seed) {
  Rng rng(seed);
  Cases c;
  c.samples = samples;
  c.window.resize(size_t(kWindowPool) * kAxes6 * kMpcMaxReference);
  for (int p = 0; p < kWindowPool; ++p) {
    for (int a = 0; a < kAxes6; ++a) {
      const double s0 = rng.uniform(-0.1, 0.1), v0 = rng.uniform(-0.05, 0.05), acc = rng.uniform(-0.05, 0.05);
      double* w = &c.window[(size_t(p) * kAxes6 + size_t(a)) * kMpcMaxReference];
      for (int i = 0; i <= kMpcMaxHorizon; ++i) {
        const double t = i * ts;
        w[2 * i] = s0 + v0 * t + 0.5 * acc * t * t;
        w[2 * i + 1] = v0 + acc * t;
      }
    }
  }
  for (int k = 0; k < samples; ++k) {
    for (int a = 0; a < kAxes6; ++a) {
      const double* w = c.yr(k, a);
      c.s.push_back(w[0] + rng.uniform(-0.01, 0.01));
      c.v.push_back(w[1] + rng.uniform(-0.02, 0.02));
    }
  }
  return c;
}

template <class F>
double best_seconds(int repeats, F&& body) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    body();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

template <class S>
OnlineWeights<S> online_weights(double ts, const MpcWeights& w) {
  return {S(float(ts)),
          {S(float(w.p[0])), S(float(w.p[1]))},
          {S(float(w.q[0])), S(float(w.q[1]))},
          S(float(w.r)),
          w.horizon};
}

// Not inlined into the timed loop: Ā, B̄, H and its factor depend only on the loop-invariant weights,
// and none of that work may be hoisted out of the per-step solve being measured.
__attribute__((noinline)) float online_float(const OnlineWeights<float>& w, float s, float v, const float* yr,
                                             OnlineScratch<float>& m) {
  return online_mpc_acceleration(w, s, v, yr, m);
}

struct Part1Row {
  int n;
  double ns_rows, ns_online;
  long ops_rows, ops_online;    ///< per 6-axis step, analytic
  bool counts_checked;          ///< analytic == instrumented
  double diff_rows_online;      ///< max |Δu| / max |u|, float rows vs float online
  double err_rows, err_online;  ///< the same for each against the double reference
  int failures;                 ///< online solves with H not positive definite in float
};

/// One horizon: agreement of the two accelerations; with `timed`, also times and operation counts.
Part1Row run_part1(int n, double ts, const Axis (&axes)[kAxes6], const Cases& c, int repeats, bool timed) {
  Part1Row out{};
  out.n = n;
  MpcGainRow<float> rows[kAxes6];
  MpcGainRow<double> rows_d[kAxes6];
  OnlineWeights<float> ow[kAxes6];
  for (int a = 0; a < kAxes6; ++a) {
    MpcWeights w = axes[a].w;
    w.horizon = n;
    const MpcGains g = compute_mpc_gains(ts, w);
    rows[a].horizon = rows_d[a].horizon = n;
    for (int i = 0; i < 2; ++i) rows[a].kx[i] = float(rows_d[a].kx[i] = g.kx[i]);
    for (size_t i = 0; i < g.kr.size(); ++i) rows[a].kr[i] = float(rows_d[a].kr[i] = g.kr[i]);
    ow[a] = online_weights<float>(ts, w);
  }
  // Float copies of the cases, laid out as the timed loops read them.
  std::vector<float> s(c.s.begin(), c.s.end()), v(c.v.begin(), c.v.end());
  std::vector<float> window(c.window.begin(), c.window.end());
  auto yr = [&](int k, int a) { return &window[(size_t(k % kWindowPool) * kAxes6 + size_t(a)) * kMpcMaxReference]; };

  // Agreement, on every sample: float rows, float online, and the double reference.
  OnlineScratch<float> scratch;
  double max_u = 0, d_ro = 0, d_r = 0, d_o = 0;
  for (int k = 0; k < c.samples; ++k) {
    for (int a = 0; a < kAxes6; ++a) {
      const size_t i = size_t(k) * kAxes6 + size_t(a);
      const double ref = mpc_acceleration(rows_d[a], c.s[i], c.v[i], c.yr(k, a));
      const double ur = mpc_acceleration(rows[a], s[i], v[i], yr(k, a));
      const double uo = online_float(ow[a], s[i], v[i], yr(k, a), scratch);
      if (!std::isfinite(uo)) {
        ++out.failures;
        continue;
      }
      max_u = std::max(max_u, std::abs(ref));
      d_ro = std::max(d_ro, std::abs(ur - uo));
      d_r = std::max(d_r, std::abs(ur - ref));
      d_o = std::max(d_o, std::abs(uo - ref));
    }
  }
  out.diff_rows_online = d_ro / max_u;
  out.err_rows = d_r / max_u;
  out.err_online = d_o / max_u;
  if (!timed) return out;

  // Time per 6-axis step.
  const double t_rows = best_seconds(repeats, [&] {
    float acc = 0;
    for (int k = 0; k < c.samples; ++k) {
      for (int a = 0; a < kAxes6; ++a) {
        const size_t i = size_t(k) * kAxes6 + size_t(a);
        acc += mpc_acceleration(rows[a], s[i], v[i], yr(k, a));
      }
    }
    g_sink = acc;
  });
  const double t_online = best_seconds(repeats, [&] {
    float acc = 0;
    for (int k = 0; k < c.samples; ++k) {
      for (int a = 0; a < kAxes6; ++a) {
        const size_t i = size_t(k) * kAxes6 + size_t(a);
        acc += online_float(ow[a], s[i], v[i], yr(k, a), scratch);
      }
    }
    g_sink = acc;
  });
  out.ns_rows = 1e9 * t_rows / c.samples;
  out.ns_online = 1e9 * t_online / c.samples;

  // Operations: the formulas, and the same two functions run once per axis on a counting scalar.
  out.ops_rows = kAxes6 * gain_row_flops(n);
  out.ops_online = kAxes6 * online_flops(n);
  MpcGainRow<Counted> crow;
  crow.horizon = n;
  std::vector<Counted> cyr(yr(0, 0), yr(0, 0) + kMpcMaxReference);
  OnlineScratch<Counted> cscratch;
  g_ops = 0;
  for (int a = 0; a < kAxes6; ++a)
    (void)mpc_acceleration(crow, Counted(s[size_t(a)]), Counted(v[size_t(a)]), cyr.data());
  const long counted_rows = g_ops;
  g_ops = 0;
  for (int a = 0; a < kAxes6; ++a) {
    MpcWeights w = axes[a].w;
    w.horizon = n;
    (void)online_mpc_acceleration(online_weights<Counted>(ts, w), Counted(s[size_t(a)]), Counted(v[size_t(a)]),
                                  cyr.data(), cscratch);
  }
  const long counted_online = g_ops;
  out.counts_checked = counted_rows == out.ops_rows && counted_online == out.ops_online;
  return out;
}

void part1(int repeats, int samples, const TuneConfig& config, nlohmann::json& figures) {
  const double ts = config.scenario.ts;
  // Weights: the tuner's starting point, the geometric middle of the bounds of tuning.toml.
  MpcWeights mid;
  mid.p[0] = std::sqrt(config.lower[0] * config.upper[0]);
  mid.p[1] = std::sqrt(config.lower[1] * config.upper[1]);
  mid.q[0] = std::sqrt(config.lower[2] * config.upper[2]);
  mid.q[1] = std::sqrt(config.lower[3] * config.upper[3]);
  mid.r = std::sqrt(config.lower[4] * config.upper[4]);
  Axis axes[kAxes6];
  for (Axis& a : axes) a = {mid};
  const Cases cases = make_cases(samples, ts, 20240611);

  std::printf("Part 1 - MPC step, 6 axes: precomputed gain rows vs solving eq. 12 online (float)\n");
  std::printf("  ts = %g s; every axis P = [%g %g], Q = [%g %g], R = %g (geometric middle of the bounds in\n", ts,
              mid.p[0], mid.p[1], mid.q[0], mid.q[1], mid.r);
  std::printf("  tuning.toml); %d random states over %d reference windows; time = best of %d repeats.\n", samples,
              kWindowPool, repeats);
  std::printf("  rows   = mpc_acceleration() per axis (the firmware's work per cycle);\n");
  std::printf(
      "  online = per axis per step build Abar, Bbar, Qbar, H = Bbar'Qbar Bbar + Rbar, g = Bbar'Qbar(Yr - Abar X),\n");
  std::printf("           Cholesky, two triangular solves, U(0); structure of Bbar, Qbar and H exploited.\n");
  std::printf(
      "  ns and flops per 6-axis step; flops = multiplies + adds/subtracts (+1 per divide or sqrt), from the\n");
  std::printf("  formulas; 'chk' = the formulas equal an instrumented count of both functions.\n");
  std::printf(
      "  rel. diff = max|du| / max|u| over all samples and axes; dbl = gain rows and dot products in double.\n\n");
  print_rule(format("  %3s | %9s %11s %7s | %7s %9s %7s %3s %5s | %8s %8s %8s", "N", "rows ns", "online ns", "ratio",
                    "rows fl", "online fl", "ratio", "chk", ">=20x", "rows-onl", "rows-dbl", "onl-dbl"));
  bool all_agree = true;
  std::string met_list, unmet_list;
  for (int n : kHorizons) {
    const Part1Row r = run_part1(n, ts, axes, cases, repeats, true);
    const double op_ratio = double(r.ops_online) / double(r.ops_rows);
    const bool met = op_ratio >= kOpsTarget;
    const bool agree = r.diff_rows_online <= kAgreeTolerance && r.failures == 0;
    std::string& list = met ? met_list : unmet_list;
    list += (list.empty() ? "" : ", ") + std::to_string(n);
    all_agree = all_agree && agree;
    const char* note = agree ? "" : (r.failures ? " (H not positive definite in float)" : " (DISAGREE)");
    std::printf("  %3d | %9.1f %11.1f %6.1fx | %7ld %9ld %6.1fx %3s %5s | %8.1e %8.1e %8.1e%s\n", r.n, r.ns_rows,
                r.ns_online, r.ns_online / r.ns_rows, r.ops_rows, r.ops_online, op_ratio,
                r.counts_checked ? "yes" : "NO", met ? "yes" : "no", r.diff_rows_online, r.err_rows, r.err_online,
                note);
    figures["horizons"].push_back({{"n", r.n},
                                   {"ns_rows", r.ns_rows},
                                   {"ns_online", r.ns_online},
                                   {"ops_rows", r.ops_rows},
                                   {"ops_online", r.ops_online},
                                   {"ops_ratio", op_ratio},
                                   {"counts_checked", r.counts_checked},
                                   {"agree", agree}});
  }
  int crossover = 0;
  for (int n = 1; n <= kMpcMaxHorizon && crossover == 0; ++n) {
    if (double(online_flops(n)) >= kOpsTarget * double(gain_row_flops(n))) crossover = n;
  }
  std::printf("\n  flops per axis: rows 4N + 11; online N^3 + 7N^2 + 30N + 10.\n");
  std::printf("  target (gain rows >= %.0fx fewer operations than the online solve): met for N = %s;\n", kOpsTarget,
              met_list.empty() ? "none" : met_list.c_str());
  std::printf("  not met for N = %s. By the formulas it holds for every N >= %d.\n",
              unmet_list.empty() ? "none" : unmet_list.c_str(), crossover);
  std::printf("  rows and online solve give the same u (rel. diff <= %g): %s.\n", kAgreeTolerance,
              all_agree ? "yes" : "NO");

  // The weights the firmware actually runs with: those of the committed table.
  std::ifstream f(kSourceDir + "/firmware/generated/gain_table.bin", std::ios::binary);
  const std::vector<uint8_t> blob((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  GainTable table;
  if (!f.is_open() || parse_gain_table(blob.data(), blob.size(), &table) != GainTableError::None) {
    std::printf("  (firmware/generated/gain_table.bin missing or invalid: no check with its weights)\n\n");
    return;
  }
  std::printf("  with the weights of firmware/generated/gain_table.bin (per axis N:");
  for (int a = 0; a < kAxes6; ++a) {
    const AxisGains& g = table.axis[a];
    axes[a].w.p[0] = g.p[0], axes[a].w.p[1] = g.p[1], axes[a].w.q[0] = g.q[0], axes[a].w.q[1] = g.q[1];
    axes[a].w.r = g.r;
    std::printf(" %d", g.row.horizon);
    figures["firmware_table"]["horizons"].push_back(g.row.horizon);
  }
  std::printf("):\n   ");
  for (int a = 0; a < kAxes6; a += 3) {
    const int n = table.axis[a].row.horizon;
    std::printf(" ops ratio at N = %d: %.1fx;", n, double(online_flops(n)) / double(gain_row_flops(n)));
    figures["firmware_table"]["ops_ratio"].push_back(
        {{"n", n}, {"ratio", double(online_flops(n)) / double(gain_row_flops(n))}});
  }
  std::printf("\n    rel. diff rows-onl, onl-dbl with these weights:");
  for (int n : kHorizons) {
    const Part1Row r = run_part1(n, ts, axes, cases, 1, false);
    std::printf("\n      N = %2d: %.1e, %.1e%s", n, r.diff_rows_online, r.err_online,
                r.failures                             ? " (H not positive definite in float)"
                : r.diff_rows_online > kAgreeTolerance ? " (above the tolerance)"
                                                       : "");
  }
  std::printf("\n\n");
}

// ---- part 2 -------------------------------------------------------------------------------------

struct TuneRun {
  int threads;
  double wall, cpu;
  long evaluations;
  TuneResult result;
  std::vector<uint8_t> bytes;
};

TuneRun run_tune(TuneConfig config, int threads) {
  config.ade.threads = threads;
  TuneRun out{};
  out.threads = threads;
  const std::clock_t c0 = std::clock();
  const auto t0 = std::chrono::steady_clock::now();
  out.result = tune(config);
  out.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
  for (const GroupResult& g : out.result.groups) out.evaluations += g.ade.evaluations;
  out.bytes = serialize(out.result.table);
  return out;
}

void part2(const TuneConfig& config, const std::string& config_path, nlohmann::json& figures) {
  const unsigned cores = std::thread::hardware_concurrency();
  std::printf("Part 2 - Gain-table generation for the default configuration\n");
  std::printf("  tune(load_tune_config(\"%s\")), as `sixdof-gaingen tune` does;\n", config_path.c_str());
  std::printf("  strategy %s, %ld evaluations per group, seed %llu; this machine has %u hardware threads.\n",
              ade::to_string(config.ade.strategy), config.ade.max_evaluations,
              static_cast<unsigned long long>(config.ade.seed), cores);
  double load = -1;
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load) != 1) load = -1;
    std::fclose(f);
  }
  if (load >= 0)
    std::printf("  load average (1 min) before the runs: %.2f%s\n", load,
                load > 0.5 ? " (other work shares the cores: the times, not the table, depend on it)" : "");
  std::printf("\n");
  const TuneRun runs[2] = {run_tune(config, 1), run_tune(config, 0)};
  std::string header =
      format("  %-12s | %8s %8s %11s %13s |", "threads", "wall s", "CPU s", "evaluations", "us/evaluation");
  std::vector<int> widths;
  for (const GroupResult& g : runs[0].result.groups) {
    const std::string title = "best loss " + g.name;
    widths.push_back(std::max(16, int(title.size())));
    header += format(" %*s", widths.back(), title.c_str());
  }
  print_rule(header);
  for (const TuneRun& r : runs) {
    const std::string label = r.threads == 0 ? "0 (all: " + std::to_string(cores) + ")" : std::to_string(r.threads);
    std::printf("  %-12s | %8.3f %8.3f %11ld %13.1f |", label.c_str(), r.wall, r.cpu, r.evaluations,
                1e6 * r.wall / double(r.evaluations));
    for (size_t i = 0; i < r.result.groups.size(); ++i)
      std::printf(" %*.9g", i < widths.size() ? widths[i] : 16, r.result.groups[i].loss);
    std::printf("\n");
  }
  std::printf("\n  tuned horizons:");
  for (const GroupResult& g : runs[0].result.groups) std::printf(" %s N = %d;", g.name.c_str(), g.weights.horizon);
  std::printf("\n  us/evaluation = wall / evaluations (with all cores: throughput). speed-up %.2fx.\n",
              runs[0].wall / runs[1].wall);
  const bool identical = runs[0].bytes == runs[1].bytes;
  std::printf("  serialized tables (%zu bytes) identical for threads = 1 and 0: %s\n", runs[0].bytes.size(),
              identical ? "yes" : "no");
  std::ifstream committed(kSourceDir + "/firmware/generated/gain_table.bin", std::ios::binary);
  if (committed) {
    const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(committed)), std::istreambuf_iterator<char>());
    std::printf("  same bytes as firmware/generated/gain_table.bin: %s\n", bytes == runs[0].bytes ? "yes" : "no");
    figures["same_as_committed"] = bytes == runs[0].bytes;
  }
  for (const TuneRun& r : runs)
    figures["runs"].push_back(
        {{"threads", r.threads}, {"wall_s", r.wall}, {"cpu_s", r.cpu}, {"evaluations", r.evaluations}});
  figures["identical"] = identical;
  figures["cores"] = cores;
  std::printf("  target (under 60 s on two cores): %s (%.2f s with threads = 0 on %u hardware threads%s)\n",
              runs[1].wall < 60 ? "met" : "NOT met", runs[1].wall, cores,
              cores == 2 ? "" : "; this machine does not have two");
}

}  // namespace
}  // namespace sixdof::bench

int main(int argc, char** argv) {
  using namespace sixdof::bench;
  CLI::App app{"sixdof-bench-mpc: MPC gain rows vs online solve; gain-table generation time", "sixdof-bench-mpc"};
  int repeats = 5, samples = 2000;
  bool skip_tuning = false;
  std::string json_path;
  app.add_option("--repeats", repeats, "timing repeats, the best is kept")->check(CLI::Range(1, 1000));
  app.add_option("--samples", samples, "random states per horizon")->check(CLI::Range(1, 10000000));
  app.add_flag("--skip-tuning", skip_tuning, "only part 1");
  app.add_option("--json", json_path, "also write the figures to this file (JSON, for tools/bench/bench_report.py)");
  CLI11_PARSE(app, argc, argv);
  try {
    const auto t0 = std::chrono::steady_clock::now();
    const std::string config_path = kSourceDir + "/firmware/config/tuning.toml";
    const sixdof::TuneConfig config = sixdof::load_tune_config(config_path);
    std::printf("sixdof-bench-mpc. Machine-independent: operation counts, relative differences, evaluations,\n");
    std::printf("losses, table bytes. Machine-dependent: ns, seconds, speed-ups (this host, not the Cortex-M4F).\n\n");
    nlohmann::json figures;
    part1(repeats, samples, config, figures["step"]);
    if (!skip_tuning) part2(config, config_path, figures["gain_table"]);
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("\ntotal %.1f s\n", total);
    figures["total_s"] = total;
    write_figures(json_path, figures);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sixdof-bench-mpc: %s\n", e.what());
    return 2;
  }
  return 0;
}
