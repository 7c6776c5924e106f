#!/usr/bin/env bash
# Runs the libFuzzer harnesses of tests/fuzz, one after the other, for SECONDS each (default 60).
#
#   bench/fuzz/run.sh [SECONDS] [NAME...]        NAME: settings euroc_sensor_yaml trajectory euroc_image_list
#                                                      safetensors model (all of them by default)
#
# Builds nothing: configure and build first with
#   cmake --preset fuzz && cmake --build --preset fuzz
# Each harness runs with -jobs=1 (one worker process, its log in build/fuzz/runs/<name>/fuzz-0.log) on a working
# corpus outside the tree, build/fuzz/corpus/<name>, that starts from and keeps growing beside the committed seeds
# tests/fuzz/corpus/<name> (libFuzzer reads both folders and writes new inputs to the first only), with the
# dictionary tests/fuzz/<name>.dict when there is one. Prints executions, exec/s and the corpus size per harness.
# Exits 1 when any harness crashed (the reproducer's path is printed; minimise it with
#   build/fuzz/bin/<name>_fuzzer -minimize_crash=1 -runs=100000 <reproducer>), 2 on a usage or setup error.
# Environment: ATTSLAM_FUZZ_BUILD overrides the build folder (default <repo>/build/fuzz).
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${ATTSLAM_FUZZ_BUILD:-$repo/build/fuzz}"
all=(settings euroc_sensor_yaml trajectory euroc_image_list safetensors model)

seconds=60
if [[ $# -gt 0 && "$1" =~ ^[0-9]+$ ]]; then
  seconds="$1"
  shift
fi
if [[ $# -gt 0 && ! "$1" =~ ^[a-z_]+$ ]]; then
  echo "usage: $0 [SECONDS] [NAME...]   (NAME: ${all[*]})" >&2
  exit 2
fi
names=("$@")
[[ ${#names[@]} -eq 0 ]] && names=("${all[@]}")

for name in "${names[@]}"; do
  if [[ ! " ${all[*]} " =~ " $name " ]]; then
    echo "run.sh: unknown harness '$name' (known: ${all[*]})" >&2
    exit 2
  fi
  if [[ ! -x "$build/bin/${name}_fuzzer" ]]; then
    echo "run.sh: $build/bin/${name}_fuzzer not found; build it first:" \
         "cmake --preset fuzz && cmake --build --preset fuzz" >&2
    exit 2
  fi
done

# Leaks are bugs too (libFuzzer reports them as crashes); UBSan stops at the first report (-fno-sanitize-recover).
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

failed=()
printf '%-18s %12s %9s %8s %8s  %s\n' harness executions exec/s corpus cov result
for name in "${names[@]}"; do
  corpus="$build/corpus/$name"
  seeds="$repo/tests/fuzz/corpus/$name"
  run="$build/runs/$name"
  artifacts="$build/artifacts/$name"
  mkdir -p "$corpus" "$run" "$artifacts"
  rm -f "$run"/fuzz-*.log
  args=(-max_total_time="$seconds" -jobs=1 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
        -artifact_prefix="$artifacts/")
  [[ -f "$repo/tests/fuzz/$name.dict" ]] && args+=(-dict="$repo/tests/fuzz/$name.dict")
  status=0
  (cd "$run" && "$build/bin/${name}_fuzzer" "${args[@]}" "$corpus" "$seeds" > "$run/driver.log" 2>&1) || status=$?
  log="$run/fuzz-0.log"
  [[ -f "$log" ]] || log="$run/driver.log"
  stat() { sed -n "s/^stat::$1: *//p" "$log" | tail -1; }
  execs="$(stat number_of_executed_units)"
  rate="$(stat average_exec_per_sec)"
  # The last status line, e.g. "#123456 DONE cov: 812 ft: 2650 corp: 240/31Kb lim: 4096 exec/s: 2057 rss: 60Mb".
  last="$(grep -E '^#[0-9]+' "$log" | tail -1 || true)"
  corp="$(sed -n 's/.* corp: \([0-9]*\)\/.*/\1/p' <<< "$last")"
  cov="$(sed -n 's/.* cov: \([0-9]*\) .*/\1/p' <<< "$last")"
  result=ok
  if [[ $status -ne 0 ]]; then
    result="CRASH (exit $status)"
    failed+=("$name")
  fi
  printf '%-18s %12s %9s %8s %8s  %s\n' "$name" "${execs:-?}" "${rate:-?}" "${corp:-?}" "${cov:-?}" "$result"
  if [[ $status -ne 0 ]]; then
    grep -E '^SUMMARY|fuzz check failed|ERROR: libFuzzer' "$log" | head -3 | sed 's/^/    /' || true
    grep -E 'Test unit written to|artifact_prefix' "$log" | sed 's/^/    /' || true
    echo "    log: $log"
  fi
done
echo "working corpora: $build/corpus/<name> (files: $(for n in "${names[@]}"; do
  printf '%s=%s ' "$n" "$(find "$build/corpus/$n" -type f | wc -l)"; done))"
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "crashed: ${failed[*]}; reproducers under $build/artifacts/<name>/" >&2
  exit 1
fi
