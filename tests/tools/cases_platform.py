"""The platform file under bad input (tests/tools/bad_input.py; README "The platform file"): variants of
firmware/config/default.toml with one thing broken, read by sixdof-kin (--geometry) and sixdof-configgen
(--config, which must then leave its block untouched). Each is refused with exit 2 and
"TOOL: FILE: KEY: reason"."""
from bad_input import Case

DEFAULT = "firmware/config/default.toml"


def replaced(text, old, new):
    if old not in text:
        raise ValueError(f"{DEFAULT} has no '{old}': the case would test nothing")
    return text.replace(old, new, 1)


def both_tools(name, text, messages, files=None):
    """The same broken file for sixdof-kin and sixdof-configgen; an existing block must stay as it was."""
    extra = dict(files or {})
    kin = Case(f"sixdof-kin: {name}", ["sixdof-kin", "ik", "--pose", "0,0,0.54,0,0,0", "--geometry", "{tmp}/p.toml"],
               2, stderr=messages, files=dict(extra, **{"p.toml": text}))
    gen = Case(f"sixdof-configgen: {name}",
               ["sixdof-configgen", "--config", "{tmp}/p.toml", "--block", "{tmp}/b.bin"], 2,
               stderr=messages, files=dict(extra, **{"p.toml": text, "b.bin": b"previous block"}))
    return [kin, gen]


