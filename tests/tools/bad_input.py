#!/usr/bin/env python3
"""The host tools under bad input (README "Exit codes"): each case runs one tool in a scratch folder
and asserts its exit code, that stderr names the file/key or option and the reason, that no file that
was there before changed and that nothing half-written (*.partial-*) is left. Every case also fails
on a crash, a sanitizer report or a run longer than its timeout (a hang).

    bad_input.py --tools BUILD/tools --source ROOT tests/tools/cases_AREA.py...

A case file defines cases(ctx) -> [Case]; ctx.src is the source root, ctx.tools the tools folder,
ctx.text(path) a source file's text, ctx.edited(path, (old, new)...) that text with edits (edit()). In argv, {src} is the source root and {tmp} the case's folder.
"""
import argparse
import dataclasses
import importlib.util
import os
import shutil
import signal
import subprocess
import sys
import tempfile
from typing import Callable, Dict, List, Optional, Union

# The exit codes each tool may end with (README "Exit codes"; sixdof-ctl's table in tools/README.md).
CONTRACTS = {"sixdof-ctl": (0, 1, 2, 3, 4)}
SANITIZER_SIGNS = ("AddressSanitizer", "LeakSanitizer", "runtime error:", "terminate called", "Segmentation fault")


@dataclasses.dataclass
class Case:
    name: str
    argv: List[str]                      # argv[0]: a tool in --tools
    code: int                            # the expected exit code
    stderr: List[str] = dataclasses.field(default_factory=list)   # substrings of stderr
    stdout: List[str] = dataclasses.field(default_factory=list)   # substrings of stdout
    files: Dict[str, Union[str, bytes]] = dataclasses.field(default_factory=dict)  # made before the run
    unchanged: Optional[List[str]] = None  # must be byte-identical after; default: every file of `files`
    timeout: float = 60.0
    check: Optional[Callable[["Result"], Optional[str]]] = None  # extra check: an error text or None
    kill_after: Optional[float] = None   # signal the tool this many seconds in (an interruption); `code`
                                         # is then not checked, only that the files are unchanged
    kill_signal: int = signal.SIGKILL    # which signal; after any but SIGKILL no .partial-* may be left
    links: Dict[str, str] = dataclasses.field(default_factory=dict)  # symbolic links made before the run
    fifos: List[str] = dataclasses.field(default_factory=list)       # named pipes made before the run


@dataclasses.dataclass
class Result:
    code: int
    stdout: str
    stderr: str
    folder: str


class Context:
    def __init__(self, src, tools):
        self.src, self.tools = src, tools

    def text(self, path):
        with open(os.path.join(self.src, path)) as f:
            return f.read()

    def edited(self, path, *edits):
        """A source file's text with edit() applied."""
        return edit(self.text(path), *edits)


def edit(text, *edits):
    """`text` with each (old, new) edit applied once; `old` must be there."""
    for old, new in edits:
        assert old in text, old
        text = text.replace(old, new, 1)
    return text


def run_case(ctx, case):
    folder = tempfile.mkdtemp(prefix="sixdof-bad-input-")
    try:
        for name, content in case.files.items():
            path = os.path.join(folder, name)
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(path, "wb") as f:
                f.write(content.encode() if isinstance(content, str) else content)
        for name in case.fifos:
            os.mkfifo(os.path.join(folder, name))
        for name, target in case.links.items():
            os.symlink(target, os.path.join(folder, name))
        before = {}
        for name in case.unchanged if case.unchanged is not None else case.files:
            with open(os.path.join(folder, name), "rb") as f:
                before[name] = f.read()
        argv = [a.replace("{src}", ctx.src).replace("{tmp}", folder) for a in case.argv]
        argv[0] = os.path.join(ctx.tools, argv[0])
        env = dict(os.environ, ASAN_OPTIONS="exitcode=86:abort_on_error=0", UBSAN_OPTIONS="halt_on_error=1:exitcode=86")
        if case.kill_after is not None:
            p = subprocess.Popen(argv, cwd=folder, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                 errors="replace")
            try:
                out, err = p.communicate(timeout=case.kill_after)
            except subprocess.TimeoutExpired:
                p.send_signal(case.kill_signal)
                out, err = p.communicate()
            r = Result(p.returncode, out, err, folder)
        else:
            try:
                p = subprocess.run(argv, cwd=folder, env=env, capture_output=True, text=True, timeout=case.timeout,
                                   errors="replace")
            except subprocess.TimeoutExpired:
                return [f"no answer within {case.timeout:g} s (a hang or unbounded work)"]
            r = Result(p.returncode, p.stdout, p.stderr, folder)
        errors = []
        if case.kill_after is None:
            if r.code != case.code:
                errors.append(f"exit {r.code}, expected {case.code}")
            contract = CONTRACTS.get(os.path.basename(case.argv[0]), (0, 1, 2))
            if r.code not in contract:
                errors.append(f"exit {r.code} is outside the contract {contract}")
        for sign in SANITIZER_SIGNS:
            if sign in r.stderr:
                errors.append(f"stderr has '{sign}'")
        tool = os.path.basename(case.argv[0])
        if case.kill_after is None and r.code != 0:
            # Every line, so a control character in a name cannot forge a line without the prefix.
            if any(not line.startswith(tool + ": ") for line in r.stderr.splitlines()) or not r.stderr:
                errors.append(f"a line of stderr does not start with '{tool}: '")
        for s in case.stderr:
            if s not in r.stderr:
                errors.append(f"stderr lacks '{s}'")
        for s in case.stdout:
            if s not in r.stdout:
                errors.append(f"stdout lacks '{s}'")
        for name, content in before.items():
            path = os.path.join(folder, name)
            if not os.path.exists(path):
                errors.append(f"{name} was removed")
            else:
                with open(path, "rb") as f:
                    if f.read() != content:
                        errors.append(f"{name} changed")
        for root, _, names in os.walk(folder):
            for n in names:
                if ".partial-" in n and (case.kill_after is None or case.kill_signal != signal.SIGKILL):
                    errors.append(f"left {os.path.relpath(os.path.join(root, n), folder)}")
        if case.check is not None and not errors:
            e = case.check(r)
            if e:
                errors.append(e)
        if errors:
            errors.append("command: " + " ".join(argv))
            errors.append("stderr: " + r.stderr.strip()[:600])
        return errors
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tools", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("case_files", nargs="+")
    a = ap.parse_args()
    ctx = Context(os.path.abspath(a.source), os.path.abspath(a.tools))
    failed = total = 0
    for path in a.case_files:
        spec = importlib.util.spec_from_file_location(os.path.basename(path)[:-3], path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        for case in module.cases(ctx):
            total += 1
            errors = run_case(ctx, case)
            print(("FAIL " if errors else "ok   ") + case.name)
            for e in errors:
                print("       " + e)
            failed += bool(errors)
    print(f"{total - failed}/{total} cases passed")
    return 1 if failed or total == 0 else 0  # a case file that yields nothing tests nothing


if __name__ == "__main__":
    sys.exit(main())
