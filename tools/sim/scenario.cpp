#include "tools/sim/scenario.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "tools/common/byte_files.hpp"
#include "tools/common/toml_reader.hpp"
#include "tools/plant/plant_config.hpp"
#include "tools/sim/closed_loop.hpp"

namespace sixdof {

Vector6<double> StreamedCircle::at(const Vector6<double>& start, double t) const {
  const double phase = 2 * M_PI * frequency * std::min(t, duration());
  Vector6<double> p = start;
  p(0) += radius * (std::cos(phase) - 1);
  p(1) += radius * std::sin(phase);
  return p;
}

GainTable load_gain_table(const std::string& path) {
  const std::string bytes = read_input_file(path, 2 * kGainTableBytes, "a gain table");  // its size: the parser's
  GainTable t;
  int axis = -1;
  const GainTableError e =
      parse_gain_table(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), &t, &axis);
  if (e != GainTableError::None)
    throw ConfigError(path + ": invalid gain table: " + (axis >= 0 ? std::string(gain_axis_name(axis)) + ": " : "") +
                      to_string(e));
  return t;
}

Scenario load_scenario(const std::string& path) {
  const toml::table root = parse_toml_file(path);
  TomlReader r(path, root);
  r.only_keys(root, "top level", {"scenario", "pi", "move"});
  Scenario s;
  s.source = path;

  const toml::table& sc = r.table("scenario");
  r.only_keys(sc, "[scenario]",
              {"platform", "plant", "ts", "controller", "velocity_law", "profile", "gains", "settle", "max_velocity",
               "max_acceleration", "max_jerk"});
  // A file the scenario names: its errors say which key named it.
  auto named = [&](const char* key, auto load) {
    const std::string file = relative_to(path, r.text(sc, "scenario", key));
    try {
      return load(file);
    } catch (const ConfigError& e) {
      r.fail(TomlReader::key_name("scenario", key), e.what());
    }
  };
  s.platform = named("platform", [](const std::string& f) { return load_platform_config(f); });
  s.plant = sc.get("plant") ? named("plant", [](const std::string& f) { return load_plant_params(f); })
                            : sim::default_plant_params();
  s.ts = r.number_in(sc, "scenario", "ts", 1e-4, 1.0, "s");
  s.controller =
      r.text(sc, "scenario", "controller", {"mpc", "pi"}) == "mpc" ? ControllerKind::Mpc : ControllerKind::Pi;
  if (sc.get("velocity_law"))
    s.law =
        r.text(sc, "scenario", "velocity_law", {"paper", "exact"}) == "paper" ? VelocityLaw::Paper : VelocityLaw::Exact;
  if (sc.get("profile"))
    s.profile = r.text(sc, "scenario", "profile", {"trapezoid", "scurve"}) == "scurve" ? ProfileShape::SCurve
                                                                                       : ProfileShape::Trapezoidal;
  if (sc.get("gains")) {
    s.gains_path = relative_to(path, r.text(sc, "scenario", "gains"));
    std::error_code ec;
    if (std::filesystem::is_directory(s.gains_path, ec))
      r.fail("[scenario] gains", s.gains_path + " is a directory, not a gain table");
  }
  s.planning = s.platform.motion;
  for (auto [key, field] :
       {std::pair{"max_velocity", &s.planning.velocity}, std::pair{"max_acceleration", &s.planning.acceleration},
        std::pair{"max_jerk", &s.planning.jerk}}) {
    if (sc.get(key) == nullptr) continue;
    *field = r.numbers<6>(sc.get(key), TomlReader::key_name("scenario", key));
    for (double v : *field) {
      if (!(v >= 1e-6 && v <= 1e3))
        r.fail(TomlReader::key_name("scenario", key), "every limit must be from 1e-06 to 1000 (SI), not " + readable(v));
    }
  }
  if (sc.get("settle")) s.settle = r.number_in(sc, "scenario", "settle", 0, kMaxSettleOrHold, "s");

  const toml::table& pi = r.table("pi", s.controller == ControllerKind::Pi);
  r.only_keys(pi, "[pi]", {"kp", "ki", "kv"});
  if (pi.get("kp") || pi.get("ki")) {
    const auto kp = r.numbers<6>(pi.get("kp"), "[pi] kp");
    const auto ki = r.numbers<6>(pi.get("ki"), "[pi] ki");
    for (size_t i = 0; i < 6; ++i) {
      if (!(kp[i] > 0 && kp[i] <= 1e4) || !(ki[i] >= 0 && ki[i] <= 1e6))
        r.fail("[pi]", "kp must be from 0 to 10000 1/s (not 0) and ki from 0 to 1e+06 1/s^2, not kp " +
                           readable(kp[i]) + ", ki " + readable(ki[i]));
      s.pi[i] = {kp[i], ki[i]};
    }
  }
  if (pi.get("kv")) {
    const auto kv = r.numbers<6>(pi.get("kv"), "[pi] kv");
    for (size_t i = 0; i < 6; ++i) {
      if (!(kv[i] >= 0 && kv[i] <= 2)) r.fail("[pi] kv", "must be from 0 (no feed-forward) to 2");
      s.pi[i].kv = kv[i];
    }
  }

  const toml::node* moves = root.get("move");
  if (moves == nullptr || !moves->is_array_of_tables() || moves->as_array()->empty())
    r.fail("[[move]]", "at least one move is needed");
  int index = 0;
  for (const toml::node& n : *moves->as_array()) {
    const toml::table& m = *n.as_table();
    const std::string where = "[[move]] " + std::to_string(++index);
    r.only_keys(m, where, {"name", "offset", "target", "hold", "profile", "circle"});
    Move move;
    move.name = m.get("name") ? r.text(m, "move", "name") : "move " + std::to_string(index);
    move.profile = s.profile;
    if (m.get("profile"))
      move.profile = r.text(m, "move", "profile", {"trapezoid", "scurve"}) == "scurve" ? ProfileShape::SCurve
                                                                                     : ProfileShape::Trapezoidal;
    if (m.get("circle")) {
      // [radius m, frequency Hz, turns]: from the pose the previous move ended at (home for the first).
      const auto c = r.numbers<3>(m.get("circle"), where + " circle");
      if (m.get("offset") || m.get("target") || m.get("profile"))
        r.fail(where, "a circle streams from the pose the move starts at: no offset, target or profile");
      if (!(c[0] > 0 && c[0] <= 0.1) || !(c[1] > 0 && c[1] <= 10) || c[2] != std::round(c[2]) || c[2] < 1 ||
          c[2] > 100)
        r.fail(where + " circle", "must be [radius 0..0.1 m, frequency 0..10 Hz, turns 1..100 (whole)]");
      move.circle = {c[0], c[1], int(c[2])};
      move.target = s.moves.empty() ? s.platform.geometry.home : s.moves.back().target;
      for (int q = 0; q < 64; ++q) {
        if (!inverse_kinematics(s.platform.geometry, move.circle.at(move.target, move.circle.duration() * q / 64))
                 .reachable())
          r.fail(where + " circle", "leaves the reachable workspace");
      }
    } else if (m.get("offset") && !m.get("target")) {
      move.target = s.platform.geometry.home +
                    Eigen::Map<const Vector6<double>>(r.numbers<6>(m.get("offset"), where + " offset").data());
    } else if (m.get("target") && !m.get("offset")) {
      move.target = Eigen::Map<const Vector6<double>>(r.numbers<6>(m.get("target"), where + " target").data());
    } else {
      r.fail(where, "give exactly one of offset (from home) or target (absolute)");
    }
    if (!inverse_kinematics(s.platform.geometry, move.target).reachable())
      r.fail(where, "the target pose is not reachable");
    if (m.get("hold")) move.hold = r.number(m.get("hold"), where + " hold");
    if (!(move.hold >= 0 && move.hold <= kMaxSettleOrHold))
      r.fail(where + " hold", "must be from 0 to " + readable(kMaxSettleOrHold) + " s, not " + readable(move.hold));
    s.moves.push_back(move);
  }
  // The whole run, bounded before anything is simulated (a settle of 1e6 s, or planning limits so small
  // that a move takes years, is refused here rather than simulated or overflowed).
  const MoveTimeline timeline = plan_moves(s);
  if (!timeline.failure.empty()) r.fail("[[move]]", timeline.failure);
  if (!(timeline.end / s.ts <= kMaxRunPeriods))
    r.fail("[scenario]", "the run (moves at the planning limits, holds and settle) takes " + readable(timeline.end) +
                             " s = " + readable(timeline.end / s.ts) + " periods of " + readable(s.ts) +
                             " s, more than the limit of " + readable(kMaxRunPeriods) + " periods");
  s.mpr = fit_mpr(s.platform, s.platform.mpr);
  return s;
}

ControllerSettings<float> controller_settings(const Scenario& s, const GainTable* gains) {
  ControllerSettings<float> c;
  c.ts = float(s.ts);
  c.kind = s.controller;
  c.law = s.law;
  c.max_leg_velocity = float(s.platform.motion.leg_velocity);
  for (int i = 0; i < kAxes; ++i) {
    c.limits[i] = {float(s.platform.motion.velocity[size_t(i)]), float(s.platform.motion.acceleration[size_t(i)])};
    c.pi[i] = {float(s.pi[i].kp), float(s.pi[i].ki), float(s.pi[i].kv)};
    if (gains != nullptr) c.mpc[i] = gains->axis[i].row;
  }
  return c;
}

}  // namespace sixdof
