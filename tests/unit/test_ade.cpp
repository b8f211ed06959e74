// Unit tests of the adaptive differential evolution optimiser (tools/ade/ade.hpp).
//
// Convergence thresholds. Measured at 20,000 evaluations on the 10-D test functions (tools/ade/
// test_functions.hpp), default populations (paper: 40, L-SHADE: 180 → 4), seeds 1..30, best loss
// (RelWithDebInfo, x86-64; the runs are deterministic, so -O1 + sanitizers gives the same numbers):
//                 paper: median      max          lshade: median   max
//   sphere              1.3e-31      4.5e-27              2.4e-16      3.6e-15
//   Rosenbrock          0.085        1.95                 1.8e-3       0.055
//   Rastrigin           0            2.98                 4.1e-9       2.6e-7
//   Ackley              7.6e-15      4.3e-13              3.1e-9       3.5e-8
// (Rosenbrock's 10-D local minimum near x1 = −1 has loss ≈ 3.99; the paper's DE/best/1 lands there for some
// seeds with smaller populations.) The tests run seeds 1..6 and assert every run below `max` and the
// median of the six below `median`, both with a margin over the measurements above.
//
// The paper strategy's operators are checked from the outside (AdePaperOperators): every evaluated point is
// recorded (threads = 1, so in evaluation order), the populations are rebuilt from them, and each trial vector is
// checked against DE/best/1 on the current best and against binomial crossover's probability CR. AdePaperVsRandomSearch
// checks that the whole search beats uniform random sampling at the same budget. See tools/ade/README.md.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "platform/random.hpp"
#include "tools/ade/ade.hpp"
#include "tools/ade/test_functions.hpp"

#include <CppUTest/TestHarness.h>

using sixdof::ade::Bounds;
using sixdof::ade::Generation;
using sixdof::ade::minimize;
using sixdof::ade::Objective;
using sixdof::ade::Options;
using sixdof::ade::Result;
using sixdof::ade::Strategy;
namespace testfn = sixdof::ade::testfn;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kDim = 10;
constexpr long kBudget = 20000;
constexpr int kSeeds = 6;

Options options(Strategy s, long budget, uint64_t seed, int threads = 1) {
  Options o;
  o.strategy = s;
  o.max_evaluations = budget;
  o.seed = seed;
  o.threads = threads;
  return o;
}

struct Limits {
  double max;     // every seed below
  double median;  // median over the seeds below
};

void check_converges(Strategy s, double (*f)(const std::vector<double>&), const Bounds& b, Limits lim) {
  std::vector<double> best;
  for (uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const Result r = minimize(f, b, options(s, kBudget, seed));
    LONGS_EQUAL(kBudget, r.evaluations);
    DOUBLES_EQUAL(r.best_loss, f(r.best), 0.0);  // the reported loss is the loss of the reported point
    if (!(r.best_loss < lim.max)) {
      FAIL((std::string(sixdof::ade::to_string(s)) + " seed " + std::to_string(seed) + ": best loss " +
            std::to_string(r.best_loss))
               .c_str());
    }
    best.push_back(r.best_loss);
  }
  std::sort(best.begin(), best.end());
  const double median = 0.5 * (best[kSeeds / 2 - 1] + best[kSeeds / 2]);
  CHECK_TRUE(median < lim.median);
}

bool same(const Result& a, const Result& b) {
  if (a.best != b.best || a.best_loss != b.best_loss || a.evaluations != b.evaluations) return false;
  if (a.history.size() != b.history.size()) return false;
  for (size_t i = 0; i < a.history.size(); ++i) {
    const Generation &x = a.history[i], &y = b.history[i];
    if (x.index != y.index || x.best_loss != y.best_loss || x.mean_f != y.mean_f || x.mean_cr != y.mean_cr ||
        x.evaluations != y.evaluations || x.population != y.population)
      return false;
  }
  return true;
}

bool inside(const std::vector<double>& x, const Bounds& b) {
  if (x.size() != b.lower.size()) return false;
  for (size_t j = 0; j < x.size(); ++j) {
    if (!(x[j] >= b.lower[j] && x[j] <= b.upper[j])) return false;
  }
  return true;
}

}  // namespace

