#!/usr/bin/python3
"""tools/sixdof bench: the benchmark report, build/bench/report.md and report.json (tools/bench/README.md).

usage: bench_report.py [--dir build/bench] [--wall SECONDS]
Reads what the parts left in DIR: kin.log (sixdof-kin bench's table), mpc.json, cycle.json, ade.json,
m4.json, retarget.json (the --json of sixdof-bench-mpc, sixdof-bench-cycle, sixdof-bench-ade,
compare_scenario.py, sixdof-bench-retarget), retarget.log (the Cortex-M4 re-target bench's lines),
host/bench.json (host_bench.py) and each part's PART.log (why a part is missing). Every figure sits
beside its DESIGN §8 target and its anchor, marked met or not met; a part that did not run says why.
"""
import argparse
import json
import os
import platform
import re
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
STAGES = (("fk", "estimate_pose: FK warm start"), ("jacobian", "pose_rates: Jacobian + LU + solve"),
          ("reference", "reference (windows; at() under PI)"), ("mpc", "6 x mpc_command"), ("pi", "6 x PiController::step"),
          ("legs", "leg_velocities"), ("master", "DriveMaster"), ("encode", "Telemetry::publish"),
          ("decode", "CommandSession::receive (1 heartbeat)"), ("bus", "simulated CAN (the port's)"))
SOLVED = 1e-8  # losses below it count as 0 (the CEC convention, as ade_compare.cpp)
RUCKIG_NS = 6700  # Ruckig's published figure: about 6.7 µs per 6-DOF update on a desktop CPU (issue 14's anchor)


def first_line(argv):
    try:
        out = subprocess.run(argv, capture_output=True, text=True, timeout=30, cwd=ROOT).stdout
        return out.splitlines()[0].strip() if out.strip() else "not found"
    except (OSError, subprocess.SubprocessError):
        return "not found"


def machine():
    cpu = "unknown CPU"
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    rev = first_line(["git", "rev-parse", "--short", "HEAD"])
    dirty = subprocess.run(["git", "status", "--porcelain"], capture_output=True, text=True, cwd=ROOT).stdout.strip()
    with open("/proc/loadavg") as f:
        load = f.read().split()[0]
    return {"cpu": cpu, "cores": os.cpu_count(), "kernel": platform.release(), "load_average_1min": float(load),
            "revision": rev + (" + changes" if dirty else ""),
            "g++": first_line(["g++", "--version"]), "arm-none-eabi-g++": first_line(["arm-none-eabi-g++", "--version"]),
            "qemu-system-arm": first_line(["qemu-system-arm", "--version"]),
            "valgrind": first_line(["valgrind", "--version"]), "python3": platform.python_version()}


def load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def why_missing(d, part):
    """The last line of the part's log that says something, as the reason it left no figures."""
    try:
        with open(os.path.join(d, part + ".log")) as f:
            lines = [l.strip() for l in f if l.strip()]
    except OSError:
        return f"{part} did not run"
    said = [l for l in lines if re.search(r"fail|error|cannot|missing|not |no ", l, re.I)]
    if said:  # the last such line, with the earlier ones of the same program (host_bench: one per rate)
        who = said[-1].split(":", 1)[0]
        return " ".join(l.replace("\\n", "; ")[:300] for l in said if l.split(":", 1)[0] == who)
    return lines[-1][:300] if lines else f"{part} printed nothing"


