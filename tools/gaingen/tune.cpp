#include "tools/gaingen/tune.hpp"

#include <cctype>
#include <cstdio>
#include <chrono>
#include <cmath>
#include <limits>

#include "tools/common/toml_reader.hpp"
#include "tools/sim/summary.hpp"

namespace sixdof {
namespace {

const char* kWeightNames[5] = {"P1", "P2", "Q1", "Q2", "R"};

/// "a::b_2::c": identifiers (letter or '_' first, then letters, digits, '_') joined by "::".
/// A C++17 keyword (alternative tokens included): not a namespace's name.
bool is_keyword(const std::string& w) {
  static const char* const kKeywords[] = {
      "alignas", "alignof", "and", "and_eq", "asm", "auto", "bitand", "bitor", "bool", "break", "case", "catch",
      "char", "char16_t", "char32_t", "class", "compl", "const", "constexpr", "const_cast", "continue", "decltype",
      "default", "delete", "do", "double", "dynamic_cast", "else", "enum", "explicit", "export", "extern", "false",
      "float", "for", "friend", "goto", "if", "inline", "int", "long", "mutable", "namespace", "new", "noexcept",
      "not", "not_eq", "nullptr", "operator", "or", "or_eq", "private", "protected", "public", "register",
      "reinterpret_cast", "return", "short", "signed", "sizeof", "static", "static_assert", "static_cast", "struct",
      "switch", "template", "this", "thread_local", "throw", "true", "try", "typedef", "typeid", "typename",
      "union", "unsigned", "using", "virtual", "void", "volatile", "wchar_t", "while", "xor", "xor_eq"};
  for (const char* k : kKeywords) {
    if (w == k) return true;
  }
  return false;
}

/// C++ identifiers joined by "::", none a keyword or a name reserved to the implementation (a double
/// underscore, or an underscore and a capital at the start): a namespace the header can open.
bool is_namespace_name(const std::string& s) {
  size_t i = 0;
  while (true) {
    const size_t start = i;
    while (i < s.size() && (std::isalnum(static_cast<unsigned char>(s[i])) || s[i] == '_')) ++i;
    if (i == start || std::isdigit(static_cast<unsigned char>(s[start]))) return false;
    const std::string word = s.substr(start, i - start);
    if (is_keyword(word) || word.find("__") != std::string::npos ||
        (word.size() > 1 && word[0] == '_' && std::isupper(static_cast<unsigned char>(word[1]))))
      return false;
    if (i == s.size()) return true;
    if (s.compare(i, 2, "::") != 0) return false;
    i += 2;
  }
}

}  // namespace

MpcWeights with_model(const TuneConfig& c, MpcWeights w) {
  if (w.law == MpcLaw::OffsetFree) w.tau = c.scenario.plant.leg.tau_s;
  return w;
}

MpcWeights decode_parameters(const std::vector<double>& x) {
  MpcWeights w;
  w.p[0] = std::pow(10.0, x[0]);
  w.p[1] = std::pow(10.0, x[1]);
  w.q[0] = std::pow(10.0, x[2]);
  w.q[1] = std::pow(10.0, x[3]);
  w.r = std::pow(10.0, x[4]);
  w.horizon = int(std::lround(x[5]));
  if (x.size() > 6) {
    w.law = MpcLaw::OffsetFree;
    w.i = std::pow(10.0, x[6]);
  }
  return w;
}

MpcWeights initial_weights(const TuneConfig& c) {
  std::vector<double> x(6);
  for (int i = 0; i < 5; ++i) x[size_t(i)] = 0.5 * (std::log10(c.lower[size_t(i)]) + std::log10(c.upper[size_t(i)]));
  x[5] = std::round(0.5 * (c.horizon_min + c.horizon_max));
  if (c.law == MpcLaw::OffsetFree) x.push_back(0.5 * (std::log10(c.i_lower) + std::log10(c.i_upper)));
  return decode_parameters(x);
}

ade::Bounds tuning_bounds(const TuneConfig& c) {
  ade::Bounds bounds;
  auto add = [&](double lower, double upper) {
    bounds.lower.push_back(std::log10(lower));
    bounds.upper.push_back(std::log10(upper));
    bounds.integer.push_back(false);
  };
  if (c.controller == ControllerKind::Pi) {
    add(c.kp_lower, c.kp_upper);
    add(c.ki_lower, c.ki_upper);
    return bounds;
  }
  for (size_t i = 0; i < 5; ++i) add(c.lower[i], c.upper[i]);
  bounds.lower.push_back(c.horizon_min);
  bounds.upper.push_back(c.horizon_max);
  bounds.integer.push_back(true);
  if (c.law == MpcLaw::OffsetFree) add(c.i_lower, c.i_upper);
  return bounds;
}

TuneConfig load_tune_config(const std::string& path) {
  const toml::table root = parse_toml_file(path);
  TomlReader r(path, root);
  r.only_keys(root, "top level", {"tuning"});
  const toml::table& t = r.table("tuning");
  r.only_keys(t, "[tuning]",
              {"scenario", "law", "strategy", "groups", "evaluations", "population", "seed", "threads", "header_namespace",
               "bounds", "loss", "margins"});
  TuneConfig c;
  c.source = path;
  const std::string scenario = r.text(t, "tuning", "scenario");
  c.scenario = load_scenario(relative_to(path, scenario));
  c.scenario.controller = ControllerKind::Mpc;
  if (t.get("law") != nullptr)
    c.law = r.text(t, "tuning", "law", {"paper", "offset_free"}) == "paper" ? MpcLaw::Paper : MpcLaw::OffsetFree;
  ade::parse_strategy(r.text(t, "tuning", "strategy", {"paper", "lshade"}), &c.ade.strategy);
  c.groups = r.text(t, "tuning", "groups", {"translation_rotation", "per_axis"}) == "per_axis"
                 ? GainGroups::PerAxis
                 : GainGroups::TranslationRotation;
  auto integer = [&](const char* key, long lo, long hi, long fallback) {
    return t.get(key) == nullptr ? fallback : r.integer(t, "tuning", key, lo, hi);
  };
  c.ade.max_evaluations = integer("evaluations", 10, 10000000, 3000);
  c.ade.population = int(integer("population", 0, 100000, 0));
  if (c.ade.population > 0 && c.ade.population < 4)
    r.fail("[tuning] population", "must be 0 or at least 4 (DE needs four distinct vectors)");
  c.ade.seed = uint64_t(integer("seed", 0, std::numeric_limits<int64_t>::max(), 1));
  c.ade.threads = int(integer("threads", 0, 256, 0));
  if (t.get("header_namespace") != nullptr) {
    c.header_namespace = r.text(t, "tuning", "header_namespace");
    if (!is_namespace_name(c.header_namespace))
      r.fail("[tuning] header_namespace",
             "must be C++ identifiers (not keywords or reserved names) joined by '::', not '" + c.header_namespace + "'");
  }

  const toml::node* bn = t.get("bounds");
  if (bn == nullptr || !bn->is_table()) r.fail("[tuning.bounds]", "missing table");
  const toml::table& bounds = *bn->as_table();
  r.only_keys(bounds, "[tuning.bounds]", {"P1", "P2", "Q1", "Q2", "R", "N", "I", "kp", "ki"});
  auto weight_range = [&](const char* name, double* lower, double* upper) {
    const std::string key = std::string("[tuning.bounds] ") + name;
    const auto range = r.numbers<2>(bounds.get(name), key);
    if (!(range[0] >= kMinWeight && range[1] >= range[0] && range[1] <= kMaxWeight))
      r.fail(key, "must be [low, high] with " + readable(kMinWeight) + " <= low <= high <= " + readable(kMaxWeight) +
                      ", not [" + readable(range[0]) + ", " + readable(range[1]) + "]");
    *lower = range[0];
    *upper = range[1];
  };
  for (size_t i = 0; i < 5; ++i) weight_range(kWeightNames[i], &c.lower[i], &c.upper[i]);
  const auto n = r.numbers<2>(bounds.get("N"), "[tuning.bounds] N");
  const toml::array* n_items = bounds.get("N")->as_array();
  if (!n_items->get(0)->is_integer() || !n_items->get(1)->is_integer())
    r.fail("[tuning.bounds] N", "must be integers (write 2, not 2.0)");
  if (n[0] < 1 || n[1] > kMpcMaxHorizon || n[1] < n[0] || n[0] != std::round(n[0]) || n[1] != std::round(n[1]))
    r.fail("[tuning.bounds] N", "must be integers [low, high] within 1.." + std::to_string(kMpcMaxHorizon));
  c.horizon_min = int(n[0]);
  c.horizon_max = int(n[1]);
  // I: the offset-free law's; kp, ki: the PI baseline's (the demo's comparison tunes it from this file).
  if (c.law == MpcLaw::OffsetFree && bounds.get("I") == nullptr)
    r.fail("[tuning.bounds] I", "missing: the offset-free law tunes its integral weight");
  if (bounds.get("I") != nullptr) weight_range("I", &c.i_lower, &c.i_upper);
  if (c.law == MpcLaw::OffsetFree && c.horizon_min < 2)
    r.fail("[tuning.bounds] N", "must start at 2 or more for the offset-free law");
  if (bounds.get("kp") != nullptr) weight_range("kp", &c.kp_lower, &c.kp_upper);
  if (bounds.get("ki") != nullptr) weight_range("ki", &c.ki_lower, &c.ki_upper);
  if (const toml::node* ln = t.get("loss")) {
    if (!ln->is_table()) r.fail("[tuning.loss]", "must be a table");
    const toml::table& loss = *ln->as_table();
    r.only_keys(loss, "[tuning.loss]", {"position", "velocity", "input", "horizon", "at_rest", "settle_s"});
    for (auto [key, field] : {std::pair{"position", &c.loss.position}, std::pair{"velocity", &c.loss.velocity},
                              std::pair{"input", &c.loss.input}, std::pair{"horizon", &c.loss.horizon},
                              std::pair{"at_rest", &c.loss.at_rest}, std::pair{"settle_s", &c.loss.settle_s}}) {
      if (loss.get(key) == nullptr) continue;
      *field = std::string(key) == "settle_s" ? r.number_in(loss, "tuning.loss", key, 0, kMaxSettleOrHold, "s")
                                              : r.number_in(loss, "tuning.loss", key, 0, kMaxLossWeight);
    }
  }
  if (const toml::node* mn = t.get("margins")) {
    if (!mn->is_table()) r.fail("[tuning.margins]", "must be a table");
    const toml::table& m = *mn->as_table();
    r.only_keys(m, "[tuning.margins]", {"gain", "delay_periods", "lag"});
    if (m.get("gain") != nullptr) {
      c.margins.gain = r.number(m, "tuning.margins", "gain");
      if (!(c.margins.gain >= 1 && c.margins.gain <= 100)) r.fail("[tuning.margins] gain", "must be from 1 to 100");
    }
    if (m.get("lag") != nullptr) {
      c.margins.lag = r.number(m, "tuning.margins", "lag");
      if (!(c.margins.lag >= 1 && c.margins.lag <= kMaxLagMargin))
        r.fail("[tuning.margins] lag", "must be from 1 to " + std::to_string(int(kMaxLagMargin)));
    }
    if (m.get("delay_periods") != nullptr) {
      c.margins.delay_periods = r.number(m, "tuning.margins", "delay_periods");
      if (!(c.margins.delay_periods >= 0 && c.margins.delay_periods <= kMaxDelayMargin))
        r.fail("[tuning.margins] delay_periods", "must be from 0 to " + std::to_string(int(kMaxDelayMargin)));
    }
  }
  return c;
}

LinearAxis linear_axis(const Scenario& s) {
  return {s.ts, s.plant.leg.tau_s, s.plant.leg.viscous, s.plant.leg.transport_delay_cycles};
}

LoopMargins tuned_margins(const TuneConfig& c, const GainTable& table, const PiGains<double>& pi, int axis) {
  const LinearAxis ax = linear_axis(c.scenario);
  if (c.controller == ControllerKind::Pi) return pi_loop_margins(pi, ax);
  return mpc_loop_margins(table.axis[size_t(axis)].row, c.scenario.law, ax);
}

GainTable without_look_ahead(GainTable table) {
  for (AxisGains& a : table.axis) {
    MpcGainRow<float>& row = a.row;
    for (int k = 1; k <= row.horizon; ++k) {
      for (int j = 0; j < 2; ++j) {
        row.kr[j] += row.kr[2 * k + j];
        row.kr[2 * k + j] = 0;
      }
    }
  }
  return table;
}

namespace {

/// The table of MPC weights `all` as the config runs it; false when a weight set has no rows.
bool mpc_table(const TuneConfig& c, const std::array<MpcWeights, 6>& all, const std::array<double, 6>& costs,
               GainTable* table) {
  try {
    *table = make_gain_table(c.scenario.ts, all, costs);
  } catch (const std::invalid_argument&) {
    return false;
  }
  if (!c.look_ahead) *table = without_look_ahead(*table);
  return true;
}

PiGains<double> decode_pi(const TuneConfig& c, const std::vector<double>& x) {
  return {std::pow(10.0, x[0]), std::pow(10.0, x[1]), c.feed_forward ? 1.0 : 0.0};
}

/// The loss of a candidate short of the required margins by `shortfall` (> 0): above every simulated
/// loss, and lower the nearer the candidate is (the search is led towards the feasible region).
double infeasible_loss(double shortfall) { return 1e30 * (1 + shortfall); }

/// The simulated loss of `axes` (eq. 14 without the N² term) with the PI gains `pi`.
double pi_group_loss(const TuneConfig& c, const std::array<PiGains<double>, 6>& pi, const std::vector<int>& axes) {
  if (c.margins.any()) {
    const double shortfall = pi_margin_shortfall(pi[size_t(axes[0])], linear_axis(c.scenario), c.margins);
    if (shortfall > 0) return infeasible_loss(shortfall);
  }
  Scenario s = c.scenario;
  for (int i = 0; i < kAxes; ++i) s.pi[i] = pi[size_t(i)];
  const SimResult r = run_closed_loop(s, controller_settings(s, nullptr), false, c.loss);
  if (!r.ok) return std::numeric_limits<double>::infinity();
  double loss = 0;
  for (int a : axes) loss += r.loss[a];
  return std::isfinite(loss) ? loss : std::numeric_limits<double>::infinity();
}

}  // namespace

double group_loss(const TuneConfig& c, const std::array<MpcWeights, 6>& base, const std::vector<int>& axes,
                  const MpcWeights& w) {
  std::array<MpcWeights, 6> all = base;
  for (int a : axes) all[size_t(a)] = with_model(c, w);
  GainTable table;
  if (!mpc_table(c, all, {}, &table)) return std::numeric_limits<double>::infinity();
  if (c.margins.any()) {
    const double shortfall = mpc_margin_shortfall(table.axis[size_t(axes[0])].row, c.scenario.law,
                                                  linear_axis(c.scenario), c.margins);
    if (shortfall > 0) return infeasible_loss(shortfall);
  }
  const SimResult r = run_closed_loop(c.scenario, controller_settings(c.scenario, &table), false, c.loss);
  if (!r.ok) return std::numeric_limits<double>::infinity();
  double loss = c.loss.horizon * double(w.horizon) * double(w.horizon);
  for (int a : axes) loss += r.loss[a];
  return std::isfinite(loss) ? loss : std::numeric_limits<double>::infinity();
}

Scenario apply_tuning(Scenario s, const TuneConfig& c, const TuneResult& r) {
  s.controller = c.controller;
  s.law = c.scenario.law;
  if (c.controller == ControllerKind::Pi) {
    for (int i = 0; i < kAxes; ++i) s.pi[i] = r.pi[i];
  }
  return s;
}

TuneResult tune(const TuneConfig& config,
                const std::function<void(const std::string&, const ade::Generation&)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  TuneConfig c = config;
  c.scenario.controller = c.controller;
  std::vector<std::pair<std::string, std::vector<int>>> groups;
  if (c.groups == GainGroups::TranslationRotation) {
    groups = {{"translation", {0, 1, 2}}, {"rotation", {3, 4, 5}}};
  } else {
    const char* names[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
    for (int i = 0; i < 6; ++i) groups.push_back({names[i], {i}});
  }
  const ade::Bounds bounds = tuning_bounds(c);
  std::array<MpcWeights, 6> weights;
  weights.fill(with_model(c, initial_weights(c)));
  std::array<PiGains<double>, 6> pi;
  std::vector<double> middle;
  for (size_t i = 0; i < bounds.lower.size(); ++i) middle.push_back(0.5 * (bounds.lower[i] + bounds.upper[i]));
  pi.fill(decode_pi(c, middle));
  const bool is_pi = c.controller == ControllerKind::Pi;
  TuneResult out;
  // Groups are tuned in turn; each sees the groups before it at their optimum.
  for (const auto& [name, axes] : groups) {
    GroupResult g;
    g.name = name;
    g.axes = axes;
    const std::array<MpcWeights, 6> base = weights;
    const std::array<PiGains<double>, 6> base_pi = pi;
    const std::vector<int> group_axes = axes;
    g.ade = ade::minimize(
        [&](const std::vector<double>& x) {
          if (!is_pi) return group_loss(c, base, group_axes, decode_parameters(x));
          std::array<PiGains<double>, 6> all = base_pi;
          for (int a : group_axes) all[size_t(a)] = decode_pi(c, x);
          return pi_group_loss(c, all, group_axes);
        },
        bounds, c.ade,
        [&](const ade::Generation& gen) {
          if (progress) progress(g.name, gen);  // (not `name`: C++17 lambdas cannot capture a structured binding)
        });
    if (is_pi) {
      g.pi = decode_pi(c, g.ade.best);
      for (int a : axes) pi[size_t(a)] = g.pi;
    } else {
      g.weights = with_model(c, decode_parameters(g.ade.best));
      for (int a : axes) weights[size_t(a)] = g.weights;
    }
    g.loss = g.ade.best_loss;
    if (!(g.loss < infeasible_loss(0)))
      throw std::invalid_argument(c.source + ": " + name + ": no candidate in [tuning.bounds] meets [tuning.margins]");
    out.groups.push_back(g);
  }
  std::array<double, 6> costs{};
  for (const GroupResult& g : out.groups) {
    for (int a : g.axes) costs[size_t(a)] = g.loss;
  }
  if (!mpc_table(c, weights, costs, &out.table))
    throw std::invalid_argument("the tuned MPC weights give no gain rows");
  for (int i = 0; i < kAxes; ++i) out.pi[i] = pi[size_t(i)];
  for (GroupResult& g : out.groups) g.margins = tuned_margins(c, out.table, out.pi[g.axes[0]], g.axes[0]);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

std::vector<std::string> bound_warnings(const TuneConfig& c, const TuneResult& r) {
  const ade::Bounds b = tuning_bounds(c);
  std::vector<const char*> names = {"kp", "ki"};
  if (c.controller == ControllerKind::Mpc) names = {"P1", "P2", "Q1", "Q2", "R", "N", "I"};
  std::vector<std::string> out;
  for (const GroupResult& g : r.groups) {
    for (size_t i = 0; i < b.lower.size() && i < g.ade.best.size(); ++i) {
      const double width = b.upper[i] - b.lower[i], x = g.ade.best[i];
      if (!(width > 0)) continue;
      const bool integer = b.integer.size() > i && b.integer[i];
      const bool low = integer ? x <= b.lower[i] : x - b.lower[i] <= 0.01 * width;
      const bool high = integer ? x >= b.upper[i] : b.upper[i] - x <= 0.01 * width;
      if (!low && !high) continue;
      const double edge = integer ? (low ? b.lower[i] : b.upper[i]) : std::pow(10.0, low ? b.lower[i] : b.upper[i]);
      char text[160];
      std::snprintf(text, sizeof text, "%s: %s at its %s bound %.3g (widen [tuning.bounds] %s)", g.name.c_str(),
                    names[i], low ? "lower" : "upper", edge, names[i]);
      out.push_back(text);
    }
  }
  return out;
}

namespace {
/// JSON has no infinity: a margin beyond what is searched is null.
nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }
}  // namespace

nlohmann::json tune_report(const TuneConfig& c, const TuneResult& r) {
  // Loss breakdown at the optimum: each axis's Σ terms and each group's N² term.
  const Scenario tuned = apply_tuning(c.scenario, c, r);
  const SimResult sim = run_closed_loop(tuned, controller_settings(tuned, &r.table), false, c.loss);
  nlohmann::json groups = nlohmann::json::array();
  for (const GroupResult& g : r.groups) {
    nlohmann::json history = nlohmann::json::array();
    for (const ade::Generation& h : g.ade.history)
      history.push_back({{"generation", h.index}, {"best_loss", h.best_loss}, {"evaluations", h.evaluations}});
    nlohmann::json breakdown;
    for (int a : g.axes) breakdown[axis_name(a)] = sim.loss[a];
    const bool is_pi = c.controller == ControllerKind::Pi;
    if (!is_pi) breakdown["horizon"] = c.loss.horizon * g.weights.horizon * g.weights.horizon;
    double total = 0;
    for (const auto& [key, value] : breakdown.items()) total += value.get<double>();
    nlohmann::json group = {{"group", g.name},
                            {"loss", total},          // eq. 14 with the final table (all groups tuned)
                            {"tuning_loss", g.loss},  // while this group was tuned (later groups at their start)
                            {"loss_breakdown", breakdown},
                            {"evaluations", g.ade.evaluations},
                            {"margins",
                             {{"stable", g.margins.stable},
                              {"spectral_radius", g.margins.spectral_radius},
                              {"gain", finite_or_null(g.margins.gain)},
                              {"delay_periods", finite_or_null(g.margins.delay_periods)},
                              {"lag", finite_or_null(g.margins.lag)},
                              {"crossover_hz", g.margins.crossover_hz}}},
                            {"convergence", history}};
    if (is_pi) {
      group.update({{"kp", g.pi.kp}, {"ki", g.pi.ki}, {"kv", g.pi.kv}});
    } else {
      group.update({{"P", {g.weights.p[0], g.weights.p[1]}},
                    {"Q", {g.weights.q[0], g.weights.q[1]}},
                    {"R", g.weights.r},
                    {"I", g.weights.i},
                    {"tau", g.weights.tau},
                    {"N", g.weights.horizon}});
    }
    groups.push_back(group);
  }
  return {{"config", c.source},
          {"scenario", c.scenario.source},
          {"controller", c.controller == ControllerKind::Pi ? (c.feed_forward ? "pi_feed_forward" : "pi") : "mpc"},
          {"look_ahead", c.look_ahead},
          {"bound_warnings", bound_warnings(c, r)},
          {"law", to_string(c.law)},
          {"strategy", ade::to_string(c.ade.strategy)},
          {"seed", c.ade.seed},
          {"evaluations_per_group", c.ade.max_evaluations},
          {"required_margins",
           {{"gain", c.margins.gain}, {"delay_periods", c.margins.delay_periods}, {"lag", c.margins.lag}}},
          {"groups", groups}};
}

}  // namespace sixdof