// ---- convergence on the 10-D test functions -----------------------------------------------------------------

TEST_GROUP(AdeConvergence){};

TEST(AdeConvergence, PaperSphere) {
  check_converges(Strategy::Paper, testfn::sphere, testfn::sphere_bounds(kDim), {1e-20, 1e-25});
}
TEST(AdeConvergence, LshadeSphere) {
  check_converges(Strategy::Lshade, testfn::sphere, testfn::sphere_bounds(kDim), {1e-8, 1e-12});
}
TEST(AdeConvergence, PaperRosenbrock) {
  check_converges(Strategy::Paper, testfn::rosenbrock, testfn::rosenbrock_bounds(kDim), {3.5, 1.0});
}
TEST(AdeConvergence, LshadeRosenbrock) {
  check_converges(Strategy::Lshade, testfn::rosenbrock, testfn::rosenbrock_bounds(kDim), {0.5, 0.05});
}
TEST(AdeConvergence, PaperRastrigin) {
  check_converges(Strategy::Paper, testfn::rastrigin, testfn::rastrigin_bounds(kDim), {5.0, 1.5});
}
TEST(AdeConvergence, LshadeRastrigin) {
  check_converges(Strategy::Lshade, testfn::rastrigin, testfn::rastrigin_bounds(kDim), {1e-5, 1e-7});
}
TEST(AdeConvergence, PaperAckley) {
  check_converges(Strategy::Paper, testfn::ackley, testfn::ackley_bounds(kDim), {1e-10, 1e-12});
}
TEST(AdeConvergence, LshadeAckley) {
  check_converges(Strategy::Lshade, testfn::ackley, testfn::ackley_bounds(kDim), {1e-6, 1e-7});
}

TEST(AdeConvergence, TestFunctionsAreZeroAtTheirOptimum) {
  DOUBLES_EQUAL(0.0, testfn::sphere(std::vector<double>(kDim, 0.0)), 0.0);
  DOUBLES_EQUAL(0.0, testfn::rosenbrock(std::vector<double>(kDim, 1.0)), 0.0);
  DOUBLES_EQUAL(0.0, testfn::rastrigin(std::vector<double>(kDim, 0.0)), 0.0);
  DOUBLES_EQUAL(0.0, testfn::ackley(std::vector<double>(kDim, 0.0)), 1e-15);
  // and not elsewhere
  CHECK_TRUE(testfn::rosenbrock(std::vector<double>(kDim, 0.0)) > 1.0);
  CHECK_TRUE(testfn::rastrigin(std::vector<double>(kDim, 0.5)) > 10.0);
  CHECK_TRUE(testfn::ackley(std::vector<double>(kDim, 1.0)) > 1.0);
}

// ---- reproducibility ----------------------------------------------------------------------------------------

TEST_GROUP(AdeReproducible){};

TEST(AdeReproducible, SameSeedSameResultForAnyThreadCount) {
  // An objective whose cost varies from point to point, so that the threads finish out of order.
  const Objective f = [](const std::vector<double>& x) {
    double extra = 0.0;
    const int spin = int(std::fabs(x[0]) * 50.0) % 200;
    for (int k = 0; k < spin; ++k) extra += std::sin(double(k)) * 1e-300;
    return testfn::rastrigin(x) + extra;
  };
  const Bounds b = testfn::rastrigin_bounds(6);
  for (Strategy s : {Strategy::Paper, Strategy::Lshade}) {
    const Result r1 = minimize(f, b, options(s, 3001, 42, 1));
    const Result r2 = minimize(f, b, options(s, 3001, 42, 2));
    const Result r4 = minimize(f, b, options(s, 3001, 42, 4));
    CHECK_TRUE(same(r1, r2));
    CHECK_TRUE(same(r1, r4));
    CHECK_TRUE(!r1.history.empty());
    // A different seed is a different run.
    const Result other = minimize(f, b, options(s, 3001, 43, 2));
    CHECK_TRUE(!same(r1, other));
  }
}