def parse_kin(path):
    """sixdof-kin bench's table (it has no --json: tools/kin/kin_cli.cpp is its command)."""
    try:
        with open(path) as f:
            text = f.read()
    except OSError:
        return None
    fk, per_call, poor = {}, {}, []
    for line in text.splitlines():
        m = re.match(r"^(warm start|cold start, home|cold start, MPR seed)\s+(double|float)\s+([\d.]+)\s+(\d+)\s+"
                     r"([\d.]+)%\s+(\d+)$", line)
        if m:
            fk[f"{m[1]}/{m[2]}"] = {"mean_iterations": float(m[3]), "max_iterations": int(m[4]),
                                    "converged_percent": float(m[5]), "ns_per_solve": float(m[6])}
        m = re.match(r"^(inverse kinematics|Jacobian \+ condition)\s+(double|float|Q7\.24)\s+(\d+)$", line)
        if m:
            per_call[f"{m[1]}/{m[2]}"] = float(m[3])
        m = re.match(r"^(.*?)\s+([\d.]+)x box\s+(plain|damped)\s+([\d.]+)%\s+([\d.]+)%\s+([\d.]+)\s+([\d.]+)%$", line)
        if m:
            poor.append({"geometry": m[1], "spread": float(m[2]), "fk": m[3], "converged_percent": float(m[4]),
                         "right_pose_percent": float(m[5]), "mean_iterations": float(m[6])})
    return {"fk": fk, "per_call_ns": per_call, "poor_seed": poor} if fk else None


class Report:
    def __init__(self):
        self.summary, self.sections, self.figures = [], [], {}

    def target(self, what, figure, target, anchor, met, kind):
        """One summary line; met is True, False or None (not measured)."""
        self.summary.append({"what": what, "figure": figure, "target": target, "anchor": anchor,
                             "met": met, "kind": kind})

    def section(self, title, lines):
        self.sections.append((title, lines))


def verdict(met):
    if met == "compared":  # no target of its own: a figure set beside its anchor
        return "no target; beside the anchor"
    return "not measured" if met is None else "met" if met else "**not met**"


def n0(v):
    return "—" if v is None else f"{v:,.0f}"


def kin_part(r, kin, cycle, d):
    if not kin:
        why = why_missing(d, "kin")
        for what in ("FK warm start", "FK cold start, MPR seed", "FK from a poor seed"):
            r.target(what, f"not measured: {why}", "", "", None, "count")
        return
    r.figures["kin"] = kin
    fk = kin["fk"]
    warm = fk["warm start/float"]
    predicted = cycle["whole"]["mpc"]["fk_iterations"] if cycle else None
    converged = min(v["converged_percent"] for v in fk.values())
    met = predicted is not None and predicted <= 1.2 and converged == 100.0
    r.target("FK warm start (float)",
             (f"{predicted:.2f} iterations/cycle from the predicted pose (the App's MPC moves); "
              if predicted is not None else "predicted pose: not measured (cycle); ") +
             f"{warm['mean_iterations']:.2f} from the last pose; {converged:.1f} % converged",
             "≤ 1.2 mean from the predicted pose; 100 % convergence", "2.0 from the last pose (DESIGN §8)",
             met, "count")
    mpr, home = fk["cold start, MPR seed/float"], fk["cold start, home/float"]
    r.target("FK cold start, MPR seed (float)", f"{mpr['mean_iterations']:.2f} iterations mean",
             "≤ 4, fewer than plain NR from home", f"from home: {home['mean_iterations']:.2f}",
             mpr["mean_iterations"] <= 4 and mpr["mean_iterations"] < home["mean_iterations"], "count")
    damped = [p for p in kin["poor_seed"] if p["fk"] == "damped"]
    plain = [p for p in kin["poor_seed"] if p["fk"] == "plain"]
    worst = min(damped, key=lambda p: p["converged_percent"]) if damped else None
    r.target("FK from a poor seed (damped fallback)",
             f"converged {worst['converged_percent']:.1f} % (worst of {len(damped)} cases: {worst['geometry']}, "
             f"{worst['spread']:g}x box)" if worst else "no poor-seed table",
             "converges wherever a solution exists (every case is a reachable pose: 100 %)",
             "plain NR: " + ", ".join(f"{p['converged_percent']:.1f} %" for p in plain),
             bool(worst) and worst["converged_percent"] == 100.0, "count")
    lines = ["| start | scalar | mean iter | max iter | converged | ns/solve (time) |", "|---|---|---|---|---|---|"]
    for k, v in fk.items():
        s, scalar = k.split("/")
        lines.append(f"| {s} | {scalar} | {v['mean_iterations']:.2f} | {v['max_iterations']} | "
                     f"{v['converged_percent']:.1f} % | {v['ns_per_solve']:.0f} |")
    lines += ["", "| per call | scalar | ns/call (time) |", "|---|---|---|"]
    lines += [f"| {k.split('/')[0]} | {k.split('/')[1]} | {v:.0f} |" for k, v in kin["per_call_ns"].items()]
    lines += ["", "| poor seed: geometry | seed | FK | converged | right pose | mean iter |", "|---|---|---|---|---|---|"]
    lines += [f"| {p['geometry']} | {p['spread']:g}x box | {p['fk']} | {p['converged_percent']:.1f} % | "
              f"{p['right_pose_percent']:.1f} % | {p['mean_iterations']:.2f} |" for p in kin["poor_seed"]]
    r.section("Kinematics (`tools/sixdof bench kin`: sixdof-kin bench, 2000 workspace poses)", lines)


