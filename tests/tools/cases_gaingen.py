"""sixdof-gaingen under bad input (README "Exit codes"; tests/tools/bad_input.py runs these)."""
from bad_input import Case

# What a previous tune left in the output folder: every case that fails must leave it exactly so.
PREVIOUS = {"out/gain_table.bin": b"previous table", "out/gain_table.hpp": "// previous header\n",
            "out/report.json": "{\"previous\": true}\n", "out/tune.jsonl": "{\"generation\": 1}\n"}


def tuning(ctx, *edits, evaluations=40):
    """tools/scenarios/paper_tuning.toml with an absolute scenario path, a budget and each edit."""
    return ctx.edited("tools/scenarios/paper_tuning.toml",
                      ('scenario = "paper.toml"', 'scenario = "' + ctx.src + '/tools/scenarios/paper.toml"'),
                      ("evaluations = 2000", f"evaluations = {evaluations}"), *edits)


def cases(ctx):
    g = "sixdof-gaingen"
    gains = [g, "gains", "--ts", "0.1", "--horizon", "3", "--P", "1,1", "--Q", "1,1", "--R", "1"]

    def tune(name, code, edits, *stderr, out="out"):
        return Case(name, [g, "tune", "--config", "t.toml", "--out", out, "--quiet"], code, ["t.toml"] + list(stderr),
                    files=dict(PREVIOUS, **{"t.toml": tuning(ctx, *edits)}), timeout=60)

    return [
        Case("gaingen: gains prints the rows", gains, 0, stdout=['"Kx"']),
        Case("gaingen: --horizon 33 exits 2, not CLI11's 105", gains[:5] + ["33"] + gains[6:], 2,
             ["--horizon", "33"]),
        Case("gaingen: --ts 0 says the range readably", [g, "gains", "--ts", "0"] + gains[4:], 2,
             ["--ts", "from 0.0001 to 1 s, not 0"]),
        Case("gaingen: a negative Q", gains[:9] + ["1,-1"] + gains[10:], 2, ["--Q", "-1"]),
        Case("gaingen: no subcommand", [g], 2, ["subcommand"]),
        Case("gaingen: --help exits 0", [g, "--help"], 0, stdout=["tune"]),
        Case("gaingen: tune --help exits 0", [g, "tune", "--help"], 0, stdout=["--config"]),
        Case("gaingen: a small tune writes its four files", [g, "tune", "--config", "t.toml", "--out", "out",
             "--quiet"], 0, files=dict(PREVIOUS, **{"t.toml": tuning(ctx)}), unchanged=[], timeout=60,
             check=lambda r: None if open(r.folder + "/out/gain_table.bin", "rb").read()[:4] != b"previ"
             else "the table was not replaced"),
        tune("gaingen: --out naming a file", 2, [], "is not a directory", out="t.toml"),
        Case("gaingen: --out '' names the option", [g, "tune", "--config", "t.toml", "--out", "", "--quiet"], 2,
             ["--out: an empty value"], files=dict(PREVIOUS, **{"t.toml": tuning(ctx)})),
        tune("gaingen: --out under a file", 2, [], "t.toml/x", out="t.toml/x"),
        Case("gaingen: --out /dev/null is refused before the tuning runs",
             [g, "tune", "--config", "t.toml", "--out", "/dev/null", "--quiet"], 2, ["/dev/null", "not a directory"],
             files={"t.toml": tuning(ctx, evaluations=1000000)}, timeout=20),
        tune("gaingen: a loss weight of 1e308", 2, [("position = 1.0", "position = 1e308")], "[tuning.loss] position",
             "1e+308"),
        tune("gaingen: a weight bound of 0", 2, [("R  = [", "R  = [0.0, 1.0] #")], "[tuning.bounds] R"),
        tune("gaingen: a weight bound of 1e300", 2, [("P1 = [", "P1 = [1.0, 1e300] #")], "[tuning.bounds] P1",
             "1e+300"),
        tune("gaingen: N as floats", 2, [("N  = [1, 20]", "N  = [1.0, 20.0]")], "[tuning.bounds] N", "integers"),
        tune("gaingen: evaluations as a float", 2, [("evaluations = 40", "evaluations = 40.0")],
             "[tuning] evaluations", "integer"),
        tune("gaingen: evaluations = 1e12", 2, [("evaluations = 40", "evaluations = 1000000000000")],
             "[tuning] evaluations"),
        tune("gaingen: a header namespace that is not C++", 2,
             [('header_namespace = "sixdof::generated::paper"', 'header_namespace = "sixdof::9x"')],
             "[tuning] header_namespace"),
        tune("gaingen: a header namespace that is a keyword", 2,
             [('header_namespace = "sixdof::generated::paper"', 'header_namespace = "sixdof::class"')],
             "[tuning] header_namespace", "keywords"),
        tune("gaingen: an unknown key", 2, [("[tuning.loss]", "[tuning.loss]\nposiiton = 1.0")], "posiiton"),
        Case("gaingen: a tune killed half-way leaves the previous files",
             [g, "tune", "--config", "t.toml", "--out", "out", "--quiet"], 0,
             files=dict(PREVIOUS, **{"t.toml": tuning(ctx, evaluations=100000)}), kill_after=1.5),
        Case("gaingen: robustness of a corrupt table", [g, "robustness", "--config", "t.toml", "--gains", "x.bin",
             "--scoring", ctx.src + "/tools/scenarios/paper_heldout.toml"], 2, ["x.bin"],
             files={"t.toml": tuning(ctx), "x.bin": b"\0" * 100}),
    ]