TEST(AdeReproducible, DefaultThreadCountGivesTheSameResult) {
  const Bounds b = testfn::ackley_bounds(4);
  const Result r1 = minimize(testfn::ackley, b, options(Strategy::Lshade, 2000, 7, 1));
  const Result r0 = minimize(testfn::ackley, b, options(Strategy::Lshade, 2000, 7, 0));
  CHECK_TRUE(same(r1, r0));
}

TEST(AdeReproducible, OnGenerationSeesTheHistory) {
  std::vector<Generation> seen;
  const Result r = minimize(testfn::sphere, testfn::sphere_bounds(5), options(Strategy::Paper, 1000, 3, 2),
                            [&](const Generation& g) { seen.push_back(g); });
  LONGS_EQUAL(long(r.history.size()), long(seen.size()));
  for (size_t i = 0; i < seen.size(); ++i) {
    LONGS_EQUAL(r.history[i].index, seen[i].index);
    LONGS_EQUAL(r.history[i].evaluations, seen[i].evaluations);
    DOUBLES_EQUAL(r.history[i].best_loss, seen[i].best_loss, 0.0);
  }
}

// ---- bounds, integers, budget, history ------------------------------------------------------------------------

TEST_GROUP(AdeContract){};

TEST(AdeContract, EveryEvaluatedPointIsInsideTheBoundsAndIntegersAreIntegral) {
  // Mixed problem: x0, x2 continuous, x1 and x3 integer; bounds deliberately not on integers and tight, so that
  // mutation often leaves them. Minimum at x0 = 2.3, x1 = 4 (nearest integer to 3.6), x2 = −1, x3 = −2.
  Bounds b;
  b.lower = {-3.0, 0.5, -1.0, -2.7};
  b.upper = {7.0, 7.7, 1.0, 2.2};
  b.integer = {false, true, false, true};
  for (Strategy s : {Strategy::Paper, Strategy::Lshade}) {
    std::atomic<long> calls{0}, outside{0}, fractional{0};
    const Objective f = [&](const std::vector<double>& x) {
      calls.fetch_add(1);
      if (!inside(x, b)) outside.fetch_add(1);
      if (x[1] != std::round(x[1]) || x[3] != std::round(x[3])) fractional.fetch_add(1);
      return (x[0] - 2.3) * (x[0] - 2.3) + (x[1] - 3.6) * (x[1] - 3.6) + (x[2] + 3.0) * (x[2] + 3.0) +
             (x[3] + 5.0) * (x[3] + 5.0);
    };
    const Result r = minimize(f, b, options(s, 4000, 5, 2));
    LONGS_EQUAL(4000, calls.load());
    LONGS_EQUAL(0, outside.load());
    LONGS_EQUAL(0, fractional.load());
    DOUBLES_EQUAL(2.3, r.best[0], 1e-6);
    DOUBLES_EQUAL(4.0, r.best[1], 0.0);
    DOUBLES_EQUAL(-1.0, r.best[2], 1e-9);  // on the lower bound
    DOUBLES_EQUAL(-2.0, r.best[3], 0.0);   // ceil of the lower bound −2.7
  }
}

TEST(AdeContract, BudgetIsSpentExactly) {
  const Bounds b = testfn::sphere_bounds(3);
  for (Strategy s : {Strategy::Paper, Strategy::Lshade}) {
    // 4: the minimum; 20 and 54: only the initial population; others: a partial last generation.
    for (long budget : {4L, 20L, 54L, 57L, 101L, 1000L, 1237L}) {
      std::atomic<long> calls{0};
      const Objective f = [&](const std::vector<double>& x) {
        calls.fetch_add(1);
        return testfn::sphere(x);
      };
      const Result r = minimize(f, b, options(s, budget, 11, 2));
      LONGS_EQUAL(budget, calls.load());
      LONGS_EQUAL(budget, r.evaluations);
      if (!r.history.empty()) LONGS_EQUAL(budget, r.history.back().evaluations);
    }
  }
}

TEST(AdeContract, ExplicitPopulationIsUsed) {
  const Bounds b = testfn::sphere_bounds(3);
  Options o = options(Strategy::Paper, 1000, 1);
  o.population = 25;
  const Result r = minimize(testfn::sphere, b, o);
  for (const Generation& g : r.history) LONGS_EQUAL(25, g.population);
  LONGS_EQUAL(25 + 25, r.history.front().evaluations);
  LONGS_EQUAL(39, long(r.history.size()));  // 25 + 39·25 = 1000
}