def mpc_part(r, mpc, d):
    if not mpc:
        why = why_missing(d, "mpc")
        r.target("MPC step, 6 axes, gain rows", f"not measured: {why}", "", "", None, "count")
        r.target("Gain-table generation", f"not measured: {why}", "", "", None, "time")
        return
    r.figures["mpc"] = mpc
    step = mpc["step"]
    fw = step.get("firmware_table", {}).get("ops_ratio", [])
    checked = all(h["counts_checked"] for h in step["horizons"])
    r.target("MPC step, 6 axes, gain rows (the firmware table's horizons)",
             (", ".join(f"{x['ratio']:.1f}x fewer operations at N = {x['n']}" for x in fw) or "no firmware table") +
             ("" if checked else " (**the formulas differ from the instrumented count**: not trusted)"),
             "≥ 20x fewer operations", "solving eq. 12 online (structure-exploiting Cholesky), same N",
             bool(fw) and checked and all(x["ratio"] >= 20 for x in fw), "count")
    lines = ["Operations per 6-axis step (rows 4N + 11 per axis with the offset-free law's two terms; online "
             "N³ + 7N² + 30N + 10), checked against an instrumented count.", "",
             "| N | rows ns (time) | online ns (time) | rows flops | online flops | ratio (flops) | counted = formula | "
             "≥ 20x |", "|---|---|---|---|---|---|---|---|"]
    lines += [f"| {h['n']} | {h['ns_rows']:.1f} | {h['ns_online']:.1f} | {h['ops_rows']} | {h['ops_online']} | "
              f"{h['ops_ratio']:.1f}x | {'yes' if h['counts_checked'] else '**no**'} | "
              f"{'met' if h['ops_ratio'] >= 20 else 'not met'} |" for h in step["horizons"]]
    gt = mpc.get("gain_table")
    if gt:
        runs = {x["threads"]: x for x in gt["runs"]}
        r.target("Gain-table generation, default configuration", f"{runs[0]['wall_s']:.2f} s on {gt['cores']} cores",
                 "under 60 s on two cores", f"one thread: {runs[1]['wall_s']:.2f} s; identical tables: "
                 f"{'yes' if gt['identical'] else 'no'}", runs[0]["wall_s"] < 60 and gt["identical"], "time")
        lines += ["", "| gain-table generation | wall s (time) | CPU s | evaluations |", "|---|---|---|---|"]
        lines += [f"| threads = {x['threads']} | {x['wall_s']:.3f} | {x['cpu_s']:.3f} | {x['evaluations']} |"
                  for x in gt["runs"]]
        lines.append(f"\nTables identical for 1 and all threads: {'yes' if gt['identical'] else 'no'}; same bytes "
                     f"as firmware/generated/gain_table.bin: {'yes' if gt.get('same_as_committed') else 'no'}.")
    r.section("MPC step and gain-table generation (`tools/sixdof bench mpc`: sixdof-bench-mpc)", lines)


