"""sixdof-sim under bad input (README "Exit codes"; tests/tools/bad_input.py runs these)."""
import json

import os
import signal

from bad_input import Case, edit


def scenario(ctx, *edits):
    """tools/scenarios/paper.toml with absolute paths and each (old, new) edit applied (old must exist)."""
    return edit(ctx.text("tools/scenarios/paper.toml").replace('"../../', '"' + ctx.src + "/"), *edits)


def cases(ctx):
    sim = "sixdof-sim"
    previous = {"out.csv": "t,previous\n", "out.json": "{\"previous\": true}\n"}
    keep = ["--csv", "out.csv", "--json", "out.json"]

    def bad(name, edits, *stderr):
        files = dict(previous, **{"s.toml": scenario(ctx, *edits)})
        return Case(name, [sim, "--scenario", "s.toml"] + keep, 2, ["s.toml"] + list(stderr), files=files, timeout=20)

    def not_a_summary(r):
        return None if json.loads(r.stdout)["ok"] else "the run did not complete"

    long_run = scenario(ctx, ("settle = 1.0", "settle = 3600.0"), ("ts = 0.1 ", "ts = 0.004 "))
    deep = ".".join(["a"] * 50000) + " = 1\n"
    out = [
        Case("sim: SIGTERM during a run removes its temporary files and keeps the previous outputs",
             [sim, "--scenario", "s.toml", "--controller", "pi"] + keep, 0,
             files=dict(previous, **{"s.toml": long_run}), kill_after=2.0, kill_signal=signal.SIGTERM),
        Case("sim: SIGINT likewise", [sim, "--scenario", "s.toml", "--controller", "pi"] + keep, 0,
             files=dict(previous, **{"s.toml": long_run}), kill_after=2.0, kill_signal=signal.SIGINT),
        Case("sim: a key of 50000 dotted parts (a stack overflow in the TOML parser) is refused",
             [sim, "--scenario", "s.toml"] + keep, 2, ["s.toml:1", "dotted parts"], files=dict(previous, **{"s.toml": deep})),
        Case("sim: /dev/zero as the gain table does not read for ever", [sim, "--scenario", "s.toml", "--gains",
             "/dev/zero"] + keep, 2, ["/dev/zero", "not a regular file"], files=dict(previous, **{"s.toml": scenario(ctx)})),
        Case("sim: --csv over the scenario", [sim, "--scenario", "s.toml", "--csv", "s.toml"], 2,
             ["--scenario and --csv name the same file"], files={"s.toml": scenario(ctx)}),
        Case("sim: --csv and --json naming one file", [sim, "--scenario", "s.toml", "--csv", "o", "--json", "o"], 2,
             ["--csv and --json name the same file"], files={"s.toml": scenario(ctx), "o": "previous\n"}),
        Case("sim: a NUL in a path is refused, not cut short", [sim, "--scenario", "s.toml"], 2,
             ["[scenario] platform", "NUL"], files={"s.toml": scenario(ctx, ('platform = "' + ctx.src +
             '/firmware/config/default.toml"', 'platform = "' + ctx.src + '/firmware/config/default.toml\\u0000x"'))}),
        Case("sim: through a symbolic link the file it names is replaced, not the link",
             [sim, "--scenario", "s.toml", "--json", "link.json"], 0,
             files={"s.toml": scenario(ctx), "target.json": "previous\n"}, links={"link.json": "target.json"},
             unchanged=[],
             check=lambda r: None if os.path.islink(r.folder + "/link.json") and
             os.path.getsize(r.folder + "/target.json") > 100 else "the link was replaced"),
    ]
    return out + [
        Case("sim: the paper's scenario runs and writes both outputs", [sim, "--scenario", "s.toml"] + keep, 0,
             files={"s.toml": scenario(ctx)}, unchanged=[], check=not_a_summary),
        Case("sim: --help exits 0", [sim, "--help"], 0, stdout=["--scenario"]),
        Case("sim: an unknown option is bad usage, not CLI11's own code", [sim, "--scenario", "s.toml", "--bogus"], 2,
             ["--bogus"], files={"s.toml": scenario(ctx)}),
        Case("sim: a missing scenario", [sim, "--scenario", "nope.toml"], 2, ["--scenario", "nope.toml"]),
        bad("sim: settle = 1e6 is refused, not simulated for an hour", [("settle = 1.0", "settle = 1e6")],
            "[scenario] settle", "3600"),
        bad("sim: settle = 1e300 does not overflow into ok with zero errors", [("settle = 1.0", "settle = 1e300")],
            "[scenario] settle"),
        bad("sim: a hold of 1e6 s", [("hold = 0.0", "hold = 1e6")], "hold", "3600"),
        bad("sim: planning limits so small the run would take years",
            [("max_velocity = [0.05, 0.05, 0.05, 0.10, 0.10, 0.10]",
              "max_velocity = [1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6]")], "periods", "limit"),
        bad("sim: a planning limit of 0", [("max_velocity = [0.05,", "max_velocity = [0.0,")], "max_velocity"),
        bad("sim: ts = 0", [("ts = 0.1 ", "ts = 0.0 ")], "[scenario] ts", "from 0.0001 to 1 s"),
        bad("sim: ts = 1e-300 (millions of periods)", [("ts = 0.1 ", "ts = 1e-300 ")], "[scenario] ts"),
        bad("sim: 1e400 is a TOML error with its line", [("settle = 1.0", "settle = 1e400")], "1e400", "out of range"),
        bad("sim: kp = 1e308", [("kp = [8.0,", "kp = [1e308,")], "[pi]", "1e+308"),
        bad("sim: a plant path naming a directory does not fall back to the default plant",
            [('plant = "' + ctx.src + '/ports/sim/plant.toml"', 'plant = "' + ctx.src + '/ports/sim"')],
            "ports/sim", "directory"),
        bad("sim: gains naming a directory",
            [('gains = "' + ctx.src + '/firmware/generated/paper/gain_table.bin"',
              'gains = "' + ctx.src + '/firmware/generated"')], "firmware/generated", "directory"),
        bad("sim: [[pi]], an array of one table, is not taken for [pi]", [("\n[pi]\n", "\n[[pi]]\n")], "[pi]",
            "not an array of tables"),
        Case("sim: --csv '' (an empty name) is refused, not ignored", [sim, "--scenario", "s.toml", "--csv", ""], 2,
             ["--csv: an empty value"], files={"s.toml": scenario(ctx)}),
        Case("sim: a newline in a file name cannot forge a second line of the message",
             [sim, "--scenario", "s.toml", "--json", "no/such\nsixdof-sim: fine.json"], 2, ["no/such\\nsixdof-sim"],
             files={"s.toml": scenario(ctx)}),
        bad("sim: an unknown key", [("settle = 1.0", "settle = 1.0\nsetle = 2.0")], "unknown key 'setle'"),
        Case("sim: --csv in a folder that does not exist: refused before the run",
             [sim, "--scenario", "s.toml", "--csv", "no/such/folder/x.csv", "--json", "out.json"], 2,
             ["no/such/folder/x.csv"], files=dict(previous, **{"s.toml": scenario(ctx)})),
        Case("sim: --json naming a directory", [sim, "--scenario", "s.toml", "--json", "."], 2,
             ["is a directory"], files={"s.toml": scenario(ctx)}),
        Case("sim: a full disk (/dev/full) is a write error, not exit 0", [sim, "--scenario", "s.toml", "--csv",
             "/dev/full"], 2, ["/dev/full", "No space left"], files={"s.toml": scenario(ctx)}),
        Case("sim: a corrupt gain table keeps the previous outputs", [sim, "--scenario", "s.toml", "--gains", "t.bin"]
             + keep, 2, ["t.bin"], files=dict(previous, **{"s.toml": scenario(ctx), "t.bin": b"SXGT" + b"\0" * 60})),
    ]
