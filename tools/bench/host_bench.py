#!/usr/bin/python3
"""tools/sixdof bench host: sixdof-host with six simulated drives (sixdof-drivesim) on vcan0, at 250 Hz and
at 500 Hz, each beside the bare timerfd/epoll loop (sixdof-bench-bare-loop) measured right after it in
the same run; all three programs --realtime. Run inside tests/system/with_vcan.sh where the kernel has
no vcan (the figures are then the VM's, not the machine's: the table says which).

usage: host_bench.py --tools BUILD/tools [--seconds 60] [--out DIR]
Per rate: achieved rate, period p50/p99/max, late periods (> 1.5 ts) and missed ones, the App's compute
time per cycle (poll + tick), the bus load computed from the candump log (worst-case bit stuffing, as
hal::can_frame_bits) and the firmware's own figure. 500 Hz needs a platform file with [control]
bus_load_limit raised (the default's 0.5 refuses it): the benchmark writes one with ts = 0.002 and
bus_load_limit = 0.95; at 250 Hz it runs the default image (in a VM both with can_rig.vm_keys()).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "host"))
from can_rig import IN_VM, Failure, Rig, platform_file, vm_keys  # noqa: E402

BITRATE = 1000000


def frame_bits(f):
    n = len(f.data)
    extended = f.id > 0x7FF
    return (67 if extended else 47) + 8 * n + ((54 if extended else 34) + 8 * n - 1) // 4


def measure(tools, work, rate, seconds):
    os.makedirs(work, exist_ok=True)
    keys = vm_keys()
    if rate != 250:
        keys.update(ts=1.0 / rate, bus_load_limit=0.95)
    config = platform_file(work, f"platform-{rate}.toml", **keys) if keys else None
    rig = Rig(tools, "vcan0", work, config=config)
    try:
        rig.start()
        time.sleep(seconds)
    finally:
        rig.stop()
    host = rig.host_stats()
    frames = rig.frames()
    window = [f for f in frames if f.t >= frames[-1].t - seconds * 1e6]
    span_s = (window[-1].t - window[0].t) / 1e6
    host["log_bus_load"] = sum(frame_bits(f) for f in window) / span_s / BITRATE
    # candump is not real-time: where it could not keep up, the log lacks frames and its load is low.
    host["log_syncs"] = sum(1 for f in window if f.id == 0x080 and not f.data)
    host["log_complete"] = host["log_syncs"] >= 0.99 * host["rate_hz"] * span_s
    bare = subprocess.run([f"{tools}/bench/sixdof-bench-bare-loop", "--rate", str(rate), "--seconds", str(seconds),
                           "--realtime"], capture_output=True, text=True, check=True)
    return host, json.loads(bare.stdout)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tools", required=True)
    ap.add_argument("--seconds", type=float, default=60)
    ap.add_argument("--out", help="keep the logs and the figures (bench.json) here")
    a = ap.parse_args()
    work = a.out or tempfile.mkdtemp(prefix="sixdof-bench-host-")
    os.makedirs(work, exist_ok=True)
    where = os.environ.get("SIXDOF_VCAN_WAY", "kernel")
    print(f"== sixdof-host on vcan0 with six simulated drives, {a.seconds:g} s per rate "
          f"(measured {'in a VM: ' + where if IN_VM else 'on the running kernel'}; all --realtime)")
    results, failed = {}, {}  # a rate that fails is reported; the other one's figures are kept
    for rate in (250, 500):
        try:
            results[rate] = measure(os.path.abspath(a.tools), os.path.join(work, str(rate)), rate, a.seconds)
        except (Failure, subprocess.CalledProcessError) as e:
            print(f"host_bench: {rate} Hz: {e} (logs in {work})", file=sys.stderr)
            failed[rate] = str(e)
    if not results:
        return 1
    print(f"{'':26} |" + " |".join(f" {f'{r} Hz host':>12} {'bare loop':>10}" for r in results))

    def row(name, host, bare, fmt="{:12.0f}", bfmt="{:10.0f}"):
        cells = []
        for rate in results:
            h, b = results[rate]
            cells.append(fmt.format(host(h)) + " " + (bfmt.format(bare(b)) if bare else " " * 10))
        print(f"{name:26} | " + " | ".join(cells))

    row("achieved rate, Hz", lambda h: h["rate_hz"], lambda b: b["rate_hz"], "{:12.2f}", "{:10.2f}")
    for q in ("p50", "p99", "max"):
        row(f"period {q}, us", lambda h, q=q: h["period"][q + "_us"], lambda b, q=q: b["period"][q + "_us"])
    row("late periods (> 1.5 ts)", lambda h: h["late_periods"], None)
    row("missed periods", lambda h: h["missed_periods"], lambda b: b["missed_periods"])
    row("compute p50, us", lambda h: h["compute"]["p50_us"], None)
    row("compute p99, us", lambda h: h["compute"]["p99_us"], None)
    row("bus load from the log, %", lambda h: 100 * h["log_bus_load"], None, "{:12.1f}")
    row("bus load (firmware), %", lambda h: 100 * h["bus_load"], None, "{:12.1f}")
    for rate in results:
        h = results[rate][0]
        if not h["log_complete"]:
            print(f"{rate} Hz: the log is incomplete ({h['log_syncs']} SYNCs for {h['rate_hz']:.0f} Hz over the "
                  f"window): candump did not keep up, so its bus load is too low")
    ratios = {r: results[r][0]["period"]["p99_us"] / max(1, results[r][1]["period"]["p99_us"]) for r in results}
    states = {r: results[r][0]["state"] for r in results}
    print("p99 ratio host/bare: " + ", ".join(f"{r} Hz {ratios[r]:.3f}" for r in results) +
          " (DESIGN §8 target: <= 1.2); final state: " + ", ".join(f"{r} Hz {states[r]}" for r in results))
    with open(os.path.join(work, "bench.json"), "w") as f:
        json.dump({"where": where, "seconds": a.seconds, "failed": failed,
                   "rates": {r: {"host": h, "bare_loop": b} for r, (h, b) in results.items()}}, f, indent=1)
    print(f"figures and logs in {work}" + "".join(f"; {r} Hz not measured: {e}" for r, e in failed.items()))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