def cycle_part(r, cycle, d):
    if not cycle:
        r.section("Control cycle on the host (`tools/sixdof bench cycle`)", [f"Not measured: {why_missing(d, 'cycle')}"])
        return
    r.figures["cycle"] = cycle
    labels = {"mpc": "MPC, moves", "pi": "PI, moves", "stream": "MPC, streamed circle"}
    lines = ["No DESIGN §8 target of its own (the 8,000 instructions are Cortex-M4F ones, see the M4 section); "
             "x86-64 instructions (Ir, callgrind: counts) and ns (steady_clock: times).", "",
             "| whole cycle | median ns (time) | p99 ns (time) | Ir/cycle (count) | FK iterations/cycle |",
             "|---|---|---|---|---|"]
    for k, w in cycle["whole"].items():
        lines.append(f"| {labels.get(k, k)} | {n0(w['median_ns'])} | {n0(w['p99_ns'])} | {n0(w['ir'])} | "
                     f"{w['fk_iterations']:.2f} |")
    lines += ["", "| stage | MPC median ns (time) | MPC Ir/call | PI median ns | PI Ir/call |", "|---|---|---|---|---|"]
    for name, label in STAGES:
        s = cycle["stages"].get(name, {})
        m, p = s.get("mpc", {}), s.get("pi", {})
        lines.append(f"| {label} | {n0(m.get('median_ns'))} | {n0(m.get('ir'))} | {n0(p.get('median_ns'))} | "
                     f"{n0(p.get('ir'))} |")
    if "design_row_ir" in cycle:
        a = cycle["app_without_bus_ir"]
        lines.append(f"\nFK + reference + MPC + Jacobian + protocol share: {cycle['design_row_ir']:,.0f} x86-64 Ir "
                     f"per MPC cycle; the App's whole cycle without the simulated CAN: {a['mpc']:,.0f} (MPC), "
                     f"{a['pi']:,.0f} (PI).")
    if cycle["mismatches"]:
        lines.append(f"\n**The stages called in isolation differ from what the App computed in {cycle['mismatches']} "
                     "stage-cycles** (sixdof-bench-cycle's 'stages vs run' line, should be 0): the per-stage figures "
                     "are then not those of the App's own cycle; the whole-cycle figures are.")
    else:
        lines.append("\nThe stages called in isolation give what the App computed in every cycle.")
    if "ir_unavailable" in cycle:
        lines.append(f"\nInstructions not measured: {cycle['ir_unavailable']}.")
    r.section("Control cycle on the host (`tools/sixdof bench cycle`: sixdof-bench-cycle)", lines)


def m4_part(r, m4, d):
    if not m4 or not m4.get("run"):
        r.target("Full control cycle, Cortex-M4F (QEMU)", f"not measured: {why_missing(d, 'm4')}", "≤ 8,000",
                 "8,660 (DESIGN §8, first measurement)", None, "count")
        return
    r.figures["m4"] = m4
    run = m4["run"]
    phases = {p["phase"]: p for p in m4["phases"]}
    means = [("the run", int(run["mean"]))] + [(k, int(phases[k]["instructions_mean"]))
                                                for k in ("move_mpc", "move_pi") if k in phases]
    r.target("Full control cycle, Cortex-M4F (QEMU mps2-an386, -icount shift=0)",
             ", ".join(f"{w}: {v:,} mean" for w, v in means) + " instructions per cycle",
             "≤ 8,000 instructions (≈ 50 µs at 168 MHz)",
             "8,660 (DESIGN §8: WorkspaceController::step alone, first measurement)",
             all(v <= 8000 for _, v in means) and not m4["failures"], "count")
    lines = ["App::poll + App::tick, the App's own instructions (the simulated bus's share, bus mean, taken out); "
             "SysTick at 40 instructions per tick, so multiples of 40. Bring-up cycles are in the max, not budgeted.",
             "", "| phase | cycles | mean | max | bus mean |", "|---|---|---|---|---|"]
    for p in m4["phases"]:
        if "instructions_mean" in p:
            lines.append(f"| {p['phase']} | {p['cycles']} | {int(p['instructions_mean']):,} | "
                         f"{int(p['instructions_max']):,} | {int(p['bus_mean']):,} |")
    lines.append(f"| the run | {run['cycles']} | {int(run['mean']):,} (min {int(run['min']):,}) | "
                 f"{int(run['max']):,} | {int(run['bus_mean']):,} |")
    if m4["failures"]:
        lines.append("\nThe comparison with the host twin failed: " + "; ".join(m4["failures"]))
    r.section("Control cycle on the Cortex-M4 (`tools/sixdof bench m4`: QEMU, tests/target/compare_scenario.py)",
              lines)


