"""sixdof-host, sixdof-drivesim and sixdof-ctl under bad input (tools/README.md's exit codes; tests/tools/
bad_input.py runs these). Nothing here needs a CAN interface: every case is refused before one is opened,
or names one that does not exist (exit 1 for the host and the drive simulator, 4 for sixdof-ctl)."""
from bad_input import Case

NO_BUS = "sixdof-no-such0"  # an interface name that is never there


def cases(ctx):
    host, sim, ctl = "sixdof-host", "sixdof-drivesim", "sixdof-ctl"
    default = ctx.src + "/firmware/config/default.toml"
    csv = "t,x,y,z,roll,pitch,yaw\n0,0,0,0,0,0,0\n0.5,1,0,0,0,0,0\n"
    return [
        Case("host: --help exits 0", [host, "--help"], 0, stdout=["--can"]),
        Case("host: no --can is bad usage, not CLI11's own code", [host], 2, ["--can"]),
        Case("host: an interface that does not exist is exit 1 (cannot be used)", [host, "--can", NO_BUS], 1,
             [NO_BUS]),
        Case("host: --duration -1", [host, "--can", NO_BUS, "--duration", "-1"], 2, ["--duration", "from 0 to"]),
        Case("host: --duration nan", [host, "--can", NO_BUS, "--duration", "nan"], 2, ["--duration", "not a number"]),
        Case("host: --cpu 5000", [host, "--can", NO_BUS, "--cpu", "5000"], 2, ["--cpu"]),
        Case("host: --config '' is not the compiled-in image", [host, "--can", NO_BUS, "--config", ""], 2,
             ["--config: an empty value"]),
        Case("host: /dev/zero as the platform file does not read for ever", [host, "--can", NO_BUS, "--config",
             "/dev/zero"], 2, ["/dev/zero", "not a regular file"]),
        Case("host: a directory as the platform file", [host, "--can", NO_BUS, "--config", "{src}/firmware"], 2,
             ["firmware", "directory"]),
        Case("host: a platform file the firmware would refuse", [host, "--can", NO_BUS, "--config", "p.toml"], 2,
             ["p.toml", "bus_load_limit"], files={"p.toml": ctx.edited("firmware/config/default.toml",
                                                  ("bus_load_limit = ", "bus_load_limit = 10 # "))}),
        Case("host: a corrupt gain table", [host, "--can", NO_BUS, "--gains", "t.bin"], 2, ["t.bin"],
             files={"t.bin": b"SXGT" + b"\0" * 60}),
        Case("host: --stats in a folder that does not exist is refused before the run, not after it",
             [host, "--can", NO_BUS, "--stats", "no/such/s.json"], 2, ["no/such/s.json"]),
        Case("host: --rate 0", [host, "--can", NO_BUS, "--rate", "0"], 2, ["rate"]),
        Case("drivesim: --help exits 0", [sim, "--help"], 0, stdout=["--fault"]),
        Case("drivesim: an interface that does not exist is exit 1", [sim, "--can", NO_BUS], 1, [NO_BUS]),
        Case("drivesim: a malformed --fault", [sim, "--can", NO_BUS, "--fault", "3:meltdown@1s"], 2, ["meltdown"]),
        Case("drivesim: a --fault on a node outside the bank", [sim, "--can", NO_BUS, "--fault", "40:heartbeat-off@1s"],
             2, ["node 40"]),
        Case("drivesim: --nodes 9-3", [sim, "--can", NO_BUS, "--nodes", "9-3"], 2, ["9-3"]),
        Case("drivesim: --duration inf", [sim, "--can", NO_BUS, "--duration", "inf"], 2, ["--duration"]),
        Case("drivesim: a plant file with an unknown key", [sim, "--can", NO_BUS, "--plant", "pl.toml", "--config",
             default], 2, ["pl.toml", "unknown key"],
             files={"pl.toml": ctx.text("ports/sim/plant.toml") + "\nbogus = 1\n"}),
        Case("ctl: --help exits 0", [ctl, "--help"], 0, stdout=["move"]),
        Case("ctl: no controller on an interface that does not exist: 4 (tools/README.md)",
             [ctl, "--can", NO_BUS, "status"], 4, [NO_BUS]),
        Case("ctl: a pose of five numbers", [ctl, "--can", NO_BUS, "move", "1,2,3,4,5"], 2, ["six values"]),
        Case("ctl: a pose with a word", [ctl, "--can", NO_BUS, "move", "1,2,x,4,5,6"], 2, ['"x" is not a number']),
        Case("ctl: --timeout 0", [ctl, "--can", NO_BUS, "--timeout", "0", "status"], 2, ["--timeout"]),
        Case("ctl: watch --duration -5", [ctl, "--can", NO_BUS, "watch", "--duration", "-5"], 2, ["--duration"]),
        Case("ctl: stream /dev/zero does not read for ever", [ctl, "--can", NO_BUS, "stream", "/dev/zero"], 2,
             ["/dev/zero", "not a regular file"]),
        Case("ctl: stream a file that is not there", [ctl, "--can", NO_BUS, "stream", "none.csv"], 2, ["none.csv"]),
        Case("ctl: stream a CSV whose times go back", [ctl, "--can", NO_BUS, "stream", "s.csv"], 2, ["s.csv"],
             files={"s.csv": csv + "0.2,0,0,0,0,0,0\n"}),
        Case("ctl: stream a CSV with a missing column", [ctl, "--can", NO_BUS, "stream", "s.csv"], 2, ["s.csv"],
             files={"s.csv": csv + "1.0,0,0,0,0,0\n"}),
        Case("ctl: record into a folder that does not exist", [ctl, "--can", NO_BUS, "record", "no/such/r.csv"], 2,
             ["no/such/r.csv"]),
    ]
