"""Gain tables with a correct CRC but wrong contents, through sixdof-sim and sixdof-gaingen robustness
(platform/gain_table.hpp: what is checked; tests/tools/bad_input.py runs these)."""
import struct
import zlib

from bad_input import Case

HEADER, AXIS = 24, 56 + 4 * 66  # kGainHeaderBytes, kGainAxisBytes (kMpcMaxReference = 66)
AXES = ["x", "y", "z", "roll", "pitch", "yaw"]


def edited(table, axis, offset, fmt, value):
    """The table with one field of `axis` (offset within the axis record) set, and its CRC made right."""
    b = bytearray(table)
    struct.pack_into("<" + fmt, b, HEADER + axis * AXIS + offset, value)
    struct.pack_into("<I", b, 20, 0)
    struct.pack_into("<I", b, 20, zlib.crc32(bytes(b)) & 0xFFFFFFFF)
    return bytes(b)


def cases(ctx):
    with open(ctx.src + "/firmware/generated/paper/gain_table.bin", "rb") as f:
        table = f.read()
    kx0 = struct.unpack_from("<f", table, HEADER + 3 * AXIS + 40)[0]
    n = struct.unpack_from("<H", table, HEADER + 4 * AXIS)[0]
    kr = [struct.unpack_from("<f", table, HEADER + 4 * AXIS + 56 + 4 * i)[0] for i in range(2 * (n + 1))]
    big = max(range(len(kr)), key=lambda i: abs(kr[i]))  # the largest reference gain of pitch
    broken = {
        "a sign-flipped Kx on roll": (edited(table, 3, 40, "f", -kx0), "roll"),
        "a negative weight R on y": (edited(table, 1, 24, "f", -1.0), "y"),
        "a gain past 2(N+1) on yaw": (edited(table, 5, 56 + 4 * 65, "f", 1.0), "yaw"),
        "a non-zero reserved byte on z": (edited(table, 2, 3, "B", 7), "z"),
        # Kr scaled: the firmware's checks see a reference row that does not belong to its state gains
        "a reference gain changed on pitch": (edited(table, 4, 56 + 4 * big, "f", kr[big] * 1.5), "pitch"),
    }
    sim = ["sixdof-sim", "--scenario", ctx.src + "/tools/scenarios/paper.toml", "--gains", "t.bin", "--csv", "o.csv"]
    out = [Case("gain table: the checked-in paper table runs", sim, 0, files={"t.bin": table}, unchanged=[])]
    for what, (data, axis) in broken.items():
        out.append(Case("gain table: " + what + " is refused with its axis", sim, 2,
                        ["t.bin", "invalid gain table: " + axis + ": "], files={"t.bin": data, "o.csv": "previous\n"}))
    # A weight changed a little: every check of the firmware passes, only recomputing the rows finds it.
    p1 = struct.unpack_from("<f", table, HEADER + 0 * AXIS + 8)[0]
    other = edited(table, 0, 8, "f", p1 * 3)
    out.append(Case("gain table: rows that are not their stored weights' are refused on the host", sim, 2,
                    ["t.bin", "not the ones its weights give", "x: "], files={"t.bin": other, "o.csv": "previous\n"}))
    return out