TEST(AdeContract, LshadePopulationShrinksLinearlyToFour) {
  const int dim = 5;
  const long budget = 6000;
  const Result r = minimize(testfn::rastrigin, testfn::rastrigin_bounds(dim), options(Strategy::Lshade, budget, 4));
  LONGS_EQUAL(18 * dim, r.history.front().population);
  for (size_t i = 1; i < r.history.size(); ++i) {
    // After each generation: NP = round(NP_init + (4 − NP_init)·nfe / max_evaluations), at least 4.
    const double nfe = double(r.history[i - 1].evaluations);
    const long planned = std::max(4L, std::lround(90.0 + (4.0 - 90.0) * nfe / double(budget)));
    LONGS_EQUAL(planned, r.history[i].population);
    CHECK_TRUE(r.history[i].population <= r.history[i - 1].population);
  }
  CHECK_TRUE(r.history.back().population >= 4);
  CHECK_TRUE(r.history.back().population <= 5);
}

TEST(AdeContract, InfeasibleRegionsAreHandled) {
  // +inf on most of the box, NaN on a slab: the run must still find the feasible minimum at the origin.
  const Objective f = [](const std::vector<double>& x) {
    if (x[0] > 1.0 || x[1] < -2.0) return kInf;
    if (x[2] > 50.0) return std::numeric_limits<double>::quiet_NaN();
    return testfn::sphere(x);
  };
  // Feasible only in a small cube (0.8 % of the box): the initial population is infeasible, so the first
  // successes improve on +inf (L-SHADE's infinite-improvement weights).
  const Objective g = [](const std::vector<double>& x) {
    for (double v : x) {
      if (std::fabs(v) > 20.0) return kInf;
    }
    return testfn::sphere(x);
  };
  for (Strategy s : {Strategy::Paper, Strategy::Lshade}) {
    const Result r = minimize(f, testfn::sphere_bounds(4), options(s, 8000, 1, 2));
    CHECK_TRUE(r.best_loss < 1e-6);
    const Result q = minimize(g, testfn::sphere_bounds(3), options(s, 8000, 1, 2));
    CHECK_TRUE(std::isinf(q.history.front().best_loss) || q.history.front().best_loss > 1.0);
    CHECK_TRUE(q.best_loss < 1e-6);
  }
}

TEST(AdeContract, AllInfeasibleReturnsInfinity) {
  const Objective f = [](const std::vector<double>&) { return kInf; };
  const Bounds b = testfn::sphere_bounds(3);
  for (Strategy s : {Strategy::Paper, Strategy::Lshade}) {
    const Result r = minimize(f, b, options(s, 500, 1, 2));
    CHECK_TRUE(std::isinf(r.best_loss));
    LONGS_EQUAL(500, r.evaluations);
    CHECK_TRUE(inside(r.best, b));
    for (const Generation& g : r.history) CHECK_TRUE(std::isinf(g.best_loss));
  }
}

TEST(AdeContract, ObjectiveExceptionsPropagate) {
  const Objective f = [](const std::vector<double>& x) {
    if (x[0] > 90.0) throw std::runtime_error("model diverged");
    return testfn::sphere(x);
  };
  for (Strategy s : {Strategy::Paper, Strategy::Lshade}) {
    CHECK_THROWS(std::runtime_error, minimize(f, testfn::sphere_bounds(3), options(s, 2000, 1, 2)));
  }
}

