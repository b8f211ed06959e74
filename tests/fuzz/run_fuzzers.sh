#!/usr/bin/env bash
# Builds the fuzz preset (the fuzz targets only) and runs each target, or the one named, for N seconds
# (default 10) on a copy of its corpus in build/fuzz/corpus/<name>/ (the repository is never written),
# artifacts in build/fuzz/artifacts/<name>/. Prints per target the executions per second and the coverage
# (libFuzzer's cov: and ft:) at the end; exits 1 when any target found a crash, leak, timeout or
# sanitizer report (the artifact's path is printed).
# The seed is fixed (-seed=1), so a run of the same build on the same corpus repeats itself.
#   tests/fuzz/run_fuzzers.sh [TARGET] [--seconds N]
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
targets=(protocol drive_master sdo_server platform_toml scenario_toml tuning_toml plant_toml gain_table mpr_table
         stream_csv)
seconds=10
only=""
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    -h|--help) sed -n '2,8p' "$0"; exit 0 ;;
    *) only="$1"; shift ;;
  esac
done
if [ -n "$only" ]; then
  if [[ " ${targets[*]} " != *" $only "* ]]; then
    echo "unknown target '$only'; targets: ${targets[*]}" >&2
    exit 2
  fi
  targets=("$only")
fi

cd "$root"
cmake --preset fuzz > /dev/null
cmake --build --preset fuzz
build="$root/build/fuzz"
failed=0
for name in "${targets[@]}"; do
  corpus="$build/corpus/$name" artifacts="$build/artifacts/$name" log="$build/logs/$name.log"
  mkdir -p "$corpus" "$artifacts" "$(dirname "$log")"
  cp -n "$root/tests/fuzz/corpus/$name/"* "$corpus/" 2>/dev/null || true
  [ -d "$root/tests/fuzz/regressions/$name" ] && cp -n "$root/tests/fuzz/regressions/$name/"* "$corpus/" 2>/dev/null
  status=0
  "$build/tests/fuzz/fuzz_$name" "$corpus" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len=16384 -seed=1 -print_final_stats=1 -artifact_prefix="$artifacts/" > "$log" 2>&1 || status=$?
  last=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")
  if [ "$status" -eq 0 ]; then verdict=ok; else verdict="FAILED (exit $status; see $log)"; failed=1; fi
  printf '%-14s %6s exec/s  %8s execs  cov: %-6s ft: %-6s %s\n' "$name" "${rate:-?}" "${execs:-?}" "${cov:-?}" \
    "${ft:-?}" "$verdict"
  if [ "$status" -ne 0 ]; then
    grep -E '^(SUMMARY|==[0-9]+==ERROR|fuzz invariant|artifact_prefix|Test unit written)' "$log" | sed 's/^/    /' || true
  fi
done
exit $failed
