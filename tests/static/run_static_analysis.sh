#!/usr/bin/env bash
# Static analysis of the embedded core and the ports (platform/, hal/, firmware/, ports/): clang-tidy with
# the checked-in .clang-tidy files and cppcheck; prints every finding and exits 1 if there is one.
#  - clang-tidy on the host build's sources of those folders, plus every host-buildable header in one
#    translation unit (tests/static/CMakeLists.txt), from build/host's compilation database;
#  - clang-tidy on the bare-metal boards (ports/stm32f4, ports/mps2-an386, ports/null) as clang sees them
#    for arm-none-eabi with newlib's headers (tests/static/arm_compile_db.py);
#  - cppcheck on the four folders (C and C++), inline suppressions allowed (each gives its reason).
# Needs a configured host build (tools/sixdof test builds it first); configures the two board presets.
#   tests/static/run_static_analysis.sh
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
cd "$root"
jobs=$(nproc)
out=build/static
mkdir -p "$out"
[ -f build/host/compile_commands.json ] || cmake --preset host > /dev/null
cmake --build build/host --target sixdof_every_header > /dev/null  # the generated every_header.cpp
cmake --preset stm32f4 > /dev/null
cmake --preset mps2-an386 > /dev/null

python3 - "$root" > "$out/host_files.txt" <<'PY'
import json, sys
root = sys.argv[1]
for e in json.load(open(f"{root}/build/host/compile_commands.json")):
    f = e["file"]
    if f.startswith(tuple(f"{root}/{d}/" for d in ("platform", "hal", "firmware", "ports"))) or \
            f.endswith("/tests/static/every_header.cpp"):
        print(f)
PY
python3 tests/static/arm_compile_db.py "$out/arm" "$root" build/stm32f4 build/mps2-an386 \
  --keep ports/stm32f4 ports/mps2-an386 ports/null > "$out/arm_files.txt"

failed=0
tidy() {  # tidy DB FILES LABEL
  local status=0
  xargs -a "$2" -P "$jobs" -n 1 clang-tidy -p "$1" --quiet > "$out/$3.txt" 2> "$out/$3.err" || status=$?
  local findings
  findings=$(grep -cE '(warning|error):' "$out/$3.txt" || true)
  printf '== clang-tidy %-5s %3d files, %d findings\n' "$3" "$(wc -l < "$2")" "$findings"
  if [ "$status" -ne 0 ] || [ "$findings" -ne 0 ]; then
    cat "$out/$3.txt"
    grep -vE '^[0-9]+ warnings? (and [0-9]+ errors? )?generated\.$|^Suppressed |^Use -header-filter' "$out/$3.err" || true
    failed=1
  fi
}
tidy build/host "$out/host_files.txt" host
tidy "$out/arm" "$out/arm_files.txt" arm

status=0
cppcheck --enable=warning,style,performance,portability --std=c++17 --inline-suppr --quiet -j "$jobs" -I . \
  --suppress=missingIncludeSystem --suppress=useStlAlgorithm --error-exitcode=1 \
  --template='{file}:{line}: {severity} [{id}] {message}' platform hal firmware ports 2> "$out/cppcheck.txt" || status=$?
printf '== cppcheck: %d findings\n' "$(grep -c . "$out/cppcheck.txt" || true)"
if [ "$status" -ne 0 ] || [ -s "$out/cppcheck.txt" ]; then cat "$out/cppcheck.txt"; failed=1; fi
exit $failed
