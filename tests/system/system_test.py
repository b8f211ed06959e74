#!/usr/bin/python3
"""System tests (label `system`): sixdof-host, sixdof-drivesim and sixdof-ctl as separate processes on
vcan0, the bus recorded with `candump -L`. Each case starts its own processes, acts through sixdof-ctl,
cansend, cangen, kill and `ip link`, and asserts on what the programs said and on the recorded log.
tests/system/README.md lists the cases; tests/system/with_vcan.sh provides vcan0.

usage: system_test.py --tools BUILD/tools --case NAME [--iface vcan0] [--keep DIR]
Timing: on the running kernel the cases assert the firmware's own periods; in a VM the programs run
with a longer drive timeout (tools/host/can_rig.py says why) and the assertions count periods instead of
microseconds where a stall would decide them. The figures a case measured go to stdout.
"""
import argparse
import csv
import io
import math
import os
import re
import signal
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                                "tools", "host"))
from can_rig import IN_VM, VM_KEYS, Failure, Rig, check, read_log  # noqa: E402

TS_US = 4000                 # the default image's control period
# 3 x the drives' heartbeat period (50 ms, in a VM can_rig's VM_KEYS): the master's supervision
HEARTBEAT_TIMEOUT_US = 3000 * (VM_KEYS["heartbeat_ms"] if IN_VM else 50)
NODES = range(1, 7)
STALL_US = 150000 if IN_VM else 50000  # slack for a scheduling stall where a time is asserted


def first(frames, predicate, after=0):
    for i in range(after, len(frames)):
        if predicate(frames[i]):
            return i
    return None


def controlword(f):
    return f.u16(0)


def is_rpdo1(f):
    return 0x201 <= f.id <= 0x206


def is_sync(f):
    return f.id == 0x080 and len(f.data) == 0


def status_state(f):
    return f.data[0] if f.id == 0x041 else None


def parse_final_error(out):
    m = re.search(r"final error x (\S+) y (\S+) z (\S+) roll (\S+) pitch (\S+) yaw (\S+)", out)
    check(m is not None, f"no final error in {out!r}")
    return [float(v) for v in m.groups()]


# ---- the cases --------------------------------------------------------------------------------------