TEST(AdeContract, InvalidArgumentsAreRejected) {
  const Options o = options(Strategy::Lshade, 1000, 1);
  const auto f = testfn::sphere;
  CHECK_THROWS(std::invalid_argument, minimize(f, Bounds{}, o));
  CHECK_THROWS(std::invalid_argument, minimize(f, Bounds{{0.0, 0.0}, {1.0}, {}}, o));
  CHECK_THROWS(std::invalid_argument, minimize(f, Bounds{{1.0}, {0.0}, {}}, o));
  CHECK_THROWS(std::invalid_argument, minimize(f, Bounds{{0.0}, {kInf}, {}}, o));
  CHECK_THROWS(std::invalid_argument, minimize(f, Bounds{{0.2}, {0.8}, {true}}, o));  // no integer inside
  CHECK_THROWS(std::invalid_argument, minimize(f, Bounds{{0.0, 0.0}, {1.0, 1.0}, {true}}, o));
  CHECK_THROWS(std::invalid_argument, minimize(Objective{}, testfn::sphere_bounds(2), o));
  Options bad = o;
  bad.max_evaluations = 3;
  CHECK_THROWS(std::invalid_argument, minimize(f, testfn::sphere_bounds(2), bad));
  bad = o;
  bad.population = 3;
  CHECK_THROWS(std::invalid_argument, minimize(f, testfn::sphere_bounds(2), bad));
  bad = o;
  bad.threads = -1;
  CHECK_THROWS(std::invalid_argument, minimize(f, testfn::sphere_bounds(2), bad));
}

TEST(AdeContract, DegenerateDimensionStaysFixed) {
  Bounds b = testfn::sphere_bounds(3);
  b.lower[1] = b.upper[1] = 3.0;
  const Result r = minimize(testfn::sphere, b, options(Strategy::Lshade, 3000, 1));
  DOUBLES_EQUAL(3.0, r.best[1], 0.0);
  DOUBLES_EQUAL(9.0, r.best_loss, 1e-6);
}

TEST(AdeContract, StrategyNames) {
  Strategy s = Strategy::Paper;
  CHECK_TRUE(sixdof::ade::parse_strategy("lshade", &s));
  CHECK_TRUE(s == Strategy::Lshade);
  CHECK_TRUE(sixdof::ade::parse_strategy("paper", &s));
  CHECK_TRUE(s == Strategy::Paper);
  CHECK_TRUE(!sixdof::ade::parse_strategy("jade", &s));
  CHECK_TRUE(s == Strategy::Paper);
  STRCMP_EQUAL("lshade", sixdof::ade::to_string(Strategy::Lshade));
  STRCMP_EQUAL("paper", sixdof::ade::to_string(Strategy::Paper));
}

// ---- the paper strategy's operators, observed from the evaluated points ---------------------------------------
//
// With threads = 1 the objective is called in index order: the NP initial individuals, then per generation the
// NP trial vectors u_0..u_{NP−1} (one per parent x_i). Recording every call gives the whole run: the initial
// population, each generation's trials and, applying greedy selection (u_i replaces x_i if f(u_i) ≤ f(x_i)), the
// population each generation starts from. The tests below check the operators on that reconstruction; from the
// optimiser they read only the evaluated points and the F and CR reported in Result::history.

