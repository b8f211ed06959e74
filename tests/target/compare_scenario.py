#!/usr/bin/python3
"""The firmware on the Cortex-M4 in QEMU against the same source on the host (label target).

usage: compare_scenario.py --qemu qemu-system-arm --elf sixdof-mps2-an386.elf --host sixdof-board-scenario
       [--max-mean-instructions N]   (the budget of the App's own instructions per cycle)
       [--json FILE]                 (the image's instruction figures, for tools/bench/bench_report.py)
Runs the scenario of ports/sim/board_scenario.hpp both ways and asserts: both end `scenario ok=1`; the
same phases with the same ok flags, the same number of cycles and the same supervisor transitions
(from, to, reason) in the same order; the cumulative errors within 3 % (+0.02) and the final errors
within 0.002 mm / deg of each other. Both run float on the cycle and double in the plant; they differ
at all because the maths libraries differ (newlib's and glibc's sin, cos, sqrt round the last bit
differently) and the compilers schedule and contract floating-point operations differently for each
FPU, and the closed loop carries those last-bit differences along (most where the controller decides
on a threshold: the period in which an axis is held on target, from a filtered noisy error, can differ
by one, and the error summed from then on by that period's share: 1.6 % of the move's 1.4 mm measured). It prints the instructions per
cycle the image measured (SysTick under -icount shift=0, 40 instructions per tick: the App's own, the
simulated bus's share taken out, ports/sim/board_scenario.hpp) and, given --max-mean-instructions, fails
when the mean of the whole run or of a phase that moves with the MPC or the PI (move_mpc, move_pi) is
above it. The bring-up cycle (~140,000: the FK cold start and the homing plan) is reported, not
budgeted: it happens once per start or reset, with the drives disabled.
"""
import argparse
import json
import re
import subprocess
import sys


KEYS = ("phase=", "errors=", "instructions_per_cycle", "scenario ")


def run(argv, what):
    # QEMU writes the semihosting console to stderr; keep the scenario's lines from either stream.
    p = subprocess.run(argv, capture_output=True, text=True, timeout=600, stdin=subprocess.DEVNULL)
    lines = [l.strip() for l in (p.stdout + "\n" + p.stderr).splitlines() if l.strip().startswith(KEYS)]
    if p.returncode != 0 or not lines or lines[-1] != "scenario ok=1":
        sys.exit(f"{what} failed (exit {p.returncode}):\n{p.stdout}\n{p.stderr}")
    return lines


def fields(line):
    return dict(kv.split("=", 1) for kv in line.split(" ") if "=" in kv)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--qemu", required=True)
    ap.add_argument("--elf", required=True)
    ap.add_argument("--host", required=True)
    ap.add_argument("--max-mean-instructions", type=int)
    ap.add_argument("--json", help="write the instructions per cycle (run and phases) to this file")
    a = ap.parse_args()
    target = run([a.qemu, "-M", "mps2-an386", "-nographic", "-semihosting-config", "enable=on,target=native",
                  "-icount", "shift=0", "-kernel", a.elf], "the QEMU image")
    try:
        host = run([a.host], "the host twin")
    except FileNotFoundError:
        sys.exit(f"{a.host} is missing: build the host preset first (cmake --build --preset host)")
    print("\n".join(target))
    failures = []
    t_phases = [fields(l) for l in target if l.startswith("phase=")]
    h_phases = [fields(l) for l in host if l.startswith("phase=")]
    if [p["phase"] for p in t_phases] != [p["phase"] for p in h_phases]:
        failures.append(f"phases differ: {[p['phase'] for p in t_phases]} vs {[p['phase'] for p in h_phases]}")
    for t, h in zip(t_phases, h_phases):
        for key in ("ok", "cycles", "transitions"):
            if t.get(key) != h.get(key):
                failures.append(f"phase {t['phase']}: {key} {t.get(key)} on the target, {h.get(key)} on the host")
    t_err = {fields(l)["errors"]: fields(l) for l in target if l.startswith("errors=")}
    h_err = {fields(l)["errors"]: fields(l) for l in host if l.startswith("errors=")}
    if sorted(t_err) != sorted(h_err):
        failures.append(f"error lines differ: {sorted(t_err)} vs {sorted(h_err)}")
    # Cumulative errors within 0.5 % + 0.01, final errors within 0.002 (mm or degrees).
    worst = {"cumulative": (0.0, 0.0, ""), "final": (0.0, 0.0, "")}  # largest |difference|, its relative, where
    for name in sorted(set(t_err) & set(h_err)):
        for key, rel, absolute in (("cumulative", 0.005, 0.01), ("final", 0.0, 0.002)):
            tv = [float(v) for v in t_err[name][key].split(",")]
            hv = [float(v) for v in h_err[name][key].split(",")]
            for axis, (x, y) in enumerate(zip(tv, hv)):
                if abs(x - y) > worst[key][0]:
                    worst[key] = (abs(x - y), abs(x - y) / abs(y) if y else 0.0, f"{name} axis {axis}: {x} vs {y}")
                if abs(x - y) > rel * abs(y) + absolute:
                    failures.append(f"{name} {key} axis {axis}: {x} on the target, {y} on the host")
    c, f = worst["cumulative"], worst["final"]
    print(f"target vs host: same phases, cycles and transitions; largest cumulative-error difference {c[0]:.4f} "
          f"({100 * c[1]:.2f} %, {c[2]}), largest final-error difference {f[0]:.4f} ({f[2]}) (mm, deg)")
    ipc = [fields(l) for l in target if l.startswith("instructions_per_cycle")]
    if not ipc:
        failures.append("the image printed no instructions_per_cycle line")
    elif a.max_mean_instructions is not None:
        budget = a.max_mean_instructions
        means = [("the run", int(ipc[0]["mean"]))]
        means += [(p["phase"], int(p["instructions_mean"])) for p in t_phases if p["phase"] in ("move_mpc", "move_pi")]
        for what, mean in means:
            print(f"instructions per cycle, mean of {what}: {mean} (budget {budget})")
            if mean > budget:
                failures.append(f"mean of {what}: {mean} instructions per cycle exceeds {budget}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"run": ipc[0] if ipc else None, "budget": a.max_mean_instructions, "failures": failures,
                       "phases": [{k: p[k] for k in p if k != "transitions"} for p in t_phases]}, f, indent=1)
    for f in failures:
        print("FAILED: " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