def parse_retarget_m4(path):
    """The Cortex-M4 re-target bench's semihosting lines (ports/mps2-an386/retarget_bench.cpp) in the part's log."""
    try:
        with open(path) as f:
            text = f.read()
    except OSError:
        return None
    if "Cortex-M4 instructions per six-axis update" not in text:
        return None
    figures = {k: int(v) for k, v in re.findall(r"^(updates|mean|max|failures) (\d+)$", text, re.M)}
    return figures if {"updates", "mean", "max", "failures"} <= figures.keys() else None


def retarget_part(r, host, m4, d):
    if not host and not m4:
        r.target("Re-target planning, one six-axis update", f"not measured: {why_missing(d, 'retarget')}", "",
                 f"Ruckig about {RUCKIG_NS / 1e3:.1f} µs", None, "time")
        return
    r.figures["retarget"] = {"host": host, "m4": m4, "ruckig_ns": RUCKIG_NS}
    parts = []
    if host:
        f = host["float"]
        parts.append(f"host float median {f['median_ns']:,.0f} ns (p99 {f['p99_ns']:,.0f}; double median "
                     f"{host['double']['median_ns']:,.0f})")
    else:
        parts.append("host: not measured")
    if m4:
        parts.append(f"Cortex-M4 {m4['mean']:,} instructions mean, {m4['max']:,} max")
    else:
        parts.append("Cortex-M4: not measured")
    failures = (host["float"]["failures"] + host["double"]["failures"] if host else 0) + (m4["failures"] if m4 else 0)
    if failures:
        parts.append(f"**{failures} updates failed**")
    r.target("Re-target planning, one six-axis update (plan_retarget, firmware limits)", "; ".join(parts),
             "none in DESIGN §8 (issue 14: beside the anchor)",
             f"Ruckig: about {RUCKIG_NS / 1e3:.1f} µs per 6-DOF update on a desktop CPU (published)",
             "compared" if not failures else False, "time")
    lines = ["One update: six axes from a mid-move state (position, velocity, acceleration of a rest-to-rest S-curve "
             "between random workspace poses) to a new random target, at the firmware's planning limits, each axis's "
             "profile and the synchronised duration (tools/bench/retarget_bench.cpp, 20,000 seeded cases; "
             "ports/mps2-an386/retarget_bench.cpp, 64 seeded cases, 10 repeats each). Ruckig's figure is its "
             "authors', on their machine, not measured here.", "",
             "| planner | scalar | median ns (time) | p99 ns (time) | Cortex-M4 instructions mean / max (count) |",
             "|---|---|---|---|---|"]
    for scalar in ("float", "double"):
        h = host[scalar] if host else None
        m = f"{m4['mean']:,} / {m4['max']:,}" if m4 and scalar == "float" else "—"
        lines.append(f"| sixdof plan_retarget | {scalar} | {n0(h['median_ns'] if h else None)} | "
                     f"{n0(h['p99_ns'] if h else None)} | {m} |")
    lines += [f"| Ruckig (published) | double | about {RUCKIG_NS:,} | — | — |", "",
              "What each does that the other does not: Ruckig is time-optimal for general state-to-state motion, "
              "reaches a target velocity and acceleration, and brings states beyond the limits back; sixdof's "
              "planner always ends at rest, is the shortest within its own profile family (not proven "
              "time-optimal; the tests check it is never slower than braking and then moving), refuses states beyond "
              "the new limits, and runs in float without a heap inside the firmware's cycle on the Cortex-M4, where "
              "the figure above is its cost per re-target ("
              + (f"about {m4['mean'] / 168:.0f} µs at 168 MHz and one instruction per clock, within the 4 ms period"
                 if m4 else "not measured") + "; once per MoveExecute, not per cycle)."]
    r.section("Re-target planner (`tools/sixdof bench retarget`: sixdof-bench-retarget, QEMU mps2-an386)", lines)