namespace {

using Point = std::vector<double>;

struct Trace {
  std::vector<Point> x;   // evaluated points, in evaluation order
  std::vector<double> f;  // their losses
};

struct Population {
  std::vector<Point> x;
  std::vector<double> f;
  int best() const { return int(std::min_element(f.begin(), f.end()) - f.begin()); }
};

// Runs the paper strategy with population np for exactly `generations` generations, recording every evaluation.
Trace trace_paper(double (*fn)(const Point&), const Bounds& b, int np, int generations, uint64_t seed, Result* out) {
  Trace t;
  const Objective recorder = [&t, fn](const Point& x) {
    const double v = fn(x);
    t.x.push_back(x);
    t.f.push_back(v);
    return v;
  };
  Options o = options(Strategy::Paper, long(np) * (generations + 1), seed, 1);
  o.population = np;
  *out = minimize(recorder, b, o);
  return t;
}

// Trial vector i of generation g (1-based) in a trace of population np.
size_t trial_index(int np, int g, int i) { return size_t(np) * size_t(g) + size_t(i); }

// The populations at the start of generations 1..generations (element g − 1), then after the last one.
std::vector<Population> replay(const Trace& t, int np, int generations) {
  std::vector<Population> pops(1);
  pops[0].x.assign(t.x.begin(), t.x.begin() + np);
  pops[0].f.assign(t.f.begin(), t.f.begin() + np);
  for (int g = 1; g <= generations; ++g) {
    Population next = pops.back();
    for (int i = 0; i < np; ++i) {
      const size_t k = trial_index(np, g, i);
      if (t.f[k] <= next.f[size_t(i)]) {
        next.x[size_t(i)] = t.x[k];
        next.f[size_t(i)] = t.f[k];
      }
    }
    pops.push_back(std::move(next));
  }
  return pops;
}

// Does trial u of parent i fit the DE/best/1 mutant  base + F·(x_r1 − x_r2)  on every gene where it differs from
// the parent, for some r1 ≠ r2, both ≠ i (Storn & Price)? A mutant gene that left the bounds is re-drawn
// uniformly inside them by the strategy, so such a gene fits whatever its value. Returns, over the pairs that fit,
// the largest number of genes equal to the mutant (to rounding); −1 if no pair fits. 0 means the trial carries
// no evidence (all its mutant genes were re-drawn). With `other`, only genes where `base` differs from `other` are
// counted as evidence: a base tried against the true one, `other`, can share genes with it (a new best that is the
// old best's trial keeps the old best's genes where its crossover took the parent's).
int fit_best1(const Point& u, const Point& parent, int i, const Point& base, const std::vector<Point>& pop, double f,
              const Bounds& b, const Point* other = nullptr) {
  int best = -1;
  const int np = int(pop.size());
  for (int r1 = 0; r1 < np; ++r1) {
    if (r1 == i) continue;
    for (int r2 = 0; r2 < np; ++r2) {
      if (r2 == i || r2 == r1) continue;
      int exact = 0;
      bool fits = true;
      for (size_t j = 0; j < u.size() && fits; ++j) {
        if (u[j] == parent[j]) continue;
        const double m = base[j] + f * (pop[size_t(r1)][j] - pop[size_t(r2)][j]);
        if (std::fabs(u[j] - m) <= 1e-12 * (1.0 + std::fabs(m))) {
          if (other == nullptr || base[j] != (*other)[j]) ++exact;
        } else if (!(m >= b.lower[j] && m <= b.upper[j])) {
          // re-drawn: fits
        } else {
          fits = false;
        }
      }
      if (fits) best = std::max(best, exact);
    }
  }
  return best;
}

}  // namespace

TEST_GROUP(AdePaperOperators){};

TEST(AdePaperOperators, MutationIsBestOneOnTheCurrentBest) {
  // 12-D sphere, NP = 20, four generations, two seeds. Every trial vector must fit x_best + F·(x_r1 − x_r2) with
  // x_best the best of the population the generation starts from and F the generation's reported F; no other
  // member of that population (nor the previous generation's best, when the best has changed) may fit as the
  // base with even one gene. With continuous genes a wrong base fits by chance with probability 0, so this
  // separates DE/best/1 from DE/rand/1, DE/current/1, a best frozen at the initial population, and a reported F
  // that is not the F used.
  // One exception: at F = 1 (the schedule's first generation) x_best + (x_r1 − x_r2) = x_r1 + (x_best − x_r2),
  // so r1 fits as the base too; the wrong-base check is made only in the generations with F ≠ 1.
  const int np = 20, dim = 12, generations = 4;
  const Bounds b = testfn::sphere_bounds(dim);
  int best_changes = 0, separable = 0;
  for (uint64_t seed : {1u, 2u}) {
    Result r;
    const Trace t = trace_paper(testfn::sphere, b, np, generations, seed, &r);
    LONGS_EQUAL(np * (generations + 1), long(t.x.size()));
    LONGS_EQUAL(generations, long(r.history.size()));
    const std::vector<Population> pops = replay(t, np, generations);
    Point previous_best = pops[0].x[size_t(pops[0].best())];
    for (int g = 1; g <= generations; ++g) {
      const Population& p = pops[size_t(g - 1)];
      const int ib = p.best();
      const Point& xb = p.x[size_t(ib)];
      const double f = r.history[size_t(g - 1)].mean_f;
      const bool check_others = f != 1.0;
      if (check_others) ++separable;
      const bool changed = xb != previous_best;
      if (changed && check_others) ++best_changes;
      int informative = 0;
      for (int i = 0; i < np; ++i) {
        const Point& u = t.x[trial_index(np, g, i)];
        const Point& parent = p.x[size_t(i)];
        const int exact = fit_best1(u, parent, i, xb, p.x, f, b);
        if (exact < 0) {
          FAIL(("seed " + std::to_string(seed) + " generation " + std::to_string(g) + " trial " + std::to_string(i) +
                " does not fit x_best + F(x_r1 - x_r2)")
                   .c_str());
        }
        if (exact > 0) ++informative;
        if (!check_others) continue;
        for (int k = 0; k < np; ++k) {
          if (k != ib) CHECK_TRUE(fit_best1(u, parent, i, p.x[size_t(k)], p.x, f, b, &xb) <= 0);
        }
        if (changed) CHECK_TRUE(fit_best1(u, parent, i, previous_best, p.x, f, b, &xb) <= 0);
      }
      // Most trials carry evidence (measured: 17 and 19 of 20 in generation 1, 20 of
      // 20 after); a trial whose mutant genes all left the bounds carries none.
      CHECK_TRUE(informative >= 14);
      previous_best = xb;
    }
  }
  LONGS_EQUAL(6, separable);  // generations 2..4 of both seeds: F = 0.76, 0.63, 0.55
  // The best individual changed at the start of some of those generations (measured: 5 of 6), so a base
  // frozen at an earlier best would have been caught.
  CHECK_TRUE(best_changes >= 2);
}

