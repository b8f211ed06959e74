"""sixdof-demo and sixdof-configgen under bad input (README "Exit codes"; tests/tools/bad_input.py)."""
from bad_input import Case
from cases_gaingen import tuning

PREVIOUS_DEMO = {"out/table1.json": "{\"previous\": true}\n", "out/comparison.json": "[]\n"}
PREVIOUS_CONFIG = {"c.hpp": "// previous header\n", "c.bin": b"previous block"}


def cases(ctx):
    demo, cg = "sixdof-demo", "sixdof-configgen"
    paper = ["--scenario", ctx.src + "/tools/scenarios/paper.toml", "--scoring",
             ctx.src + "/tools/scenarios/paper_heldout.toml"]
    return [
        Case("demo: --help exits 0", [demo, "--help"], 0, stdout=["--out"]),
        Case("demo: --out naming a file", [demo, "--out", "f.txt"], 2, ["f.txt", "not a directory"],
             files={"f.txt": "a file\n"}),
        Case("demo: --out under a file", [demo, "--out", "f.txt/x"], 2, ["f.txt/x"], files={"f.txt": "a file\n"}),
        Case("demo: --out /dev/null", [demo, "--out", "/dev/null"], 2, ["/dev/null"]),
        Case("demo: margins no controller can keep end in a message, not an abort",
             [demo, "--tuning", "t.toml", "--out", "out", "--evaluations", "20"] + paper, 2,
             ["no candidate", "[tuning.margins]"],
             files=dict(PREVIOUS_DEMO, **{"t.toml": tuning(ctx, ("gain = 2.0", "gain = 90.0"), evaluations=2000)}), timeout=120),
        Case("demo: a tuning file for another period", [demo, "--tuning", ctx.src + "/firmware/config/tuning.toml",
             "--out", "out"] + paper, 2, ["tuning.toml", "ts"], files=PREVIOUS_DEMO),
        Case("demo: kinematics with an unknown option", [demo, "kinematics", "--bogus"], 2, ["--bogus"]),
        Case("configgen: nothing to write", [cg], 2, ["nothing to write"]),
        Case("configgen: writes both outputs", [cg, "--out", "c.hpp", "--block", "c.bin"], 0, files=PREVIOUS_CONFIG,
             unchanged=[]),
        Case("configgen: --out in a missing folder writes neither output",
             [cg, "--out", "no/such/c.hpp", "--block", "c.bin"], 2, ["no/such/c.hpp"], files=PREVIOUS_CONFIG),
        Case("configgen: --block naming a directory writes neither output", [cg, "--out", "c.hpp", "--block", "."],
             2, ["is a directory"], files=PREVIOUS_CONFIG),
        Case("configgen: a named pipe as the platform file does not wait for a writer for ever",
             [cg, "--config", "pipe", "--block", "c.bin"], 2, ["pipe", "not a regular file"], files=PREVIOUS_CONFIG,
             fifos=["pipe"], timeout=10),
        Case("configgen: --block over --config", [cg, "--config", "p.toml", "--block", "p.toml"], 2,
             ["--config and --block name the same file"],
             files={"p.toml": ctx.text("firmware/config/default.toml")}),
        Case("demo: a named pipe as the tuning file", [demo, "--tuning", "pipe", "--out", "out"], 2,
             ["pipe", "not a regular file"], files=PREVIOUS_DEMO, fifos=["pipe"], timeout=10),
        Case("configgen: a full disk", [cg, "--block", "/dev/full"], 2, ["/dev/full", "No space left"]),
        Case("configgen: the bus-load message is readable", [cg, "--config", "p.toml", "--block", "c.bin"], 2,
             ["p.toml", "bus load", "% at ts = 0.0005 s, limit 50 %"],
             files=dict(PREVIOUS_CONFIG, **{"p.toml": ctx.text("firmware/config/default.toml").replace(
                 "ts = 0.004 ", "ts = 0.0005 ", 1)})),
    ]