def ade_part(r, ade, d):
    if not ade:
        r.target("ADE vs pagmo2", f"not measured: {why_missing(d, 'ade')}", "", "pagmo2 sade, de1220", None, "count")
        return
    r.figures["ade"] = ade
    lines = [f"Median best loss over {ade['seeds']} seeds at the same budget (test functions {ade['budget']}, "
             f"MPC loss {ade['mpc_budget']} evaluations); below 1e-8 counts as 0 for the verdict.", "",
             "| problem | paper | lshade | pagmo-sade | pagmo-de1220 | paper ≤ pagmo | lshade ≤ pagmo |",
             "|---|---|---|---|---|---|---|"]
    verdicts = {}
    for problem, algs in ade["problems"].items():
        med = {a: statistics.median(v) for a, v in algs.items()}
        zero = {a: 0.0 if m < SOLVED else m for a, m in med.items()}
        best_pagmo = min(zero["pagmo-sade"], zero["pagmo-de1220"])
        ok = {a: zero[a] <= best_pagmo for a in ("paper", "lshade")}
        verdicts[problem] = ok
        lines.append(f"| {problem} | " + " | ".join(f"{med[a]:.3g}" for a in ("paper", "lshade", "pagmo-sade",
                                                                              "pagmo-de1220")) +
                     f" | {verdict(ok['paper'])} | {verdict(ok['lshade'])} |")
    mpc = next((p for p in ade["problems"] if p.startswith("mpc")), None)
    if mpc:
        med = {a: statistics.median(v) for a, v in ade["problems"][mpc].items()}
        r.target("ADE vs pagmo2 on the MPC tuning loss (translation group)",
                 f"median paper {med['paper']:.4g}, lshade {med['lshade']:.4g}",
                 f"≤ pagmo2's medians, ≥ 11 seeds ({ade['seeds']})",
                 f"pagmo2 sade {med['pagmo-sade']:.4g}, de1220 {med['pagmo-de1220']:.4g}",
                 all(verdicts[mpc].values()) and ade["seeds"] >= 11, "count")
    tests = [p for p in verdicts if p != mpc]
    both = [p for p in tests if all(verdicts[p].values())]
    r.target("ADE vs pagmo2 on the test functions (10-D)", f"both strategies ≤ pagmo2 on {len(both)} of {len(tests)}"
             + (f" (not on {', '.join(p for p in tests if p not in both)})" if len(both) < len(tests) else ""),
             "≤ pagmo2's medians", "pagmo2 sade, de1220", len(both) == len(tests), "count")
    r.section("ADE against pagmo2 (`tools/sixdof bench ade`: sixdof-bench-ade)", lines)


