// Adaptive differential evolution: the paper's ADE and L-SHADE (see ade.hpp).
//
// ---------------------------------------------------------------------------------------------------------
// Strategy::Paper — the paper's ADE (Wang, Gu, Lu et al., DESIGN.md §9)
//   Mutation      DE/best/1: v = x_best + F·(x_r1 − x_r2), r1 ≠ r2 ≠ i drawn uniformly from the population,
//                 x_best the best individual at the start of the generation.
//   Crossover     binomial: u_j = v_j if rand_j < CR or j = j_rand, else x_j (one uniform number per
//                 dimension, plus one forced dimension j_rand); see "Departures" below.
//   Selection     greedy one-to-one: the trial replaces its parent if f(u) ≤ f(x).
//   Initialisation uniform inside the bounds (integer dimensions: uniform over the integers in the bounds).
//   Population    max(20, 4·D) by default. Storn & Price's NP = 10·D was measured too slow for the budgets
//                 of the tuning (10³–10⁴·D evaluations): on the 10-D test functions, 20,000 evaluations,
//                 median best loss over 25 seeds (11 for NP = 100) for NP = 20 / 40 / 50 / 100 (= 10·D):
//                   sphere 6e-41 / 3e-32 / 2e-30 / 1e-16, Rosenbrock 1.65 / 0.055 / 0.32 / 1.6,
//                   Rastrigin 0 / 0 / 1.0 / 12.4, Ackley 8e-15 / 8e-15 / 1.5e-14 / 4.5e-9;
//                 NP = 4·D is the best compromise there and at 10,000 and 50,000 evaluations.
//   Adaptation    the paper does not publish its law. We use the adaptive mutation operator that is the
//                 usual "ADE" of the adaptive-DE literature,
//                     λ = exp(1 − G / (G + 1 − g)),   F = F0 · 2^λ,   F0 = 0.5,
//                 g = 1..G the generation, G the generation budget, so F falls from 2·F0 = 1.0 in the
//                 first generation to ≈ F0 = 0.5 in the last (large steps to explore first, small ones to
//                 converge later). The operator is commonly attributed to Wu Lianghong, Wang Yaonan et al.,
//                 "Differential evolution algorithm with adaptive second mutation", Control and Decision
//                 21(8), 2006 (in Chinese), and is reused in many later "ADE" papers.
//                 CR rises linearly over the run, CR = 0.1 + 0.8·(g − 1)/(G − 1): low CR (nearly
//                 coordinate-wise moves) early, high CR (rotation-invariant moves) late — the linearly
//                 increasing crossover rate used alongside that operator in the same literature.
//                 G = ceil((max_evaluations − NP) / NP), the number of generations the budget allows.
//   Bounds        a trial component outside its bounds is re-drawn uniformly inside them (the classic DE
//                 repair; reflection would pile points at the bounds).
//
//   Departures from the paper's text (also in tools/ade/README.md)
//   1. Crossover direction. The paper's crossover sentence (a random number per dimension compared with CR)
//      reads as keeping the mutant gene when the random number is GREATER than CR. Taken literally, CR would be
//      the probability of keeping the parent's gene, which contradicts the paper's own statement that CR is
//      the crossover probability and the binomial crossover of standard DE (Storn & Price, "Differential
//      evolution — a simple and efficient heuristic for global optimization over continuous spaces", J. Global
//      Optimization 11, 1997), where the mutant gene is taken when rand_j ≤ CR or j = j_rand. The code uses the
//      standard crossover (rand_j < CR: rand_j is uniform on [0, 1), so the probability is exactly CR).
//      Measured with a locally patched copy (the literal reading is not an option of the code), 10-D, default
//      NP = 40, 20,000 evaluations, median best loss over 11 seeds, standard / literal: sphere 7e-31 / 1e-27,
//      Rosenbrock 0.055 / 2.5, Rastrigin 0 / 5.0, Ackley 8e-15 / 1.5e-14. At 5,000 evaluations the literal
//      reading is better on Rastrigin (median 9.5 against 25.8, seeds 1..7): the choice rests on the
//      definition of CR, not on these numbers.
//   2. Adaptation law. The paper adapts F and CR but publishes no rule; the schedule above (F from 1.0 down to
//      ≈ 0.5, CR linearly from 0.1 to 0.9) is our choice from the adaptive-DE literature, on the explore-then-
//      converge argument given there. It was not selected by a measurement against other laws (the
//      measurement above is of the population size). For reference only, a fixed F = 0.5, CR = 0.9 (Storn &
//      Price's usual setting; locally patched copy, same setting as in 1.) stagnates with DE/best/1 at NP = 40:
//      median sphere 17.5, Rosenbrock 85, Rastrigin 15.9, Ackley 3.0.
//
// Strategy::Lshade — R. Tanabe, A. Fukunaga, "Improving the search performance of SHADE using linear
// population size reduction", IEEE CEC 2014 (SHADE: same authors, CEC 2013).
//   Memories      M_F, M_CR with H = 6 entries, all 0.5 at the start, written round-robin.
//   Parameters    per individual: r uniform in 1..H; CR_i = 0 if M_CR,r is the terminal value ⊥, else
//                 N(M_CR,r, 0.1) clipped to [0, 1]; F_i = Cauchy(M_F,r, 0.1) (inverse CDF
//                 M + 0.1·tan(π(u − ½))), re-drawn while ≤ 0, truncated to 1.
//   Mutation      current-to-pbest/1: v = x_i + F_i·(x_pbest − x_i) + F_i·(x_r1 − x̃_r2), x_pbest uniform
//                 among the max(2, round(p·NP)) best (p = 0.11), r1 ∈ P \ {i}, x̃_r2 ∈ P ∪ A, ≠ i, r1.
//   Crossover     binomial as above, with CR_i.
//   Bounds        a component below (above) its bound becomes the midpoint of the parent's component and
//                 the violated bound.
//   Selection     the trial replaces its parent if f(u) ≤ f(x); if f(u) < f(x) strictly, F_i, CR_i and
//                 Δ = f(x) − f(u) are recorded and the parent goes to the archive A.
//   Archive       |A| ≤ round(2.6·NP); when full, a random member is replaced; when NP shrinks, random
//                 members are deleted down to the new size.
//   Memory update if any success: weights w_k = Δ_k / ΣΔ; M_F,k = Σ w F² / Σ w F (weighted Lehmer mean);
//                 M_CR,k = Σ w CR (weighted arithmetic mean, as in SHADE; the published L-SHADE code uses a
//                 weighted Lehmer mean for CR too), or ⊥ if M_CR,k is ⊥ or max(S_CR) = 0 (a terminal
//                 slot stays terminal). If some Δ are +inf (a feasible trial replacing an infeasible parent)
//                 the weights are the limit: equal among the infinite Δ, zero for the finite ones.
//   Population    NP(nfe) = round(NP_init + (4 − NP_init)·nfe / max_evaluations) after every generation,
//                 NP_init = 18·D; the worst individuals are removed.
//
// Common
//   The generation is synchronous: all trial vectors (and all random numbers) are produced in the calling
//   thread, then evaluated in parallel, then selected in index order. Ties in a sort (pbest, removal) are
//   broken by index, so the run is the same with every standard library. NaN losses count as +inf.
// ---------------------------------------------------------------------------------------------------------
#include "tools/ade/ade.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <limits>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <thread>
#include <utility>

