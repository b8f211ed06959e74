"""sixdof-kin under bad input (tests/tools/bad_input.py; README "sixdof-kin"): exit 0 done, 1 computed but
not usable (the JSON says why), 2 bad input with "sixdof-kin: FILE: KEY: reason" or "sixdof-kin: --option:
reason"; no crash, no unbounded work, outputs complete or untouched."""
import json

from bad_input import Case

HOME = "0,0,0.54,0,0,0"
# The default platform's leg lengths at home (sixdof-kin ik --pose 0,0,0.54,0,0,0).
HOME_LENGTHS = "0.59783925096969,0.59783925096969,0.5978159248464363,0.5978311467295762,0.5978311467295762," \
               "0.5978159248464363"


def replaced(text, old, new):
    if old not in text:
        raise ValueError(f"default.toml has no '{old}': the case would test nothing")
    return text.replace(old, new, 1)


def json_out(check):
    """A Case.check that parses stdout as JSON and applies `check` (a list of (key, expected) pairs)."""
    def run(result):
        try:
            j = json.loads(result.stdout)
        except ValueError:
            return "stdout is not JSON: " + result.stdout[:200]
        for key, expected in check:
            if j.get(key) != expected:
                return f"stdout's {key} is {j.get(key)!r}, expected {expected!r}"
        return None
    return run


def file_has(name, text):
    def run(result):
        try:
            with open(f"{result.folder}/{name}") as f:
                content = f.read()
        except OSError as e:
            return f"{name}: {e}"
        return None if text in content else f"{name} lacks '{text}'"
    return run


def mpr_table():
    """A valid MPR table (degree 1: 7 terms per axis) as a dict, to break one thing of: it seeds every FK with
    home (z = 0.54: row 2, the constant term)."""
    coefficients = [0.0] * 42
    coefficients[2 * 7] = 0.54
    return {"format": "sixdof-mpr", "version": 1, "degree": 1, "centre": [0.6] * 6, "scale": [0.15] * 6,
            "coefficients": coefficients}