def host_part(r, host, cycle, d):
    bus = cycle["bus_load"] if cycle else None
    measured = []
    sim = []  # the App's meter on the sim board, the last second of each phase of sixdof-bench-cycle
    if bus:
        m = bus["measured"]
        sim = [m["mpc"], m["pi"], m["stream"]]
        measured.append(f"sim board (the App's meter) MPC moves {100 * m['mpc']:.1f} %, PI moves {100 * m['pi']:.1f} %, "
                        f"a stream at the full rate {100 * m['stream']:.1f} % (the supervisor's set-points add two "
                        "frames a period)")
    h250 = host["rates"].get("250") if host else None
    vcan = []  # the vcan0 figures that count: the log's only where candump kept up
    if h250:
        h = h250["host"]
        log = f"vcan0 log {100 * h['log_bus_load']:.1f} %" + ("" if h["log_complete"] else " (incomplete: candump "
                                                                 "did not keep up, not counted)")
        log += f", firmware {100 * h['bus_load']:.1f} % at {h['rate_hz']:.1f} Hz"
        if h["rate_hz"] >= 0.995 * 250:  # at a lower rate the bus carries less: not the 250 Hz figure
            vcan = [h["bus_load"]] + ([h["log_bus_load"]] if h["log_complete"] else [])
        else:
            log += " (below 250 Hz, not counted)"
        measured.append(log)
    r.target("Bus load at 250 Hz, classic CAN 1 Mbit/s, six drives",
             (f"computed {100 * bus['computed']:.1f} % (ts {bus['ts_s'] * 1e3:g} ms)" if bus else "computed: not "
              "measured (cycle)") + "; measured: " + ("; ".join(measured) or "none"),
             "< 50 %", f"the configuration's limit {100 * bus['limit']:.0f} %; DESIGN §6: about 40 %" if bus else "",
             None if not bus else bus["computed"] < 0.5 and all(x < 0.5 for x in sim + vcan),
             "count")
    if not host:
        why = why_missing(d, "host")
        r.target("Loop rate of sixdof-host on vcan0", f"not measured: {why}", "250 Hz sustained", "", None, "time")
        r.target("Period jitter of sixdof-host (p99)", f"not measured: {why}", "≤ 1.2x the bare loop's p99",
                 "a bare timerfd loop in the same run", None, "time")
        r.section("sixdof-host on vcan0 (`tools/sixdof bench host`)", [f"Not measured: {why}."])
        return
    r.figures["host"] = host
    failed = "; ".join(f"{rate} Hz not measured: {' '.join(e.split())}" for rate, e in host.get("failed", {}).items())
    if not h250:
        for what, target in (("Loop rate of sixdof-host on vcan0", "250 Hz sustained"),
                             ("Period jitter of sixdof-host (p99)", "≤ 1.2x the bare loop's p99")):
            r.target(what, failed, target, "", None, "time")
    where = "the running kernel" if host["where"] == "kernel" else f"a VM ({host['where']}): the VM's timing"
    if h250:
        h, b = h250["host"], h250["bare_loop"]
        r.target(f"Loop rate of sixdof-host on vcan0 ({where})",
                 f"{h['rate_hz']:.2f} Hz, {h['missed_periods']} missed periods, final state {h['state']}",
                 "250 Hz sustained", f"bare loop {b['rate_hz']:.2f} Hz", h["rate_hz"] >= 0.995 * 250, "time")
        ratio = h["period"]["p99_us"] / max(1, b["period"]["p99_us"])
        r.target(f"Period jitter of sixdof-host, 250 Hz ({where})",
                 f"p99 {h['period']['p99_us']:.0f} µs = {ratio:.3f}x the bare loop's", "≤ 1.2x the bare loop's p99",
                 f"bare timerfd loop, same run: p99 {b['period']['p99_us']:.0f} µs", ratio <= 1.2, "time")
    lines = [f"Measured on {where}, {host['seconds']:g} s per rate, all --realtime." + (f" {failed}." if failed
                                                                                         else ""), "",
             "| | 250 Hz host | bare loop | 500 Hz host | bare loop |", "|---|---|---|---|---|"]

    def row(name, hf, bf=None, fmt="{:.0f}"):
        cells = []
        for rate in ("250", "500"):
            x = host["rates"].get(rate)
            cells += [fmt.format(hf(x["host"])) if x else "—", fmt.format(bf(x["bare_loop"])) if x and bf else ""]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")

    row("achieved rate, Hz", lambda x: x["rate_hz"], lambda x: x["rate_hz"], "{:.2f}")
    for q in ("p50", "p99", "max"):
        row(f"period {q}, µs", lambda x, q=q: x["period"][q + "_us"], lambda x, q=q: x["period"][q + "_us"])
    row("missed periods", lambda x: x["missed_periods"], lambda x: x["missed_periods"])
    row("compute p99, µs", lambda x: x["compute"]["p99_us"])
    row("bus load from the log, %", lambda x: 100 * x["log_bus_load"], None, "{:.1f}")
    row("bus load (firmware), %", lambda x: 100 * x["bus_load"], None, "{:.1f}")
    r.section("sixdof-host on vcan0 (`tools/sixdof bench host`: tools/bench/host_bench.py)", lines)