#include "platform/random.hpp"

namespace sixdof::ade {

const char* to_string(Strategy s) {
  switch (s) {
    case Strategy::Paper:
      return "paper";
    case Strategy::Lshade:
      return "lshade";
  }
  return "?";
}

bool parse_strategy(const std::string& text, Strategy* out) {
  if (text == "paper") {
    *out = Strategy::Paper;
    return true;
  }
  if (text == "lshade" || text == "l-shade") {
    *out = Strategy::Lshade;
    return true;
  }
  return false;
}

namespace {

constexpr int kMinPopulation = 4;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

using Point = std::vector<double>;

// ---- bounds -----------------------------------------------------------------------------------------------

struct Box {
  int dim = 0;
  std::vector<double> lo, hi;
  std::vector<char> is_int;
  std::vector<double> int_lo, int_hi;  // ceil(lo), floor(hi) for integer dimensions

  bool integer(int j) const { return is_int[size_t(j)] != 0; }

  // Rounds the integer dimensions (and clamps every dimension, a no-op unless floating-point rounding
  // pushed a value a hair outside).
  void finish(Point& x) const {
    for (int j = 0; j < dim; ++j) {
      const size_t k = size_t(j);
      if (is_int[k]) {
        x[k] = std::min(int_hi[k], std::max(int_lo[k], std::round(x[k])));
      } else {
        x[k] = std::min(hi[k], std::max(lo[k], x[k]));
      }
    }
  }
};

Box make_box(const Bounds& b) {
  if (b.lower.empty()) throw std::invalid_argument("ade: bounds have no dimension");
  if (b.lower.size() != b.upper.size()) throw std::invalid_argument("ade: lower and upper bounds differ in size");
  if (!b.integer.empty() && b.integer.size() != b.lower.size()) {
    throw std::invalid_argument("ade: integer flags must be empty or one per dimension");
  }
  Box box;
  box.dim = int(b.lower.size());
  box.lo = b.lower;
  box.hi = b.upper;
  box.is_int.assign(b.lower.size(), 0);
  box.int_lo.assign(b.lower.size(), 0.0);
  box.int_hi.assign(b.lower.size(), 0.0);
  for (size_t j = 0; j < b.lower.size(); ++j) {
    if (!std::isfinite(b.lower[j]) || !std::isfinite(b.upper[j])) {
      throw std::invalid_argument("ade: bound of dimension " + std::to_string(j) + " is not finite");
    }
    if (b.lower[j] > b.upper[j]) {
      throw std::invalid_argument("ade: lower > upper in dimension " + std::to_string(j));
    }
    if (!b.integer.empty() && b.integer[j]) {
      box.is_int[j] = 1;
      box.int_lo[j] = std::ceil(b.lower[j]);
      box.int_hi[j] = std::floor(b.upper[j]);
      if (box.int_lo[j] > box.int_hi[j]) {
        throw std::invalid_argument("ade: integer dimension " + std::to_string(j) + " has no integer in its bounds");
      }
    }
  }
  return box;
}

// ---- random numbers (all drawn in the calling thread) -----------------------------------------------------

class Random {
 public:
  explicit Random(uint64_t seed) : rng_(seed) {}
  double uniform() { return rng_.uniform(); }
  double uniform(double lo, double hi) { return rng_.uniform(lo, hi); }
  double normal(double mean, double sigma) { return mean + sigma * rng_.normal(); }
  /// Cauchy(location, scale) by the inverse CDF.
  double cauchy(double location, double scale) { return location + scale * std::tan(kPi * (rng_.uniform() - 0.5)); }
  /// Uniform integer in [0, n), n > 0 (modulo bias < n / 2^64, negligible).
  int index(int n) { return int(rng_.next() % uint64_t(n)); }