def cases(ctx):
    toml = ctx.text("firmware/config/default.toml")
    huge = replaced(toml, "translation = [0.10, 0.10, 0.08]", "translation = [50, 50, 50]")
    c = []

    # ---- crashes -------------------------------------------------------------------------------------
    c.append(Case("fit-mpr --out with a three-character name (once a substr crash)",
                  ["sixdof-kin", "fit-mpr", "--out", "a.h", "--degree", "1"], 0,
                  stdout=['"out":"a.h"'], check=file_has("a.h", "kMprTable")))
    c.append(Case("fit-mpr --out '' names the option", ["sixdof-kin", "fit-mpr", "--out", ""], 2,
                  ["--out: an empty value"]))
    c.append(Case("--geometry '' is not the default file", ["sixdof-kin", "ik", "--pose", "0,0,0.55,0,0,0",
                  "--geometry", ""], 2, ["--geometry: an empty value"]))
    c.append(Case("fit-mpr --out .h, two characters", ["sixdof-kin", "fit-mpr", "--out", "x", "--degree", "1"], 2,
                  stderr=["--out: name a .hpp, .h or .json file, not 'x'"]))
    for name, table, message in [
        ("format of the wrong type", dict(mpr_table(), format=1), "t.json: format: must be the string"),
        ("format a list", dict(mpr_table(), format=["sixdof-mpr"]), "t.json: format: must be the string"),
        ("version of the wrong type", dict(mpr_table(), version="1"), "t.json: version: must be the integer 1"),
        ("version a float", dict(mpr_table(), version=1.5), "t.json: version: must be the integer 1, not 1.5"),
        ("version 2", dict(mpr_table(), version=2), "t.json: version: must be the integer 1, not 2"),
        ("degree a string", dict(mpr_table(), degree="1"), "t.json: degree: must be an integer from 1 to 4"),
        ("degree 0", dict(mpr_table(), degree=0), "t.json: degree: must be an integer from 1 to 4, not 0"),
        ("centre too short", dict(mpr_table(), centre=[0.6] * 5), "t.json: centre: expected 6 numbers, got 5"),
        ("centre an object", dict(mpr_table(), centre={"x": 1}), "t.json: centre: must be an array of 6 numbers"),
        ("scale with a string", dict(mpr_table(), scale=[0.15] * 5 + ["0.15"]), "t.json: scale[5]: must be a number"),
        ("scale zero", dict(mpr_table(), scale=[0.0] * 6), "t.json: scale[0]: must be from 1e-06 to 100 m, not 0"),
        ("coefficients of another degree", dict(mpr_table(), coefficients=[0.0] * 41),
         "t.json: coefficients: expected 42 numbers for degree 1, got 41"),
        ("coefficients with null", dict(mpr_table(), coefficients=[None] + [0.0] * 41),
         "t.json: coefficients[0]: must be a number, not null"),
        ("coefficients missing", {k: v for k, v in mpr_table().items() if k != "coefficients"},
         "t.json: coefficients: missing"),
        ("validation not an object", dict(mpr_table(), validation=[1]), "t.json: validation: must be an object"),
    ]:
        c.append(Case(f"fk --mpr table: {name}", ["sixdof-kin", "fk", "--lengths", HOME_LENGTHS, "--mpr", "t.json"],
                      2, stderr=[message], files={"t.json": json.dumps(table)}))
    text = json.dumps(mpr_table())
    for name, content, message in [
        ("NaN", text.replace("[0.6, ", "[NaN, ", 1), "t.json: not JSON (at byte"),
        ("1e400", text.replace("[0.6, ", "[1e400, ", 1), "t.json: not a usable JSON table: number overflow"),
        ("truncated", text[:40], "t.json: not JSON"),
        ("empty", "", "t.json: not JSON"),
        ("a list", "[]", "t.json: not a JSON object"),
        ("binary", b"\xff\xfe\x00\x01", "t.json: not JSON"),
    ]:
        c.append(Case(f"fk --mpr table: {name}", ["sixdof-kin", "fk", "--lengths", HOME_LENGTHS, "--mpr", "t.json"],
                      2, stderr=[message], files={"t.json": content}))
    c.append(Case("fk --mpr table: a valid one is used", ["sixdof-kin", "fk", "--lengths", HOME_LENGTHS,
                                                           "--mpr", "t.json"], 0,
                  files={"t.json": text}, check=json_out([("status", "ok"), ("start", "mpr")])))
    c.append(Case("fk --mpr names a folder", ["sixdof-kin", "fk", "--lengths", HOME_LENGTHS, "--mpr", "{tmp}/d"], 2,
                  stderr=["/d: is a directory, not an MPR table"], files={"d/keep": ""}))
    c.append(Case("fk --mpr with --seed home", ["sixdof-kin", "fk", "--lengths", HOME_LENGTHS, "--seed", "home",
                                                "--mpr", "t.json"], 2,
                  stderr=["--mpr: only the MPR seed uses a table"], files={"t.json": text}))

    # ---- unbounded work --------------------------------------------------------------------------------
    c.append(Case("a box almost never reachable: the fit stops after its probe, not after hours",
                  ["sixdof-kin", "fit-mpr", "--out", "m.json", "--geometry", "{tmp}/p.toml"], 2,
                  stderr=["p.toml: [workspace]: only 0 of 10000 poses drawn from the box", "at least 1 %"],
                  files={"p.toml": huge}, timeout=20))
    c.append(Case("a box almost never reachable: fk's default seed says so too",
                  ["sixdof-kin", "fk", "--lengths", HOME_LENGTHS, "--geometry", "{tmp}/p.toml"], 2,
                  stderr=["p.toml: [workspace]: only 0 of 10000"], files={"p.toml": huge}, timeout=20))
    c.append(Case("[mpr] samples = 1000000 in a huge box",
                  ["sixdof-kin", "fit-mpr", "--out", "m.json", "--geometry", "{tmp}/p.toml"], 2,
                  stderr=["p.toml: [mpr] samples: must be from 100 to 100000, not 1000000"],
                  files={"p.toml": replaced(huge, "samples = 4000", "samples = 1000000")}, timeout=20))
    c.append(Case("--degree 4 with too few samples for 210 terms",
                  ["sixdof-kin", "fit-mpr", "--out", "m.json", "--degree", "4", "--geometry", "{tmp}/p.toml"], 2,
                  stderr=["--degree: degree 4 needs at least 1050 fitting poses"],
                  files={"p.toml": replaced(toml, "samples = 4000", "samples = 500")}))
    c.append(Case("bench --repeats beyond its bound", ["sixdof-kin", "bench", "--repeats", "1000000"], 2,
                  stderr=["--repeats"]))

    # ---- wrong answers with exit 0 ---------------------------------------------------------------------
    c.append(Case("fk with lengths beyond leg_max is not usable",
                  ["sixdof-kin", "fk", "--lengths", "0.8,0.8,0.8,0.8,0.8,0.8"], 1,
                  stderr=["leg_max on legs 1, 2, 3, 4, 5, 6 (up to 0.8 m, limit 0.75 m)"],
                  check=json_out([("converged", True), ("usable", False), ("status", "unreachable")])))
    c.append(Case("fk with lengths below leg_min is not usable",
                  ["sixdof-kin", "fk", "--lengths", "0.44,0.44,0.44,0.44,0.44,0.44"], 1,
                  stderr=["leg_min on legs"], check=json_out([("usable", False)])))
    c.append(Case("fk --guess below the base finds the mirror pose: not usable",
                  ["sixdof-kin", "fk", "--lengths", HOME_LENGTHS, "--guess", "0,0,-0.54,0,0,0"], 1,
                  stderr=["below the base", "mirror"],
                  check=json_out([("converged", True), ("status", "below_base"), ("usable", False)])))
    c.append(Case("fk: a pose below the [workspace] box is not usable",
                  ["sixdof-kin", "fk", "--lengths", "0.5151812981854058,0.5151812981854058,0.5151542293333133,"
                   "0.5151718936432771,0.5151718936432771,0.5151542293333133", "--guess", "0,0,0.44,0,0,0"], 1,
                  stderr=["outside the [workspace] box", "z = 0.44 not in [0.46, 0.62]"],
                  check=json_out([("status", "outside_workspace")])))
    c.append(Case("fk at home is fine", ["sixdof-kin", "fk", "--lengths", HOME_LENGTHS], 0,
                  check=json_out([("status", "ok"), ("usable", True), ("violations", [])])))
    c.append(Case("jacobian at an unreachable pose says so", ["sixdof-kin", "jacobian", "--pose", "0,0,0.9,0,0,0"], 1,
                  stderr=["pose is not reachable", "leg_max on legs"],
                  check=json_out([("status", "unreachable"), ("reachable", False)])))
    c.append(Case("jacobian below the base says so", ["sixdof-kin", "jacobian", "--pose", "0,0,-0.54,0,0,0"], 1,
                  stderr=["below_base on legs 1, 2, 3, 4, 5, 6"], check=json_out([("status", "unreachable")])))
    c.append(Case("ik below the base is not reachable", ["sixdof-kin", "ik", "--pose", "0,0,-0.54,0,0,0"], 1,
                  stderr=["below_base"], check=json_out([("reachable", False)])))

    # ---- messages that help -----------------------------------------------------------------------------
    c.append(Case("a trailing comma", ["sixdof-kin", "ik", "--pose", HOME + ","], 2,
                  stderr=["--pose: number 7 is empty (a trailing comma?)"]))
    c.append(Case("two commas in a row", ["sixdof-kin", "fk", "--lengths", "0.6,0.6,,0.6,0.6,0.6"], 2,
                  stderr=["--lengths: number 3 is empty (two commas in a row?)"]))
    c.append(Case("1e400 is out of range, not 'not a number'", ["sixdof-kin", "ik", "--pose", "0,0,1e400,0,0,0"], 2,
                  stderr=["--pose: '1e400' is out of range"]))
    c.append(Case("a pose in mm", ["sixdof-kin", "ik", "--pose", "0,0,540,0,0,0"], 2,
                  stderr=["--pose: z must be from -100 to 100 m, not 540 (SI units: m and rad)"]))
    c.append(Case("a guess in degrees", ["sixdof-kin", "fk", "--lengths", HOME_LENGTHS, "--guess", "0,0,0.54,0,0,30"],
                  2, stderr=["--guess: yaw must be from -3.14159 to 3.14159 rad, not 30"]))
    c.append(Case("a negative length", ["sixdof-kin", "fk", "--lengths", "0.6,0.6,-0.6,0.6,0.6,0.6"], 2,
                  stderr=["--lengths: leg 3 must be positive"]))
    c.append(Case("a singular Jacobian is singular, not condition 0",
                  ["sixdof-kin", "jacobian", "--pose", "0,0,0.54,0,0,1.5707963267948966"], 1,
                  stdout=['"condition":null', '"status":"singular"'], stderr=["singular pose", "condition infinite"]))
    c.append(Case("a folder as the platform file", ["sixdof-kin", "ik", "--pose", HOME, "--geometry", "{tmp}/d"], 2,
                  stderr=["/d: is a directory, not a TOML file"], files={"d/keep": ""}))
    c.append(Case("a missing platform file", ["sixdof-kin", "ik", "--pose", HOME, "--geometry", "{tmp}/none.toml"],
                  2, stderr=["/none.toml: cannot open: No such file or directory"]))

    # ---- options everywhere; CLI11's own errors ----------------------------------------------------------
    c.append(Case("--geometry after the subcommand",
                  ["sixdof-kin", "ik", "--pose", HOME, "--geometry", "{src}/firmware/config/default.toml"], 0,
                  check=json_out([("reachable", True)])))
    c.append(Case("--geometry between the subcommand's options",
                  ["sixdof-kin", "jacobian", "--geometry", "{tmp}/p.toml", "--pose", HOME], 0,
                  files={"p.toml": toml}, check=json_out([("status", "ok")])))
    c.append(Case("--help", ["sixdof-kin", "--help"], 0, stdout=["Usage", "fit-mpr"]))
    c.append(Case("fk --help", ["sixdof-kin", "fk", "--help"], 0, stdout=["--lengths"]))
    c.append(Case("an unknown option", ["sixdof-kin", "ik", "--pose", HOME, "--posture", "1"], 2,
                  stderr=["sixdof-kin: The following arguments were not expected", "(--help lists the options)"]))
    c.append(Case("an unknown subcommand", ["sixdof-kin", "teleport"], 2, stderr=["sixdof-kin: "]))
    c.append(Case("no subcommand", ["sixdof-kin"], 2, stderr=["sixdof-kin: A subcommand is required"]))
    c.append(Case("a required option without value", ["sixdof-kin", "ik", "--pose"], 2, stderr=["--pose"]))
    c.append(Case("an unknown seed", ["sixdof-kin", "fk", "--lengths", HOME_LENGTHS, "--seed", "best"], 2,
                  stderr=["--seed"]))
    c.append(Case("--degree not an integer", ["sixdof-kin", "fit-mpr", "--out", "m.json", "--degree", "2.5"], 2,
                  stderr=["--degree"]))

    # ---- outputs: complete or not at all ----------------------------------------------------------------------
    c.append(Case("a failed fit leaves the previous table as it was",
                  ["sixdof-kin", "fit-mpr", "--out", "m.json", "--geometry", "{tmp}/p.toml"], 2,
                  stderr=["p.toml: [workspace]"], files={"m.json": "previous table\n", "p.toml": huge}, timeout=20))
    c.append(Case("a failed fit leaves the previous header as it was",
                  ["sixdof-kin", "fit-mpr", "--out", "m.hpp", "--degree", "4", "--geometry", "{tmp}/p.toml"], 2,
                  stderr=["--degree"], files={"m.hpp": "// previous\n",
                                              "p.toml": replaced(toml, "samples = 4000", "samples = 500")}))
    c.append(Case("fit-mpr --out names a folder", ["sixdof-kin", "fit-mpr", "--out", "{tmp}/d.json"], 2,
                  stderr=["--out:", "d.json: is a directory"], files={"d.json/keep": "x"}))
    c.append(Case("fit-mpr --out in a folder that does not exist",
                  ["sixdof-kin", "fit-mpr", "--out", "{tmp}/no/m.json"], 2, stderr=["--out:", "no/m.json: its folder", "No such file"]))
    c.append(Case("fit-mpr --out in a 'folder' that is a file", ["sixdof-kin", "fit-mpr", "--out", "{tmp}/f/m.json"],
                  2, stderr=["--out:"], files={"f": "a file"}))
    c.append(Case("fit-mpr replaces a table whole", ["sixdof-kin", "fit-mpr", "--out", "m.json", "--degree", "1"], 0,
                  files={"m.json": "previous table\n"}, unchanged=[], check=file_has("m.json", '"sixdof-mpr"')))
    return c
