#!/usr/bin/env python3
"""Rewrites the cross builds' compilation databases for clang-tidy: clang++ --target=arm-none-eabi with
arm-none-eabi-gcc's own system include directories, and without the GCC-only flags clang rejects.
Keeps the entries under the given folders.
  arm_compile_db.py OUT_DIR ROOT BUILD_DIR... --keep ports/stm32f4 ports/mps2-an386 ports/null"""
import json
import os
import shlex
import subprocess
import sys

GCC_ONLY = ("-fstack-usage", "-fcallgraph-info", "-fsingle-precision-constant", "-fno-threadsafe-statics",
            "-Wdouble-promotion")


def system_includes(compiler, language):
    out = subprocess.run([compiler, "-mcpu=cortex-m4", "-mthumb", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard",
                          "-E", "-x", language, "-", "-v"], input="", capture_output=True, text=True).stderr
    lines = out.splitlines()
    start = lines.index("#include <...> search starts here:") + 1
    end = lines.index("End of search list.")
    return [os.path.normpath(l.strip()) for l in lines[start:end]]


def main():
    args = sys.argv[1:]
    keep = args[args.index("--keep") + 1:]
    out_dir, root, builds = args[0], os.path.abspath(args[1]), args[2:args.index("--keep")]
    includes = {"c++": system_includes("arm-none-eabi-g++", "c++"), "c": system_includes("arm-none-eabi-gcc", "c")}
    entries, seen = [], set()
    for build in builds:
        for e in json.load(open(os.path.join(build, "compile_commands.json"))):
            rel = os.path.relpath(e["file"], root)
            if not any(rel.startswith(k + "/") for k in keep) or rel in seen:
                continue
            seen.add(rel)
            argv = e["arguments"] if "arguments" in e else shlex.split(e["command"])
            language = "c" if rel.endswith(".c") else "c++"
            clang = ["clang" if language == "c" else "clang++", "--target=arm-none-eabi", "-nostdinc"]
            for d in includes[language]:
                clang += ["-isystem", d]
            kept = [a for a in argv[1:] if not a.startswith(GCC_ONLY)]
            entries.append({"directory": e["directory"], "file": e["file"], "arguments": clang + kept})
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "compile_commands.json"), "w") as f:
        json.dump(entries, f, indent=1)
    for e in entries:
        print(e["file"])


main()