 private:
  Rng rng_;
};

// ---- parallel evaluation ----------------------------------------------------------------------------------

// Evaluates a batch of points with a fixed set of worker threads plus the calling thread, which take
// indices from a shared counter. Results land at their index, so their order never depends on timing.
class Evaluator {
 public:
  Evaluator(const Objective& f, int threads) : f_(f) {
    for (int t = 1; t < threads; ++t) workers_.emplace_back([this] { work(); });
  }
  ~Evaluator() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    start_.notify_all();
    for (auto& w : workers_) w.join();
  }
  Evaluator(const Evaluator&) = delete;
  Evaluator& operator=(const Evaluator&) = delete;

  /// loss[i] = f(points[i]) for i < n. Rethrows the exception of the lowest failing index, if any.
  void run(const std::vector<Point>& points, std::vector<double>& loss, size_t n) {
    points_ = &points;
    loss_ = &loss;
    n_ = n;
    next_.store(0);
    error_ = nullptr;
    error_index_ = n;
    if (!workers_.empty() && n > 1) {
      {
        std::lock_guard<std::mutex> lock(m_);
        busy_ = workers_.size();
        ++epoch_;
      }
      start_.notify_all();
      drain();
      std::unique_lock<std::mutex> lock(m_);
      done_.wait(lock, [this] { return busy_ == 0; });
    } else {
      drain();
    }
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void work() {
    uint64_t seen = 0;
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(m_);
        start_.wait(lock, [&] { return stop_ || epoch_ != seen; });
        if (stop_) return;
        seen = epoch_;
      }
      drain();
      std::lock_guard<std::mutex> lock(m_);
      if (--busy_ == 0) done_.notify_one();
    }
  }