TEST(AdePaperOperators, BinomialCrossoverTakesTheMutantGeneWithProbabilityCr) {
  // Gene j of trial u_i is the mutant's if rand_j < CR or j = j_rand (one forced gene per trial), else the parent's.
  // So the number of genes where u_i differs from its parent x_i is M_i = 1 + Binomial(D − 1, CR) (a mutant gene
  // equals the parent's with probability 0, and a gene re-drawn after leaving the bounds came from the mutant), and
  //   p̂ = Σ (M_i − 1) / (n·(D − 1))   over n trials
  // estimates CR without bias, with standard deviation σ = √(CR(1 − CR) / (n·(D − 1))). We assert |p̂ − CR| ≤ 5σ,
  // M_i ≥ 1 for every trial (the forced gene), and the sample variance of M_i − 1 within 25 % of the binomial
  // (D − 1)·CR·(1 − CR) (its standard error is ≈ 4 % here), which a fixed number of crossed genes would fail.
  //
  // Fixing CR: with a budget of exactly two generations (G = 2) the paper strategy's schedule CR = 0.1 + 0.8·(g − 1)/
  // (G − 1) gives CR = 0.1 in generation 1 and 0.9 in generation 2, the two values to test, so the test needs no
  // option for a fixed CR and the production code has no test-only knob; the reported mean_cr is checked to be those
  // values first.
  // Measured (10 seeds, NP = 100, D = 30, n·(D − 1) = 29,000 genes per CR, σ = 0.0018): p̂ = 0.1009 (z = +0.5) at
  // CR = 0.1 and 0.9017 (z = +1.0) at CR = 0.9; sample variance 2.51 and 2.74 against 2.61. With the comparison
  // inverted in ade.cpp (mutant gene when rand > CR, the paper's literal wording) p̂ = 0.899 at CR = 0.1, z = 453:
  // the test fails there (checked locally, then reverted); "always the mutant" and "no forced j_rand" fail too.
  const int np = 100, dim = 30, generations = 2;
  const Bounds b = testfn::sphere_bounds(dim);
  long crossed[generations] = {}, trials[generations] = {};
  double sum_sq[generations] = {}, cr[generations] = {};
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    Result r;
    const Trace t = trace_paper(testfn::sphere, b, np, generations, seed, &r);
    LONGS_EQUAL(generations, long(r.history.size()));
    const std::vector<Population> pops = replay(t, np, generations);
    for (int g = 1; g <= generations; ++g) {
      const size_t k = size_t(g - 1);
      cr[k] = r.history[k].mean_cr;
      DOUBLES_EQUAL(g == 1 ? 0.1 : 0.9, cr[k], 1e-15);
      for (int i = 0; i < np; ++i) {
        const Point& u = t.x[trial_index(np, g, i)];
        const Point& parent = pops[k].x[size_t(i)];
        long m = 0;
        for (int j = 0; j < dim; ++j) m += u[size_t(j)] != parent[size_t(j)] ? 1 : 0;
        CHECK_TRUE(m >= 1);
        crossed[k] += m - 1;
        sum_sq[k] += double(m - 1) * double(m - 1);
        ++trials[k];
      }
    }
  }
  for (size_t k = 0; k < size_t(generations); ++k) {
    const double genes = double(trials[k]) * double(dim - 1);
    const double p_hat = double(crossed[k]) / genes;
    const double sigma = std::sqrt(cr[k] * (1.0 - cr[k]) / genes);
    const double mean = double(crossed[k]) / double(trials[k]);
    const double var = (sum_sq[k] - double(trials[k]) * mean * mean) / double(trials[k] - 1);
    const double var_expected = double(dim - 1) * cr[k] * (1.0 - cr[k]);
    CHECK_TRUE(std::fabs(p_hat - cr[k]) <= 5.0 * sigma);
    CHECK_TRUE(std::fabs(var / var_expected - 1.0) <= 0.25);
  }
}

