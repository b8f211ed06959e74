#include "tools/sim/closed_loop.hpp"

#include <cmath>
#include <sstream>

#include "tools/common/mpr_fit.hpp"

namespace sixdof {
namespace {

constexpr double kDeg = 180.0 / M_PI;
/// Report unit per axis: mm for x, y, z; degrees for roll, pitch, yaw.
double report_scale(int axis) { return axis < 3 ? 1e3 : kDeg; }

std::array<AxisLimits<float>, kAxes> planning_limits(const MotionLimits& m) {
  std::array<AxisLimits<float>, kAxes> l{};
  for (size_t i = 0; i < kAxes; ++i) l[i] = {float(m.velocity[i]), float(m.acceleration[i]), float(m.jerk[i])};
  return l;
}

}  // namespace

MoveTimeline plan_moves(const Scenario& sc) {
  MoveTimeline out;
  const auto limits = planning_limits(sc.planning);
  Vector6<float> from = sc.platform.geometry.home.cast<float>();
  double t_next = 0;
  for (const Move& m : sc.moves) {
    Trajectory<float> tr;  // a streamed circle: none (a hold of each set-point)
    const PlanError e = m.circle.radius > 0 ? tr.plan(from, from, limits, m.profile)
                                            : tr.plan(from, m.target.cast<float>(), limits, m.profile);
    if (e != PlanError::None) {
      out.failure = m.name + ": planning failed: " + to_string(e);
      return out;
    }
    const double duration = m.circle.radius > 0 ? m.circle.duration() : double(tr.duration());
    out.starts.push_back(t_next);
    out.ends.push_back(t_next + duration);
    out.plans.push_back(tr);
    t_next += duration + m.hold;
    from = m.target.cast<float>();
  }
  out.end = t_next + sc.settle;
  return out;
}

SimResult run_closed_loop(const Scenario& sc, const ControllerSettings<float>& settings, bool record,
                          const LossWeights& w) {
  SimResult res;
  const Geometry<double>& g = sc.platform.geometry;
  const Geometry<float> gf = g.cast<float>();
  MprSeed<float> seed;
  seed.load(sc.mpr.table());
  sim::Plant plant;
  const sim::ResetStatus reset = plant.reset(g, g.home, sc.plant);
  if (reset != sim::ResetStatus::Ok) {
    res.ok = false;
    res.failure = std::string("plant: ") + sim::to_string(reset);
    return res;
  }
  WorkspaceController<float> ctl;
  ctl.reset(gf, &seed, g.home.cast<float>());

  const MoveTimeline timeline = plan_moves(sc);
  if (!timeline.failure.empty()) {
    res.ok = false;
    res.failure = timeline.failure;
    return res;
  }
  const std::vector<Trajectory<float>>& plans = timeline.plans;
  const std::vector<double>& starts = timeline.starts;
  const std::vector<double>& ends = timeline.ends;
  const double t_end = timeline.end;
  res.move_ends.resize(plans.size());
  for (size_t m = 0; m < plans.size(); ++m) res.move_ends[m].planned_end = ends[m];
  double zero_since = -1;  // time from which every leg command has been 0
  const int steps = int(std::ceil(t_end / sc.ts));
  size_t next_move = 0;
  long fk_total = 0;
  double sq[kAxes] = {};
  int late_samples = 0;  // periods in the second half of the final settle
  for (int k = 0; k <= steps; ++k) {
    const double t = k * sc.ts;
    if (next_move < plans.size() && t + 1e-9 >= starts[next_move]) {
      ctl.follow(plans[next_move], float(starts[next_move]));
      ++next_move;
    }
    if (next_move > 0 && sc.moves[next_move - 1].circle.radius > 0) {
      // A streamed circle: this period's set-point; in the first period past its end, its start pose.
      const Move& m = sc.moves[next_move - 1];
      const double end = ends[next_move - 1];
      if (t < end - 1e-9)
        ctl.hold(m.circle.at(m.target, t - starts[next_move - 1]).cast<float>());
      else if (t - sc.ts < end - 1e-9)
        ctl.hold(m.target.cast<float>());
    }
    const sim::LegMeasurement meas = plant.measure();
    const Vector6<double> measured_length = meas.position + sc.leg_offset;
    const CycleResult<float> r =
        ctl.step(settings, measured_length.cast<float>(), meas.velocity.cast<float>(), float(t));
    if (r.status != CycleStatus::Ok) {
      res.ok = false;
      res.failure = std::string("control cycle failed at t = ") + std::to_string(t) + " s: " + to_string(r.status);
      break;
    }
    // The truth, for the metrics: the plant's pose and its rates from the true leg velocities.
    const Vector6<double> actual = plant.pose();
    LuSolver<double, 6> lu;
    lu.factor(jacobian(LegVectors<double>(g, actual)), min_jacobian_pivot<double>());
    const Vector6<double> actual_rate = lu.solve(plant.velocities());
    const Vector6<double> reference = r.reference.cast<double>();
    const Vector6<double> reference_rate = r.reference_rate.cast<double>();
    const bool at_rest = next_move > 0 && t >= ends[next_move - 1];
    // Which half of the final settle this period is in (−1: before it).
    const int settle_half = t < t_end - sc.settle - 1e-9 ? -1 : t < t_end - 0.5 * sc.settle - 1e-9 ? 0 : 1;
    if (settle_half == 1) ++late_samples;
    const double w_position = at_rest && t >= ends[next_move - 1] + w.settle_s - 1e-9 ? w.at_rest : w.position;
    for (int i = 0; i < kAxes; ++i) {
      const double s = report_scale(i);
      const double e = (actual(i) - reference(i)) * s;
      const double ev = (actual_rate(i) - reference_rate(i)) * s;
      const double u = double(r.acceleration(i));
      AxisMetrics& m = res.axes[i];
      m.cumulative_abs_error += std::fabs(e);
      m.peak_error = std::max(m.peak_error, std::fabs(e));
      if (settle_half >= 0) {  // the loop's own error: FK of the measured legs − reference
        const double own = std::fabs(double(r.pose(i)) - reference(i)) * s;
        res.settle_peak[settle_half][i] = std::max(res.settle_peak[settle_half][i], own);
        if (settle_half == 1) res.settle_rate_rms[i] += (actual_rate(i) * s) * (actual_rate(i) * s);
      }
      m.control_energy += u * u * sc.ts;
      sq[i] += e * e;
      res.loss[i] += w_position * e * e + w.velocity * ev * ev + w.input * (u * s) * (u * s);
    }
    // The move that ended last: its target is the reference at rest.
    if (at_rest) {
      MoveEnd& me = res.move_ends[next_move - 1];
      const bool zero = r.leg_velocity.cwiseAbs().maxCoeff() == 0.0f;
      if (zero && zero_since < 0) zero_since = t;
      if (!zero && zero_since >= 0) {
        zero_since = -1;
        if (me.settle_s >= 0) ++me.command_restarts;
      }
      me.settle_s = zero_since >= 0 ? std::max(0.0, zero_since - me.planned_end) : -1;
      for (int i = 0; i < kAxes; ++i) {
        me.error[i] = std::fabs(actual(i) - reference(i)) * report_scale(i);
        if (t >= me.planned_end + 0.2 - 1e-9) me.max_error_after_200ms[i] = std::max(me.max_error_after_200ms[i], me.error[i]);
      }
    } else {
      zero_since = -1;
    }
    fk_total += r.fk_iterations;
    res.fk_iterations_max = std::max(res.fk_iterations_max, r.fk_iterations);
    if (record) {
      res.samples.push_back(SimSample{t, reference, reference_rate, actual, actual_rate, r.pose.cast<double>(),
                                      r.acceleration.cast<double>(), r.axis_velocity.cast<double>(),
                                      r.leg_velocity.cast<double>(), r.fk_iterations, r.saturated, r.held});
    }
    plant.command(r.leg_velocity.cast<double>());
    plant.advance(sc.ts);
  }
  const int n = steps + 1;
  for (int i = 0; i < kAxes; ++i) {
    res.axes[i].rms_error = std::sqrt(sq[i] / n);
    res.settle_rate_rms[i] = std::sqrt(res.settle_rate_rms[i] / std::max(1, late_samples));
  }
  res.fk_iterations_mean = double(fk_total) / n;
  return res;
}

void write_samples_csv(const SimResult& r, OutputFile& f) {
  std::ostringstream o;
  const char* axes[kAxes] = {"x", "y", "z", "roll", "pitch", "yaw"};
  o << "t";
  for (const char* prefix : {"ref_", "act_", "est_", "u_", "vr_"}) {
    for (const char* a : axes) o << "," << prefix << a;
  }
  for (int i = 1; i <= 6; ++i) o << ",leg" << i << "_cmd";
  o << ",fk_iterations,saturated,held\n";
  o.precision(9);
  for (const SimSample& s : r.samples) {
    o << s.t;
    for (const Vector6<double>* v : {&s.reference, &s.actual, &s.estimate, &s.acceleration, &s.axis_velocity, &s.leg_command}) {
      for (int i = 0; i < 6; ++i) o << "," << (*v)(i);
    }
    o << "," << s.fk_iterations << "," << int(s.saturated) << "," << int(s.held) << "\n";
  }
  f << o.str();
  f.commit();
}

}  // namespace sixdof