def not_benchmarks(r):
    for what, target, where in (
            ("Position at rest after a move", "every axis within 5 µm and 0.001°, no hunting",
             "asserted by the tests (tools/sixdof test) on the tuning moves, not a benchmark; a known defect: "
             "after some moves a rotation axis hunts seconds later (README, State today; the ignored test "
             "App.KnownDefectSomeMovesHuntAtRestSecondsLater)"),
            ("System tests (label system, one VM boot)", "at most 5 minutes added to tools/sixdof test",
             "a property of tools/sixdof test"),
            (".ci/run on a fresh clone, 2 cores", "under 45 minutes", "a property of .ci/run")):
        r.target(what, f"not measured here: {where}", target, "", None, "—")


def write(r, d, info, wall):
    md = ["# sixdof benchmark report", "",
          f"Revision {info['revision']}; {info['cpu']}, {info['cores']} cores, Linux {info['kernel']} "
          f"(load average {info['load_average_1min']:.2f} when the report was written); {info['g++']}; "
          f"{info['arm-none-eabi-g++']}; {info['qemu-system-arm']}; {info['valgrind']}; Python {info['python3']}.",
          f"Reproduce: `tools/sixdof bench` ({wall:.0f} s wall for this run)." if wall else
          "Reproduce: `tools/sixdof bench`.",
          "Kind: count = instruction, iteration or operation counts (repeatable); time = wall-clock figures "
          "(they vary with the machine and its load).", "",
          "| target (DESIGN §8) | figure | target | anchor | kind | met? |", "|---|---|---|---|---|---|"]
    for s in r.summary:
        md.append(f"| {s['what']} | {s['figure']} | {s['target']} | {s['anchor']} | {s['kind']} | "
                  f"{verdict(s['met'])} |")
    for title, lines in r.sections:
        md += ["", f"## {title}", ""] + lines
    with open(os.path.join(d, "report.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    with open(os.path.join(d, "report.json"), "w") as f:
        json.dump({"machine": info, "wall_s": wall, "summary": r.summary, "figures": r.figures}, f, indent=1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dir", default=os.path.join(ROOT, "build", "bench"))
    ap.add_argument("--wall", type=float, help="the whole run's wall time, s")
    a = ap.parse_args()
    d = a.dir
    cycle = load_json(os.path.join(d, "cycle.json"))
    r = Report()
    m4_part(r, load_json(os.path.join(d, "m4.json")), d)
    mpc_part(r, load_json(os.path.join(d, "mpc.json")), d)
    kin_part(r, parse_kin(os.path.join(d, "kin.log")), cycle, d)
    ade_part(r, load_json(os.path.join(d, "ade.json")), d)
    retarget_part(r, load_json(os.path.join(d, "retarget.json")), parse_retarget_m4(os.path.join(d, "retarget.log")), d)
    host_part(r, load_json(os.path.join(d, "host", "bench.json")), cycle, d)
    cycle_part(r, cycle, d)
    not_benchmarks(r)
    write(r, d, machine(), a.wall)
    unmet = [s["what"] for s in r.summary if s["met"] is False]
    print(f"bench_report: {os.path.join(d, 'report.md')} and report.json; not met: {', '.join(unmet) or 'none'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