// ---- the paper strategy against pure random search ------------------------------------------------------------

namespace {

// Best loss of `budget` points drawn uniformly from the bounds (the paper strategy's initial distribution).
double random_search(double (*fn)(const Point&), const Bounds& b, long budget, uint64_t seed) {
  sixdof::Rng rng(seed);
  Point x(b.lower.size());
  double best = kInf;
  for (long k = 0; k < budget; ++k) {
    for (size_t j = 0; j < x.size(); ++j) x[j] = rng.uniform(b.lower[j], b.upper[j]);
    best = std::min(best, fn(x));
  }
  return best;
}

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Paper strategy (default population 40) and random search, both with exactly `budget` evaluations, seeds 1..7
// (random search on its own seeds). Asserts the paper's median best loss is below the random search's divided by
// `factor`, and its worst run below random search's best run.
void check_beats_random_search(double (*fn)(const Point&), const Bounds& b, long budget, double factor) {
  std::vector<double> paper, random;
  for (uint64_t seed = 1; seed <= 7; ++seed) {
    std::atomic<long> calls{0};
    const Objective counted = [&](const Point& x) {
      calls.fetch_add(1);
      return fn(x);
    };
    paper.push_back(minimize(counted, b, options(Strategy::Paper, budget, seed)).best_loss);
    LONGS_EQUAL(budget, calls.load());
    random.push_back(random_search(fn, b, budget, 0x7a5d0000u + seed));
  }
  const double pm = median_of(paper), rm = median_of(random);
  CHECK_TRUE(pm * factor < rm);
  CHECK_TRUE(*std::max_element(paper.begin(), paper.end()) < *std::min_element(random.begin(), random.end()));
}

}  // namespace

// Measured, 10-D, 5000 evaluations, seeds 1..7 (RelWithDebInfo, x86-64; deterministic runs):
//                 paper: median   worst      random search: median   best     ratio of medians
//   Rastrigin            25.8      28.6                       75.4     71.2      2.9
//   Rosenbrock            6.15      7.70                      1.44e4   1.08e4    2.3e3
// (30 seeds: Rastrigin paper median 24.4, worst 32.4; random search median 76.7, best 65.0.) Asserted: ratio of
// medians > 2 (Rastrigin) and > 100 (Rosenbrock), and the paper's worst run below random search's best run. With
// greedy selection inverted (the worse point survives) both fail; with the crossover comparison inverted both still
// pass (Rastrigin median 9.5: the inverted CR ramp happens to suit Rastrigin at this budget), so this test is about
// the search as a whole and the crossover has its own test above.
TEST_GROUP(AdePaperVsRandomSearch){};

TEST(AdePaperVsRandomSearch, Rastrigin10dBudget5000) {
  check_beats_random_search(testfn::rastrigin, testfn::rastrigin_bounds(kDim), 5000, 2.0);
}

TEST(AdePaperVsRandomSearch, Rosenbrock10dBudget5000) {
  check_beats_random_search(testfn::rosenbrock, testfn::rosenbrock_bounds(kDim), 5000, 100.0);
}