  void drain() {
    for (size_t i = next_.fetch_add(1); i < n_; i = next_.fetch_add(1)) {
      try {
        const double v = f_((*points_)[i]);
        (*loss_)[i] = std::isnan(v) ? kInf : v;
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_m_);
        if (i < error_index_) {
          error_index_ = i;
          error_ = std::current_exception();
        }
      }
    }
  }

  const Objective& f_;
  std::vector<std::thread> workers_;
  std::mutex m_;
  std::condition_variable start_, done_;
  uint64_t epoch_ = 0;
  size_t busy_ = 0;
  bool stop_ = false;

  const std::vector<Point>* points_ = nullptr;
  std::vector<double>* loss_ = nullptr;
  size_t n_ = 0;
  std::atomic<size_t> next_{0};

  std::mutex error_m_;
  std::exception_ptr error_;
  size_t error_index_ = 0;
};

// ---- shared state of one run ------------------------------------------------------------------------------

struct Run {
  const Box& box;
  Random& rnd;
  Evaluator& eval;
  long budget;
  const std::function<void(const Generation&)>& on_generation;

  std::vector<Point> pop;
  std::vector<double> loss;
  long nfe = 0;
  Point best;
  double best_loss = kInf;
  std::vector<Generation> history;

  void initialise(int np) {
    pop.assign(size_t(np), Point(size_t(box.dim)));
    loss.assign(size_t(np), kInf);
    for (auto& x : pop) {
      for (int j = 0; j < box.dim; ++j) {
        const size_t k = size_t(j);
        // Integer dimensions: uniform over the integers, each with the same probability.
        x[k] =
            box.integer(j) ? rnd.uniform(box.int_lo[k] - 0.5, box.int_hi[k] + 0.5) : rnd.uniform(box.lo[k], box.hi[k]);
      }
      box.finish(x);
    }
    eval.run(pop, loss, pop.size());
    nfe += np;
    best = pop[0];
    best_loss = loss[0];
    note_best(pop, loss, pop.size());
  }

  void note_best(const std::vector<Point>& xs, const std::vector<double>& ls, size_t n) {
    for (size_t i = 0; i < n; ++i) {
      if (ls[i] < best_loss) {
        best_loss = ls[i];
        best = xs[i];
      }
    }
  }

  void record(int index, double mean_f, double mean_cr, int np) {
    history.push_back(Generation{index, best_loss, mean_f, mean_cr, nfe, np});
    if (on_generation) on_generation(history.back());
  }

  /// Indices of the population sorted by loss, ties by index.
  std::vector<int> ranking() const {
    std::vector<int> order(pop.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [this](int a, int b) {
      const double la = loss[size_t(a)], lb = loss[size_t(b)];
      return la < lb || (la == lb && a < b);
    });
    return order;
  }

  /// Binomial crossover of mutant v with parent x into v (in place).
  void crossover(Point& v, const Point& x, double cr) {
    const int jrand = rnd.index(box.dim);
    for (int j = 0; j < box.dim; ++j) {
      const bool take = rnd.uniform() < cr || j == jrand;
      if (!take) v[size_t(j)] = x[size_t(j)];
    }
  }
};

// Draws an index in [0, n) different from the `k` excluded ones (rejection).
int draw_excluding(Random& rnd, int n, int a, int b = -1) {
  for (;;) {
    const int r = rnd.index(n);
    if (r != a && r != b) return r;
  }
}

// ---- the paper's ADE --------------------------------------------------------------------------------------

void run_paper(Run& run, int np) {
  const Box& box = run.box;
  run.initialise(np);
  const long remaining = run.budget - run.nfe;
  const long total_generations = (remaining + np - 1) / np;
  const double big_g = double(total_generations);
  std::vector<Point> trial(size_t(np), Point(size_t(box.dim)));
  std::vector<double> trial_loss(size_t(np), kInf);

  for (long g = 1; g <= total_generations; ++g) {
    const size_t n = size_t(std::min<long>(np, run.budget - run.nfe));
    // Adaptive mutation operator (see the file comment) and the linear CR schedule.
    const double lambda = std::exp(1.0 - big_g / (big_g + 1.0 - double(g)));
    const double f = 0.5 * std::pow(2.0, lambda);
    const double cr = total_generations > 1 ? 0.1 + 0.8 * double(g - 1) / double(total_generations - 1) : 0.9;

    int ibest = 0;
    for (int i = 1; i < np; ++i) {
      if (run.loss[size_t(i)] < run.loss[size_t(ibest)]) ibest = i;
    }
    const Point& xb = run.pop[size_t(ibest)];
    for (size_t i = 0; i < n; ++i) {
      const int r1 = draw_excluding(run.rnd, np, int(i));
      const int r2 = draw_excluding(run.rnd, np, int(i), r1);
      const Point& x1 = run.pop[size_t(r1)];
      const Point& x2 = run.pop[size_t(r2)];
      Point& u = trial[i];
      for (int j = 0; j < box.dim; ++j) u[size_t(j)] = xb[size_t(j)] + f * (x1[size_t(j)] - x2[size_t(j)]);
      run.crossover(u, run.pop[i], cr);
      for (int j = 0; j < box.dim; ++j) {
        const size_t k = size_t(j);
        if (u[k] < box.lo[k] || u[k] > box.hi[k]) u[k] = run.rnd.uniform(box.lo[k], box.hi[k]);
      }
      box.finish(u);
    }
    run.eval.run(trial, trial_loss, n);
    run.nfe += long(n);
    run.note_best(trial, trial_loss, n);
    for (size_t i = 0; i < n; ++i) {
      if (trial_loss[i] <= run.loss[i]) {
        std::swap(run.pop[i], trial[i]);
        run.loss[i] = trial_loss[i];
      }
    }
    run.record(int(g), f, cr, np);
  }
}

