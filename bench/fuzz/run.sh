#!/usr/bin/env bash
# Runs the libFuzzer harnesses of tests/fuzz, one after the other, for SECONDS each (default 60).
#
#   bench/fuzz/run.sh [SECONDS] [NAME...]        NAME: settings euroc_sensor_yaml trajectory euroc_image_list
#                                                      safetensors model (all of them by default)
#   bench/fuzz/run.sh --ci [NAME...]             the reproducible check CI runs: a fixed seed and a fixed number of
#                                                      inputs per harness (about 30 s each on a CI machine), from
#                                                      the committed seeds only, with a 60 s limit per input
#
# Time-limited runs explore differently on every machine and every run, so a find there is luck, not a regression;
# that is the extended job's (and a developer's) work. CI should fail only on what fails here: with -seed and -runs
# fixed and a fresh working corpus, libFuzzer tries the same inputs in the same order run after run. Measured: five
# of the six harnesses end identically in two checkouts on two builds; euroc_sensor_yaml is identical run to run
# within a build, but another checkout's build diverges after about 2900 inputs (probably through yaml-cpp,
# whose node sets are ordered by address, and the heap layout differs with the build). A generous per-input limit
# keeps a loaded CI machine from turning a slow but finite input into a "timeout"; a real hang still trips it.
#
# Builds nothing: configure and build first with
#   cmake --preset fuzz && cmake --build --preset fuzz
# Each harness runs with -jobs=1 (one worker process, its log in build/fuzz/runs/<name>/fuzz-0.log; --ci runs in
# the process itself and writes the same log) on a working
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
ci=0
if [[ $# -gt 0 && "$1" == "--ci" ]]; then
  ci=1
  shift
elif [[ $# -gt 0 && "$1" =~ ^[0-9]+$ ]]; then
  seconds="$1"
  shift
fi
if [[ $# -gt 0 && ! "$1" =~ ^[a-z_]+$ ]]; then
  echo "usage: $0 [SECONDS | --ci] [NAME...]   (NAME: ${all[*]})" >&2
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

# Inputs per harness in --ci mode: about 30 s at the exec/s a CI machine reached with 30 s runs (settings 3157,
# euroc_sensor_yaml 4943, trajectory 18499, euroc_image_list 19687, safetensors 49218, model 4244).
declare -A ci_runs=([settings]=90000 [euroc_sensor_yaml]=150000 [trajectory]=550000 [euroc_image_list]=600000
                    [safetensors]=1500000 [model]=120000)

failed=()
printf '%-18s %12s %9s %8s %8s  %s\n' harness executions exec/s corpus cov result
for name in "${names[@]}"; do
  corpus="$build/corpus/$name"
  [[ $ci -eq 1 ]] && corpus="$build/corpus-ci/$name" && rm -rf "$corpus"
  seeds="$repo/tests/fuzz/corpus/$name"
  run="$build/runs/$name"
  artifacts="$build/artifacts/$name"
  mkdir -p "$corpus" "$run" "$artifacts"
  rm -f "$run"/fuzz-*.log
  # Reproducible (--ci): one process (no -jobs worker), address-space randomisation off (setarch -R) and no
  # tracing of comparisons (-use_cmp/-use_memmem feed compared values, pointers among them, back into mutations)
  # and no re-reading of the corpus folder every second (-reload: what it finds there depends on the clock).
  # Measured: two such runs of settings (30000 inputs) end with the same coverage and corpus; with either left on,
  # they do not.
  launcher=()
  if [[ $ci -eq 1 ]]; then
    args=(-seed=1 -runs="${ci_runs[$name]}" -timeout=60 -use_cmp=0 -use_memmem=0 -reload=0)
    # A container whose seccomp profile refuses the personality change runs without it: the same seed and count,
    # but the exploration may then differ from this machine's.
    if setarch "$(uname -m)" -R true 2>/dev/null; then
      launcher=(setarch "$(uname -m)" -R)
    else
      [[ $name == "${names[0]}" ]] && echo "run.sh: setarch -R is not permitted here; --ci runs with ASLR on" >&2
      launcher=(env)
    fi
  else
    args=(-max_total_time="$seconds" -timeout=10 -jobs=1)
  fi
  args+=(-rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$artifacts/")
  [[ -f "$repo/tests/fuzz/$name.dict" ]] && args+=(-dict="$repo/tests/fuzz/$name.dict")
  status=0
  log="$run/fuzz-0.log"
  if [[ $ci -eq 1 ]]; then
    (cd "$run" && "${launcher[@]}" "$build/bin/${name}_fuzzer" "${args[@]}" "$corpus" "$seeds" > "$log" 2>&1) ||
      status=$?
  else
    (cd "$run" && "$build/bin/${name}_fuzzer" "${args[@]}" "$corpus" "$seeds" > "$run/driver.log" 2>&1) ||
      status=$?
  fi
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
corpora="$build/corpus"
[[ $ci -eq 1 ]] && corpora="$build/corpus-ci"
echo "working corpora: $corpora/<name> (files: $(for n in "${names[@]}"; do
  printf '%s=%s ' "$n" "$(find "$corpora/$n" -type f | wc -l)"; done))"
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "crashed: ${failed[*]}; reproducers under $build/artifacts/<name>/" >&2
  exit 1
fi