def cases(ctx):
    ok = ctx.text(DEFAULT)
    with open(f"{ctx.src}/firmware/generated/config_block.bin", "rb") as f:
        block = f.read()
    c = []

    def block_is_the_checked_in_one(result):
        with open(f"{result.folder}/b.bin", "rb") as f:
            return None if f.read() == block else "b.bin differs from firmware/generated/config_block.bin"

    # The unbroken file: both tools accept it (the variants below fail only by what they break).
    c.append(Case("sixdof-kin: the default file", ["sixdof-kin", "ik", "--pose", "0,0,0.54,0,0,0", "--geometry",
                                                    "{tmp}/p.toml"], 0, files={"p.toml": ok}))
    c.append(Case("sixdof-configgen: the default file",
                  ["sixdof-configgen", "--config", "{tmp}/p.toml", "--block", "{tmp}/b.bin"], 0,
                  files={"p.toml": ok}, check=block_is_the_checked_in_one))

    # ---- degenerate geometry, with advice that fits the cause ---------------------------------------------
    limits_at = ok.index("[limits]")
    platform_at = ok.index("platform_joints = [")
    geometry_at = ok.index("[geometry]")
    above = ("platform_joints = [[0.4891, -0.1040, 0], [0.4891, 0.1040, 0], [-0.1545, 0.4755, 0], "
             "[-0.3346, 0.3716, 0], [-0.3346, -0.3716, 0], [-0.1545, -0.4755, 0]]\n\n")
    line = ("platform_joints = [[-0.25, 0, -0.03], [-0.15, 0, -0.03], [-0.05, 0, -0.03], [0.05, 0, -0.03], "
            "[0.15, 0, -0.03], [0.25, 0, -0.03]]\n\n")
    symmetric = ("[geometry.symmetric]\nbase_radius = 0.5\nbase_half_angle = {}\nplatform_radius = 0.3\n"
                 "platform_half_angle = {}\nplatform_joint_z = -0.03\n\n")
    no_angle_limits = replaced(replaced(ok, "base_joint_max_angle = 0.8727", ""), "platform_joint_max_angle = 0.8727", "")
    for name, text, messages in [
        ("coincident base joints", replaced(ok, "[ 0.4891,  0.1040, 0.0],", "[ 0.4891, -0.1040, 0.0],"),
         ["p.toml: [geometry] base_joints: joints 1 and 2 coincide", "each leg needs its own joint centre"]),
        ("collinear platform joints", ok[:platform_at] + line + ok[limits_at:],
         ["p.toml: [geometry] platform_joints: the six joints lie on one line"]),
        ("all platform joints at one point", ok[:platform_at] + "platform_joints = [" + "[0, 0, -0.03], " * 6 +
         "]\n\n" + ok[limits_at:], ["p.toml: [geometry] platform_joints: the six joints are all within 0.001 m of one point"]),
        ("a singular home: the platform's joints right above the base's", ok[:platform_at] + above + ok[limits_at:],
         ["p.toml: [home] pose: the Jacobian is singular there", "x, y and yaw"]),
        ("a near-singular home", replaced(ok, "max_condition = 200", "max_condition = 10"),
         ["p.toml: [home] pose: near-singular", "above [limits] max_condition = 10", "raise max_condition"]),
        ("home below the base", replaced(no_angle_limits, "pose = [0.0, 0.0, 0.540,", "pose = [0.0, 0.0, -0.540,"),
         ["p.toml: [home] pose: leg 1 does not point up from its base joint"]),
        ("an unreachable home", replaced(ok, "pose = [0.0, 0.0, 0.540,", "pose = [0.0, 0.0, 0.9,"),
         ["p.toml: [home] pose: is not reachable: leg 1 violates leg_max"]),
        ("symmetric layout with half angle 0", ok[:geometry_at] + symmetric.format(0.0, 0.20944) + ok[limits_at:],
         ["p.toml: [geometry.symmetric] base_radius, base_half_angle: joints 1 and 2 coincide",
          "strictly between 0 and 1.0472 rad"]),
        ("symmetric layout with half angle pi/3", ok[:geometry_at] + symmetric.format(0.20944, 1.0471975511965976) +
         ok[limits_at:], ["p.toml: [geometry.symmetric] platform_radius, platform_half_angle: joints"]),
        ("symmetric half angle beyond pi/3", ok[:geometry_at] + symmetric.format(2.0, 0.20944) + ok[limits_at:],
         ["p.toml: [geometry.symmetric] base_half_angle: must be from 0 to 1.0472 rad, not 2"]),
    ]:
        c += both_tools(name, text, messages)

    # ---- every number has a finite range (and every float of the firmware stays finite) --------------------
    for key, old, new, message in [
        ("bus_load_limit = 10 (343 % admitted once)", "bus_load_limit = 0.5", "bus_load_limit = 10",
         "p.toml: [control] bus_load_limit: must be from 0.01 to 1 (1 = the whole bus), not 10"),
        ("max_jerk 1e308 (inf as a float)", "max_jerk = [20.0,", "max_jerk = [1e308,",
         "p.toml: [motion] max_jerk[0]: must be from 1e-06 to 1e+06 (m/s^3, rad/s^3), not 1e+308"),
        ("max_velocity 0", "max_velocity = [0.30,", "max_velocity = [0,",
         "p.toml: [motion] max_velocity[0]: must be from 1e-06 to 100 (m/s, rad/s), not 0"),
        ("max_leg_velocity 1e39", "max_leg_velocity = 0.35", "max_leg_velocity = 1e39",
         "p.toml: [motion] max_leg_velocity: must be from 1e-06 to 100 m/s, not 1e+39"),
        ("leg_max 1e308", "leg_max = 0.75", "leg_max = 1e308", "p.toml: [limits] leg_max: must be from 0.001 to 100 m"),
        ("leg_max below leg_min", "leg_max = 0.75", "leg_max = 0.40",
         "p.toml: [limits]: leg_max must be greater than leg_min"),
        ("max_condition 1e30", "max_condition = 200", "max_condition = 1e30",
         "p.toml: [limits] max_condition: must be from 2 to 1e+07, not 1e+30"),
        ("a joint 1e30 m away", "[ 0.4891, -0.1040, 0.0],", "[ 1e30, -0.1040, 0.0],",
         "p.toml: [geometry] base_joints[0][0]: must be from -100 to 100 m, not 1e+30"),
        ("home yaw 2 rad", "pose = [0.0, 0.0, 0.540, 0.0, 0.0, 0.0]", "pose = [0.0, 0.0, 0.540, 0.0, 0.0, 2.0]",
         "p.toml: [home] pose[5]: yaw must be from -1.2 to 1.2 rad, not 2"),
        ("workspace rotation 1.2", "rotation = [0.26,", "rotation = [1.2,",
         "p.toml: [workspace] rotation[0]: roll: home ± rotation must stay below 1.2 rad"),
        ("negative workspace translation", "translation = [0.10,", "translation = [-0.10,",
         "p.toml: [workspace] translation[0]: must be from 0 to 100 m, not -0.1"),
        ("counts_per_metre 1e39", "counts_per_metre = [1e6,", "counts_per_metre = [1e39,",
         "p.toml: [drives] counts_per_metre[0]: must be from 1 to 1e+09 counts/m, not 1e+39"),
        ("offset 1e300", "offset = [0.45,", "offset = [1e300,",
         "p.toml: [drives] offset[0]: must be from -100 to 100 m, not 1e+300"),
        ("ts 1e-9", "ts = 0.004", "ts = 1e-9", "p.toml: [control] ts: must be from 0.0001 to 1 s, not 1e-09"),
        ("pi_kp 1e300", "pi_kp = [70.0,", "pi_kp = [1e300,",
         "p.toml: [control] pi_kp[0]: must be from 1e-06 to 10000 1/s, not 1e+300"),
        ("homing_speed 2", "homing_speed = 0.2", "homing_speed = 2",
         "p.toml: [control] homing_speed: must be from 0.001 to 1"),
        ("pivot 0.6 m from the platform origin", "pivot = [0.0, 0.0, 0.0]", "pivot = [0.0, 0.0, 0.6]",
         "p.toml: [geometry] pivot[2]: each component must be within ±0.5 m of the platform origin, not 0.6"),
        ("pivot in mm", "pivot = [0.0, 0.0, 0.0]", "pivot = [0.0, 0.0, 120]",
         "p.toml: [geometry] pivot[2]: each component must be within ±0.5 m of the platform origin, not 120"),
        ("[mpr] samples = 1000000", "samples = 4000", "samples = 1000000",
         "p.toml: [mpr] samples: must be from 100 to 100000, not 1000000"),
        ("[mpr] seed -1", "seed = 1 ", "seed = -1 ", "p.toml: [mpr] seed: must be from 0 to 9223372036854775807, not -1"),
        ("telemetry_divider 256", "telemetry_divider = 5", "telemetry_divider = 256",
         "p.toml: [control] telemetry_divider: must be from 1 to 255, not 256"),
        ("node id 128", "node_ids = [1, 2, 3, 4, 5, 6]", "node_ids = [1, 2, 3, 4, 5, 128]",
         "p.toml: [drives] node_ids[5]: must be from 1 to 127, not 128"),
        ("node ids twice", "node_ids = [1, 2, 3, 4, 5, 6]", "node_ids = [1, 2, 3, 4, 5, 1]",
         "p.toml: [drives] node_ids: must be distinct"),
    ]:
        c += both_tools(key, replaced(ok, old, new), [message])
    c += both_tools("a stroke beyond the drives' 32-bit counts",
                    replaced(replaced(ok, "counts_per_metre = [1e6,", "counts_per_metre = [1e9,"), "offset = [0.45,",
                             "offset = [-2.0,"),
                    ["p.toml: [drives] counts_per_metre[0]: leg 1 between leg_min and leg_max is up to 2.75e+09 counts"])
    c += both_tools("[mpr] degree 4 with 500 samples",
                    replaced(replaced(ok, "degree = 2", "degree = 4"), "samples = 4000", "samples = 500"),
                    ["p.toml: [mpr] samples: degree 4 needs at least 1050 (5 per polynomial term), not 500"])

    # ---- integer keys: a whole-number float is refused for every one -------------------------------------------
    for old, new, key in [
        ("degree = 2", "degree = 2.0", "[mpr] degree"),
        ("samples = 4000", "samples = 4000.0", "[mpr] samples"),
        ("seed = 1 ", "seed = 1.0 ", "[mpr] seed"),
        ("heartbeat_ms = 50", "heartbeat_ms = 50.0", "[drives] heartbeat_ms"),
        ("tpdo_missing_cycles = 2", "tpdo_missing_cycles = 2.0", "[drives] tpdo_missing_cycles"),
        ("bitrate = 1000000", "bitrate = 1e6", "[control] bitrate"),
        ("supervisor_heartbeat_timeout_ms = 200", "supervisor_heartbeat_timeout_ms = 200.0",
         "[control] supervisor_heartbeat_timeout_ms"),
        ("telemetry_divider = 5", "telemetry_divider = 5.0", "[control] telemetry_divider"),
        ("node_ids = [1, 2,", "node_ids = [1.0, 2,", "[drives] node_ids[0]"),
    ]:
        c += both_tools(f"{key} as a float", replaced(ok, old, new),
                        [f"p.toml: {key}: must be an integer (write 3, not 3.0)"])
    c += both_tools("an integer key as a string", replaced(ok, "heartbeat_ms = 50", 'heartbeat_ms = "50"'),
                    ["p.toml: [drives] heartbeat_ms: must be an integer from 1 to 5000"])

    # ---- messages that help ----------------------------------------------------------------------------------
    def line_of(text):
        return 1 + ok[:ok.index(text)].count("\n")
    c += both_tools("1e400 is out of range, with its key", replaced(ok, "leg_min = 0.45", "leg_min = 1e400"),
                    [f"p.toml:{line_of('leg_min = 0.45')}:", "[limits] leg_min: the number '1e400' is out of range"])
    c += both_tools("a syntax error has its line", replaced(ok, "ts = 0.004", "ts = = 0.004"),
                    [f"p.toml:{line_of('ts = 0.004')}:"])
    c += both_tools("a misspelled key", replaced(ok, "max_condition = 200", "max_conditoin = 200"),
                    ["p.toml: [limits]: unknown key 'max_conditoin'"])
    c += both_tools("a missing table", ok[:ok.index("[workspace]")], ["p.toml: [workspace]: missing table"])
    c += both_tools("an empty file", "", ["p.toml: [limits]: missing table"])
    c += both_tools("a binary file", b"\x00\xff\xfe\x01" * 64, ["p.toml:1:"])
    c.append(Case("sixdof-kin: a folder as the platform file",
                  ["sixdof-kin", "ik", "--pose", "0,0,0.54,0,0,0", "--geometry", "{tmp}/d"], 2,
                  stderr=["/d: is a directory, not a TOML file"], files={"d/keep": ""}))
    c.append(Case("sixdof-configgen: a folder as the platform file",
                  ["sixdof-configgen", "--config", "{tmp}/d", "--block", "{tmp}/b.bin"], 2,
                  stderr=["directory"], files={"d/keep": "", "b.bin": b"previous block"}))
    c.append(Case("sixdof-kin: a file far too large to be a platform file",
                  ["sixdof-kin", "ik", "--pose", "0,0,0.54,0,0,0", "--geometry", "{tmp}/p.toml"], 2,
                  stderr=["p.toml: is larger than 4 MiB"], files={"p.toml": "# " + "x" * (5 << 20) + "\n"}))
    return c