// ---- L-SHADE ----------------------------------------------------------------------------------------------

void run_lshade(Run& run, int np_init) {
  constexpr int kH = 6;
  constexpr double kP = 0.11;
  constexpr double kArchiveRate = 2.6;
  const Box& box = run.box;
  Random& rnd = run.rnd;

  run.initialise(np_init);
  int np = np_init;
  size_t archive_cap = size_t(std::lround(kArchiveRate * np));
  std::vector<Point> archive;

  double m_f[kH], m_cr[kH];
  bool cr_terminal[kH];
  for (int k = 0; k < kH; ++k) {
    m_f[k] = 0.5;
    m_cr[k] = 0.5;
    cr_terminal[k] = false;
  }
  int k_mem = 0;

  std::vector<Point> trial(size_t(np), Point(size_t(box.dim)));
  std::vector<double> trial_loss(size_t(np), kInf);
  std::vector<double> f_used(static_cast<size_t>(np)), cr_used(static_cast<size_t>(np));
  std::vector<double> s_f, s_cr, s_delta;

  for (int g = 1; run.nfe < run.budget; ++g) {
    const size_t n = size_t(std::min<long>(np, run.budget - run.nfe));
    const std::vector<int> order = run.ranking();
    const int p_count = std::max(2, int(std::lround(kP * np)));
    const int pool = np + int(archive.size());
    double sum_f = 0.0, sum_cr = 0.0;

    for (size_t i = 0; i < n; ++i) {
      const int r = rnd.index(kH);
      double cr = cr_terminal[r] ? 0.0 : std::min(1.0, std::max(0.0, rnd.normal(m_cr[r], 0.1)));
      double f;
      do {
        f = rnd.cauchy(m_f[r], 0.1);
      } while (!(f > 0.0));
      f = std::min(f, 1.0);
      f_used[i] = f;
      cr_used[i] = cr;
      sum_f += f;
      sum_cr += cr;

      const Point& x = run.pop[i];
      const Point& xp = run.pop[size_t(order[size_t(rnd.index(p_count))])];
      const int r1 = draw_excluding(rnd, np, int(i));
      const int r2 = draw_excluding(rnd, pool, int(i), r1);
      const Point& x1 = run.pop[size_t(r1)];
      const Point& x2 = r2 < np ? run.pop[size_t(r2)] : archive[size_t(r2 - np)];
      Point& u = trial[i];
      for (int j = 0; j < box.dim; ++j) {
        const size_t k = size_t(j);
        u[k] = x[k] + f * (xp[k] - x[k]) + f * (x1[k] - x2[k]);
      }
      run.crossover(u, x, cr);
      for (int j = 0; j < box.dim; ++j) {
        const size_t k = size_t(j);
        if (u[k] < box.lo[k]) u[k] = 0.5 * (box.lo[k] + x[k]);
        if (u[k] > box.hi[k]) u[k] = 0.5 * (box.hi[k] + x[k]);
      }
      box.finish(u);
    }

    run.eval.run(trial, trial_loss, n);
    run.nfe += long(n);
    run.note_best(trial, trial_loss, n);

    s_f.clear();
    s_cr.clear();
    s_delta.clear();
    for (size_t i = 0; i < n; ++i) {
      if (trial_loss[i] < run.loss[i]) {
        s_f.push_back(f_used[i]);
        s_cr.push_back(cr_used[i]);
        s_delta.push_back(run.loss[i] - trial_loss[i]);  // > 0, possibly +inf
        if (archive_cap > 0) {
          if (archive.size() < archive_cap) {
            archive.push_back(run.pop[i]);
          } else {
            archive[size_t(rnd.index(int(archive.size())))] = run.pop[i];
          }
        }
      }
      if (trial_loss[i] <= run.loss[i]) {
        std::swap(run.pop[i], trial[i]);
        run.loss[i] = trial_loss[i];
      }
    }

    if (!s_f.empty()) {
      // Weights w = Δ / ΣΔ, computed relative to max Δ so that large (or infinite) Δ cannot overflow.
      const double dmax = *std::max_element(s_delta.begin(), s_delta.end());
      std::vector<double> w(s_delta.size());
      for (size_t s = 0; s < w.size(); ++s) {
        w[s] = std::isinf(dmax) ? (std::isinf(s_delta[s]) ? 1.0 : 0.0) : s_delta[s] / dmax;
      }
      const double wsum = std::accumulate(w.begin(), w.end(), 0.0);
      double num_f = 0.0, den_f = 0.0, mean_cr = 0.0, max_cr = 0.0;
      for (size_t s = 0; s < w.size(); ++s) {
        const double ws = w[s] / wsum;
        num_f += ws * s_f[s] * s_f[s];
        den_f += ws * s_f[s];
        mean_cr += ws * s_cr[s];
        max_cr = std::max(max_cr, s_cr[s]);
      }
      m_f[k_mem] = num_f / den_f;
      if (cr_terminal[k_mem] || max_cr == 0.0) {
        cr_terminal[k_mem] = true;
      } else {
        m_cr[k_mem] = mean_cr;
      }
      k_mem = (k_mem + 1) % kH;
    }

    run.record(g, sum_f / double(n), sum_cr / double(n), np);

    // Linear population size reduction.
    const double planned = double(np_init) + double(kMinPopulation - np_init) * double(run.nfe) / double(run.budget);
    const int np_next = std::max(kMinPopulation, int(std::lround(planned)));
    if (np_next < np) {
      const std::vector<int> rank = run.ranking();
      std::vector<char> keep(size_t(np), 0);
      for (int r = 0; r < np_next; ++r) keep[size_t(rank[size_t(r)])] = 1;
      size_t w = 0;
      for (size_t i = 0; i < size_t(np); ++i) {
        if (!keep[i]) continue;
        if (w != i) {
          std::swap(run.pop[w], run.pop[i]);
          run.loss[w] = run.loss[i];
        }
        ++w;
      }
      np = np_next;
      run.pop.resize(size_t(np));
      run.loss.resize(size_t(np));
      archive_cap = size_t(std::lround(kArchiveRate * np));
      while (archive.size() > archive_cap) {
        const size_t victim = size_t(rnd.index(int(archive.size())));
        std::swap(archive[victim], archive.back());
        archive.pop_back();
      }
    }
  }
}

}  // namespace