def case_boot(rig):
    """The boot sequence in order, the SYNC period, the PDOs as the master configured them."""
    rig.start()
    time.sleep(1.0)  # a steady stretch of cycles at rest, and the drives asked by SDO as another tool would
    for n in NODES:
        subprocess.run(["cansend", rig.iface, f"{0x600 + n:03X}#4064600000000000"], check=True)  # 0x6064
        subprocess.run(["cansend", rig.iface, f"{0x600 + n:03X}#4041600000000000"], check=True)  # 0x6041
    time.sleep(1.0)
    rig.stop()
    f = rig.frames()
    reset = first(f, lambda x: x.id == 0x000 and x.data[:1] in (b"\x81", b"\x82"))
    check(reset is not None, "no NMT reset from the master")
    boots = {n: first(f, lambda x, n=n: x.id == 0x700 + n and x.data == b"\x00", reset) for n in NODES}
    check(all(i is not None for i in boots.values()), f"boot-ups after the NMT reset: {boots}")
    start = first(f, lambda x: x.id == 0x000 and x.data[:1] == b"\x01", reset)
    check(start is not None, "no NMT start")
    for n in NODES:
        sdo = [i for i in range(reset, start) if f[i].id == 0x600 + n]
        check(sdo and boots[n] < sdo[0], f"node {n}: no SDO configuration between boot-up and NMT start")
        later = [x for x in f[start:] if x.id == 0x600 + n]
        check(len(later) == 2, f"node {n}: {len(later)} SDO requests after NMT start (the test's own 2 expected)")
        answers = [x for x in f if x.id == 0x580 + n]
        check(all(a.data[0] != 0x80 for a in answers), f"node {n}: an SDO abort")
    # What the master mapped (0x1600 RPDO1, 0x1A00 TPDO1): the PDO lengths follow from it.
    def mapped_bytes(n, index):
        entries = {}
        for x in f:
            if x.id == 0x600 + n and x.data[0] & 0xE0 == 0x20 and x.data[1] | x.data[2] << 8 == index:
                entries[x.data[3]] = int.from_bytes(x.data[4:8], "little")
        count = entries.get(0, 0)
        return sum((entries[s] & 0xFF) // 8 for s in range(1, count + 1))
    for n in NODES:
        rx, tx = mapped_bytes(n, 0x1600), mapped_bytes(n, 0x1A00)
        check(rx > 0 and tx > 0, f"node {n}: no PDO mapping written")
        rpdos = [x for x in f[start:] if x.id == 0x200 + n]
        tpdos = [x for x in f[start:] if x.id == 0x180 + n]
        check(rpdos and all(len(x.data) == rx for x in rpdos), f"node {n}: RPDO1 not {rx} bytes as mapped")
        check(tpdos and all(len(x.data) == tx for x in tpdos), f"node {n}: TPDO1 not {tx} bytes as mapped")
        words = []
        for x in rpdos:
            if not words or words[-1] != controlword(x):
                words.append(controlword(x))
        check(words[:3] == [0x0006, 0x0007, 0x000F], f"node {n}: controlword steps {[hex(w) for w in words[:4]]}")
    # The SYNC period over the last second (at rest): mean within 1 % of ts.
    syncs = [x.t for x in f if is_sync(x)]
    tail = [t for t in syncs if t >= syncs[-1] - 1000000]
    gaps = [b - a for a, b in zip(tail, tail[1:])]
    if IN_VM:  # a stalled VM skips periods: those gaps are the host's late periods, the rest the timer's
        late = [i for i, g in enumerate(gaps) if g > 1.5 * TS_US]
        late_counted = rig.host_stats()["late_periods"]
        check(len(late) <= late_counted, f"{len(late)} SYNC gaps over 1.5 ts, the host counted {late_counted}")
        # The timer keeps absolute deadlines, so the gap after a late one is short by as much: both go.
        gone = set(late) | {i + 1 for i in late}
        gaps = [g for i, g in enumerate(gaps) if i not in gone]
    mean = sum(gaps) / len(gaps)
    print(f"SYNC: {len(syncs)} frames, mean period over the last second {mean:.1f} us (ts {TS_US} us)")
    check(abs(mean - TS_US) <= 0.01 * TS_US, f"SYNC period mean {mean:.1f} us is not within 1 % of {TS_US} us")
    # Every SYNC of the last second answered by each drive's TPDO1: before the next SYNC on the running
    # kernel; in a VM, one TPDO1 per SYNC (an answer may come a few periods late).
    last = [i for i, x in enumerate(f) if is_sync(x) and x.t >= tail[0]]
    if IN_VM:
        for n in NODES:
            answers = sum(1 for x in f[last[0]:last[-1]] if x.id == 0x180 + n)
            check(abs(answers - (len(last) - 1)) <= 2, f"node {n}: {answers} TPDO1 for {len(last) - 1} SYNCs")
    else:
        for a, b in zip(last, last[1:]):
            answered = {x.id - 0x180 for x in f[a:b] if 0x181 <= x.id <= 0x186}
            check(answered == set(NODES), f"SYNC at {f[a].t}: TPDO1 from {sorted(answered)} only")
    # The PDO contents as mapped, against the drives' own SDO answers: TPDO1's position actual (i32, bytes
    # 0-3) is the 0x6064 the drive uploads, within what the platform holding at rest moves between the two
    # frames; TPDO2's statusword (u16) is its 0x6041, Operation Enabled (xxxx xxxx x01x 0111).
    for n in NODES:
        for index, cob, size in ((0x6064, 0x180, 4), (0x6041, 0x280, 2)):
            a = first(f, lambda x: x.id == 0x580 + n and x.data[1] | x.data[2] << 8 == index, start)
            check(a is not None and f[a].data[0] & 0xE0 == 0x40, f"node {n}: no SDO answer for {index:#06x}")
            sdo = int.from_bytes(f[a].data[4:4 + size], "little", signed=size == 4)
            before = [x for x in f[:a] if x.id == cob + n]
            check(before, f"node {n}: no PDO {cob + n:#05x} before the SDO answer")
            pdo = int.from_bytes(before[-1].data[0:size], "little", signed=size == 4)
            if size == 4:
                check(abs(pdo - sdo) <= 20, f"node {n}: TPDO1 position {pdo}, SDO 0x6064 {sdo}")
            else:
                check(pdo == sdo and sdo & 0x006F == 0x0027, f"node {n}: TPDO2 statusword {pdo:#06x}, SDO {sdo:#06x}")
        vel = [int.from_bytes(x.data[4:8], "little", signed=True) for x in f[last[0]:last[-1]] if x.id == 0x180 + n]
        check(max(abs(v) for v in vel) <= 2000, f"node {n}: velocity actual {max(vel, key=abs)} counts/s at rest")
    check(rig.procs["host"].returncode == 0, "sixdof-host did not exit 0 on SIGTERM")


def case_move(rig):
    """A move converges within the in-position window (1 mm, 0.2 deg) and reports its final error."""
    rig.start()
    rc, out, err = rig.ctl("move", "20,-10,15,2,-1,3")
    print(out.strip())
    check(rc == 0, f"move exit {rc}: {err}")
    e = parse_final_error(out)
    check(all(abs(v) <= 1.0 for v in e[:3]) and all(abs(v) <= 0.2 for v in e[3:]), f"final error {e}")
    # The firmware's in-position flag also wants the pose rate below 5 mm/s; in a VM a TPDO that comes a
    # period late makes the rate estimate jump, so there only the final error above decides.
    check(IN_VM or ("in position" in out and "NOT" not in out), "not in position")
    rc, out, err = rig.ctl("move", "--absolute", "0,0,540,0,0,0", "--speed", "0.5")
    check(rc == 0, f"absolute move exit {rc}: {err}")
    rig.stop()


def moving(rig, speed="0.1"):
    """A long move in the background (the platform is moving when this returns): 80 mm in x, about 4 s at
    the default speed."""
    start = len(rig.frames())
    p = rig.ctl_background("move", "80,0,0,0,0,0", "--speed", speed)
    deadline = time.time() + 10
    while time.time() < deadline:  # a Status frame with state Moving (5) on the recorded bus
        if any(status_state(x) == 5 for x in rig.frames()[start:]):
            return p
        time.sleep(0.1)
    raise Failure("the platform did not start moving")


def case_estop(rig):
    """An E-stop: every RPDO carries quick stop within one period."""
    rig.start()
    mover = moving(rig)
    rc, out, err = rig.ctl("estop")
    check(rc == 0, f"estop exit {rc}: {err}")
    check(mover.wait(timeout=10) == 3, "the interrupted move did not exit 3 (fault)")
    rig.stop()
    f = rig.frames()
    e = first(f, lambda x: x.id == 0x010)
    check(e is not None, "no E-stop frame on the bus")
    # Within one period: every RPDO after the first SYNC that follows the E-stop frame (the end of the
    # cycle that was on the bus when it came) carries quick stop (controlword xxxx xxxx x0xx x01x).
    s = first(f, is_sync, e)
    check(s is not None, "no SYNC after the E-stop")
    late = [x for x in f[s:] if is_rpdo1(x) and controlword(x) & 0x0007 != 0x0002]
    check(not late, f"RPDO without quick stop {late[0].t - f[e].t if late else 0} us after the E-stop")
    q = first(f, lambda x: is_rpdo1(x) and controlword(x) & 0x0007 == 0x0002, e)
    print(f"E-stop frame to the first quick-stop RPDO: {f[q].t - f[e].t} us (one period: {TS_US} us)")
    if not IN_VM:
        check(f[q].t - f[e].t <= TS_US + 2000, "quick stop later than one period after the E-stop")


def case_drivesim_killed(rig):
    """The drives vanish mid-move: the host faults within its heartbeat timeout."""
    rig.start()
    mover = moving(rig)
    rig.procs["drivesim"].kill()
    rig.procs["drivesim"].wait()
    check(mover.wait(timeout=10) == 3, "the interrupted move did not exit 3 (fault)")
    rc, out, err = rig.ctl("status")
    check(rc == 3 and "state Fault" in out, f"status after the drives vanished: {rc} {out}")
    rig.stop()
    f = rig.frames()
    last_drive = max(i for i, x in enumerate(f) if 0x181 <= x.id <= 0x186 or 0x701 <= x.id <= 0x706)
    fault = first(f, lambda x: status_state(x) == 8, last_drive)
    check(fault is not None, "no Status with state Fault after the drives vanished")
    delay = f[fault].t - f[last_drive].t
    print(f"last drive frame to Status Fault: {delay} us ({out.strip()})")
    check(delay <= HEARTBEAT_TIMEOUT_US + STALL_US, f"fault {delay} us after the drives vanished")


def case_link_down(rig):
    """`ip link set down` mid-move faults the host (BusDown); after up and reset it moves again."""
    rig.host_args += ["--log", os.path.join(rig.work, "host.log")]
    rig.start()
    mover = moving(rig)
    subprocess.run(["ip", "link", "set", rig.iface, "down"], check=True)
    time.sleep(0.5)
    subprocess.run(["ip", "link", "set", rig.iface, "up"], check=True)
    mover.wait(timeout=10)
    time.sleep(0.3)
    rc, out, err = rig.ctl("status")
    print(out.strip())
    check(rc == 3 and "fault BusDown" in out, f"status after the link came back: {rc} {out} {err}")
    rc, out, err = rig.ctl("reset")
    check(rc == 0 and "state Disarmed" in out, f"reset: {rc} {out} {err}")
    rc, out, err = rig.ctl("move", "5,0,0,0,0,0")
    check(rc == 0, f"move after the reset: {rc} {err}")
    rig.stop()


def case_sigterm(rig):
    """SIGTERM to the host mid-move: quick stop to every drive, a last Status, exit 0."""
    rig.host_args += ["--log", os.path.join(rig.work, "host.log")]
    rig.start()
    mover = moving(rig)
    check(rig.stop_host() == 0, "sixdof-host did not exit 0 on SIGTERM")
    mover.wait(timeout=10)
    time.sleep(0.3)
    rig.stop()
    with open(os.path.join(rig.work, "host.log")) as log:
        check(log.read().endswith("\n"), "the frame log closed on SIGTERM ends in the middle of a line")
    f = read_log(os.path.join(rig.work, "host.log"))
    sent = [x for x in f if is_rpdo1(x)]
    last_six = {x.id: controlword(x) for x in sent[-6:]}
    check(sorted(last_six) == [0x200 + n for n in NODES], f"the last RPDOs did not go to all six drives: {last_six}")
    check(all(w & 0x0007 == 0x0002 for w in last_six.values()), f"last controlwords {last_six}: not quick stop")
    statuses = [x for x in f if x.id == 0x041]
    check(statuses and statuses[-1].data[0] == 9, "the last Status is not EStop")
    bus = rig.frames()
    after = [x for x in bus if 0x281 <= x.id <= 0x286 and x.t > statuses[-1].t]
    # Statusword: quick stop active xxxx xxxx x00x 0111, switch on disabled xxxx xxxx x1xx 0000.
    stopped = {x.id - 0x280 for x in after if x.u16(0) & 0x006F == 0x0007 or x.u16(0) & 0x004F == 0x0040}
    print(f"drives that reported quick stop / switch on disabled after the host left: {sorted(stopped)}")
    check(stopped == set(NODES), "not every drive reported it stopped")


def case_killed(rig):
    """kill -9 mid-move to sixdof-host (with --log) and to a `sixdof-ctl record`: each file ends with its
    last complete line, holds everything up to its last flush (every second), and reads back with the
    project's reader, with canplayer and with a CSV parser; a second recording stopped by SIGTERM ends
    with its last row."""
    host_log, killed_csv, termed_csv = (os.path.join(rig.work, n) for n in ("host.log", "killed.csv", "term.csv"))
    rig.host_args += ["--log", host_log]
    rig.start()
    killed = rig.ctl_background("record", killed_csv)
    termed = rig.ctl_background("record", termed_csv)
    mover = moving(rig, speed="0.05")  # about 8 s: still moving 2.5 s after a slow VM saw it start
    time.sleep(2.5)
    kill_us = int(time.time() * 1e6)
    for p in (killed, rig.procs["host"]):
        p.kill()
        p.wait(timeout=10)
    termed.send_signal(signal.SIGTERM)
    check(termed.wait(timeout=10) == 0, "sixdof-ctl record did not exit 0 on SIGTERM")
    # The move's client notices the controller is gone: no Status for its --timeout (1 s), exit 4.
    code = mover.wait(timeout=10)
    check(code == 4, f"the move did not exit 4 when the controller went silent (exit {code}, stderr "
                     f"{mover.stderr.read()[-600:]!r})")
    rig.stop()
    with open(host_log) as f:
        text = f.read()
    check(text.endswith("\n"), "the frame log ends in the middle of a line")
    frames = read_log(host_log)  # the project's reader: every line a candump -L line
    check(len(frames) == text.count("\n"), "a line of the frame log did not parse")
    behind = kill_us - frames[-1].t
    print(f"frame log: {len(frames)} frames, the last {behind / 1e6:.2f} s before kill -9")
    check(behind <= 1000000 + 2 * STALL_US, f"the frame log ends {behind} us before the kill: a flush was missed")
    r = subprocess.run(["canplayer", "-I", host_log, f"{rig.iface}={rig.iface}"], capture_output=True, text=True,
                       timeout=60)
    check(r.returncode == 0, f"canplayer could not replay the frame log: {r.stderr.strip()}")
    for path, how in ((killed_csv, "kill -9"), (termed_csv, "SIGTERM")):
        with open(path, newline="") as f:
            text = f.read()
        check(text.endswith("\n"), f"the recording stopped by {how} ends in the middle of a line")
        rows = list(csv.reader(io.StringIO(text)))
        check(rows[0][:2] == ["t", "ref_x"] and len(rows) > 10, f"{how}: {len(rows)} rows, header {rows[0]}")
        for n, row in enumerate(rows[1:], 2):
            check(len(row) == len(rows[0]) and all(math.isfinite(float(v)) for v in row[:13]),
                  f"{path}:{n}: not a recording row: {row}")
        print(f"recording stopped by {how}: {len(rows) - 1} rows up to t = {rows[-1][0]} s")


def case_malformed(rig):
    """A malformed ModeCommand (DLC 1) is answered Malformed and changes nothing."""
    rig.start()
    rc, before, _ = rig.ctl("status")
    subprocess.run(["cansend", rig.iface, "028#04"], check=True)
    time.sleep(0.2)
    rc2, after, _ = rig.ctl("status")
    rig.stop()
    check(before.splitlines()[0] == after.splitlines()[0], f"status changed: {before!r} -> {after!r}")
    f = rig.frames()
    bad = first(f, lambda x: x.id == 0x028 and len(x.data) == 1)
    ack = first(f, lambda x: x.id == 0x040 and (x.u16(0) & 0x7FF) == 0x028, bad)
    check(ack is not None, "no CommandAck for the malformed frame")
    check(f[ack].data[2] == 4 and not (f[ack].data[1] & 0x08), f"ack {f[ack].data.hex()}: not refused Malformed")


def case_flood(rig):
    """cangen at full rate, first on an identifier nobody accepts (the kernel filters it), then on the
    supervisor heartbeat's (every frame reaches the App): the host does not crash, nothing changes, and
    every late period is counted."""
    rig.start()
    for argv in (["-I", "7FF"], ["-I", "020", "-L", "1"]):
        flood = subprocess.Popen(["cangen", rig.iface, "-g", "0", "-p", "1"] + argv, stdout=subprocess.DEVNULL,
                                 stderr=subprocess.DEVNULL)
        time.sleep(2.0)
        flood.terminate()
        flood.wait()
    rc, out, err = rig.ctl("status")
    check(rc == 0 and "state Disarmed" in out, f"status after the flood: {rc} {out} {err}")
    check(rig.stop_host() == 0, "sixdof-host did not exit 0 after the flood")
    rig.stop()
    s = rig.host_stats()
    flooded = sum(1 for x in rig.frames() if x.id in (0x7FF, 0x020))
    print(f"flood: {flooded} frames on the bus, {s['frames_received']} received by the host; periods p99 "
          f"{s['period']['p99_us']} us, max {s['period']['max_us']} us; late periods {s['late_periods']}, "
          f"counted overruns {s['app_overruns']}; kernel drops {s['rx_overruns']}")
    check(flooded > 1000, "cangen did not flood the bus")
    check(s["late_periods"] <= s["app_overruns"], "late periods the overrun counter does not admit")


def status_pose(out):
    """The six numbers of `sixdof-ctl status`'s pose line (mm, deg)."""
    m = re.search(r"pose x (\S+) y (\S+) z (\S+) roll (\S+) pitch (\S+) yaw (\S+)", out)
    check(m is not None, f"no pose in: {out}")
    return [float(v) for v in m.groups()]


def case_operator(rig):
    """Operating like an industrial hexapod through sixdof-ctl (issue 14): the pivot set and shown, a
    rotation about it (the operator position stays, the legs move), soft limits and the reachability
    query, a scripted jog, the leg lengths and drive states (re-targeting: case_retarget)."""
    rig.start()
    rc, out, err = rig.ctl("pivot", "0,0,100")
    check(rc == 0 and "z 100.000" in out, f"pivot set: exit {rc}: {out} {err}")
    rc, out, err = rig.ctl("pivot")
    check(rc == 0 and "pivot x 0.000 y 0.000 z 100.000" in out, f"pivot shown: {out} {err}")
    rc, out, err = rig.ctl("legs")
    check(rc == 0, f"legs exit {rc}: {err}")
    legs_before = [float(v) for v in re.findall(r"\d (\d+\.\d+)", out)]
    check(len(legs_before) == 6 and all(300 < v < 1000 for v in legs_before), f"legs: {out}")
    rc, out, err = rig.ctl("status")
    before = status_pose(out)
    rc, out, err = rig.ctl("move", "0,0,0,3,-2,4")  # about the pivot
    print(out.strip())
    check(rc == 0 and "result " in out, f"rotation about the pivot: exit {rc}: {out} {err}")
    rc, out, err = rig.ctl("status")
    after = status_pose(out)
    # As in case_move: in a VM a late TPDO can end a move by its settling time, a little short.
    linear, angular = (1.0, 0.2) if IN_VM else (0.05, 0.01)
    check(all(abs(after[i] - before[i]) < linear for i in range(3)), f"the operator position moved: {before} -> {after}")
    check(abs(after[3] - before[3] - 3) < angular and abs(after[4] - before[4] + 2) < angular and
          abs(after[5] - before[5] - 4) < angular, f"rotation {before} -> {after}")
    rc, out, err = rig.ctl("legs")
    legs_after = [float(v) for v in re.findall(r"\d (\d+\.\d+)", out)]
    check(max(abs(a - b) for a, b in zip(legs_after, legs_before)) > 1.0, f"the legs did not move: {out}")
    # Soft limits: x within ±5 mm of where the platform is; a move 10 mm out is unreachable, 2 mm is not.
    x = after[0]
    rc, out, err = rig.ctl("limits", "x", f"{x - 5:.3f}", f"{x + 5:.3f}")
    check(rc == 0, f"limits set: exit {rc}: {out} {err}")
    rc, out, err = rig.ctl("check", "10,0,0,0,0,0")
    print(out.strip())
    check(rc == 1 and "SoftLimit x" in out, f"check beyond the soft limit: exit {rc}: {out} {err}")
    rc, out, err = rig.ctl("check", "2,0,0,0,0,0")
    check(rc == 0 and "reachable" in out, f"check inside: exit {rc}: {out} {err}")
    rc, out, err = rig.ctl("limits", "x", f"{x - 90:.3f}", f"{x + 90:.3f}")
    check(rc == 0, f"limits widened: exit {rc}: {out} {err}")
    # A scripted jog: +x for one second, then quit.
    rc, out, err = rig.ctl("status")
    before = status_pose(out)
    script = os.path.join(rig.work, "jog.txt")
    with open(script, "w") as f:
        f.write("".join(f"{0.05 * k:.2f} d\n" for k in range(20)) + "1.80 quit\n")
    rc, out, err = rig.ctl("jog", "--script", script, "--speed", "0.2")
    check(rc == 0, f"jog exit {rc}: {out} {err}")
    rc, out, err = rig.ctl("status")
    after = status_pose(out)
    check(after[0] - before[0] > 10 and abs(after[1] - before[1]) < 0.5, f"jog +x: {before} -> {after}")
    rc, out, err = rig.ctl("drives")
    check(rc == 0 and out.count("OperationEnabled") == 6, f"drives: {out} {err}")
    rig.stop()


def case_retarget(rig):
    """Re-targeting in motion through two sixdof-ctl: one moves 80 mm along x at 0.1, a second, started
    while it runs, sends a new absolute target at 0.3; the platform goes there without stopping first, the second exits
    0 in position and the first exits 0 saying which move took it over."""
    rig.start()
    rc, out, err = rig.ctl("status")
    check(rc == 0, f"status exit {rc}: {err}")
    start = status_pose(out)
    target = [start[0] + 10, start[1] + 30, start[2] + 10, start[3], start[4], start[5] + 2]
    frames_before = len(rig.frames())
    mover = moving(rig)  # about 4 s: a sixdof-ctl under ASan in a VM takes a second or two to start
    rc, out, err = rig.ctl("move", "--absolute", ",".join(f"{v:.3f}" for v in target), "--speed", "0.3")
    print(out.strip())
    check(rc == 0 and "result " in out, f"the re-targeting move: exit {rc}: {out} {err}")
    try:
        first_rc = mover.wait(timeout=15)
    except subprocess.TimeoutExpired:
        mover.kill()
        raise Failure("the re-targeted sixdof-ctl did not exit")
    first_out = mover.stdout.read() if mover.stdout else ""
    print(first_out.strip())
    check(first_rc == 0 and "re-targeted by move" in first_out, f"the first move: exit {first_rc}: {first_out}")
    rc, out, err = rig.ctl("status")
    reached = status_pose(out)
    linear, angular = (1.0, 0.2) if IN_VM else (0.05, 0.01)
    check(all(abs(reached[i] - target[i]) < (linear if i < 3 else angular) for i in range(6)),
          f"not at the new target: {reached} (target {target})")
    # No stop in between: no Status says Armed (4, at rest) between the first and the last that says Moving (5).
    states = [status_state(x) for x in rig.frames()[frames_before:]]
    states = [s for s in states if s is not None]
    moving_at = [k for k, s in enumerate(states) if s == 5]
    check(moving_at and 4 not in states[moving_at[0]:moving_at[-1]], "the platform stopped between the moves")
    print(f"{len(moving_at)} Status frames said Moving, none Armed (at rest) between them")
    rig.stop()


CASES = {name[5:]: fn for name, fn in globals().items() if name.startswith("case_")}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tools", required=True)
    ap.add_argument("--case", required=True, choices=sorted(CASES))
    ap.add_argument("--iface", default="vcan0")
    ap.add_argument("--keep", help="keep the logs in this folder")
    a = ap.parse_args()
    if not os.path.exists(f"/sys/class/net/{a.iface}"):
        print(f"{a.iface} does not exist: run the label through tests/system/with_vcan.sh (skipped)")
        return 77  # CTest's SKIP_RETURN_CODE
    work = a.keep or tempfile.mkdtemp(prefix=f"sixdof-system-{a.case}-")
    os.makedirs(work, exist_ok=True)
    rig = Rig(os.path.abspath(a.tools), a.iface, work)
    try:
        CASES[a.case](rig)
    except Failure as e:
        print(f"FAILED {a.case}: {e} (logs in {work})", file=sys.stderr)
        for name in ("host", "drivesim"):
            path = os.path.join(work, name + ".out")
            if os.path.exists(path):
                print(f"--- {name}:\n" + open(path).read()[-3000:], file=sys.stderr)
        return 1
    finally:
        rig.stop()
    print(f"ok {a.case}")
    if not a.keep:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