Result minimize(const Objective& objective, const Bounds& bounds, const Options& options,
                const std::function<void(const Generation&)>& on_generation) {
  if (!objective) throw std::invalid_argument("ade: empty objective");
  const Box box = make_box(bounds);
  if (options.max_evaluations < kMinPopulation) {
    throw std::invalid_argument("ade: max_evaluations must be at least " + std::to_string(kMinPopulation));
  }
  if (options.population < 0 || (options.population > 0 && options.population < kMinPopulation)) {
    throw std::invalid_argument("ade: population must be 0 (default) or at least " + std::to_string(kMinPopulation));
  }
  if (options.threads < 0) throw std::invalid_argument("ade: threads must be >= 0");

  long np = options.population;
  if (np == 0) np = options.strategy == Strategy::Paper ? std::max(20L, 4L * box.dim) : 18L * box.dim;
  np = std::max<long>(kMinPopulation, std::min(np, options.max_evaluations));

  int threads = options.threads;
  if (threads == 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
  threads = int(std::min<long>(threads, np));

  Random rnd(options.seed);
  Evaluator eval(objective, threads);
  Run run{box, rnd, eval, options.max_evaluations, on_generation, {}, {}, 0, {}, kInf, {}};
  if (options.strategy == Strategy::Paper) {
    run_paper(run, int(np));
  } else {
    run_lshade(run, int(np));
  }
  return Result{std::move(run.best), run.best_loss, run.nfe, std::move(run.history)};
}

}  // namespace sixdof::ade
