#!/usr/bin/env bash
# Runs the libFuzzer targets of tests/fuzz (issue 13; docs/CONTRIBUTING.md "Fuzzing").
#
#   tools/fuzz.sh [TARGET] [--seconds S] [--runs N] [--build DIR] [--keep-corpus] [--no-build]
#                 [--timeout S]
#
# TARGET: one target (gltf, bvh, ..., see --list); all of them when omitted. Each runs S
# seconds (default 60), or N executions with --runs (a long run: --runs 10000000), over its seed
# corpus: fuzz_seeds writes the seeds into DIR/fuzz-work/TARGET/corpus (with the saved inputs of
# tests/fuzz/regressions/TARGET), so nothing committed grows; --keep-corpus goes on from the
# corpus a previous run left there. The fuzz build folder (default build-fuzz: clang, ASan,
# UBSan, -DDEIXIS_FUZZ=ON) is configured when missing and its fuzz targets built (--no-build:
# run the executables as they are, for a long run while the sources change). Scratch files go
# to a RAM folder (/dev/shm) where there is one: the database targets run twice as fast.
#
# A finding is a crash or sanitizer report, an input taking more than 1 s, or more than 2 GB of
# memory; libFuzzer saves the input in DIR/fuzz-work/TARGET/findings/. On a machine busy with
# other work a long run at low priority can be starved for seconds, which libFuzzer would call a
# hang: --timeout S (default 1) lets an input run up to S seconds, saves every input slower
# than 1 s, and afterwards runs each of those alone at most three times; it is a hang when no
# run finishes within 1 s. Prints one line per
# target (executions, executions/s, coverage) and exits 1 when any target had a finding,
# 2 on bad usage.
set -euo pipefail
cd "$(dirname "$0")/.."

# Inputs larger than this are never tried (the seeds are far smaller; SQLite files need room).
declare -A MAX_LEN=(
  [gltf]=65536 [bvh]=16384 [scenario]=16384 [vest]=4096 [orientation_csv]=8192
  [dxrec]=65536 [gesture_db]=262144
  [threespace]=4096 [slimevr]=4096 [glove5dt]=4096 [wiimote]=2048
)
TARGETS=(gltf bvh scenario vest orientation_csv dxrec gesture_db threespace slimevr glove5dt wiimote)

usage() {
  sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}

target="" seconds=60 runs="" build=build-fuzz keep=0 build_first=1 timeout=1
while (($#)); do
  case "$1" in
    --seconds) seconds=${2:?--seconds needs a value}; shift 2 ;;
    --runs) runs=${2:?--runs needs a value}; shift 2 ;;
    --build) build=${2:?--build needs a folder}; shift 2 ;;
    --keep-corpus) keep=1; shift ;;
    --no-build) build_first=0; shift ;;
    --timeout) timeout=${2:?--timeout needs a value}; shift 2 ;;
    --list) printf '%s\n' "${TARGETS[@]}"; exit 0 ;;
    -h|--help) usage ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; usage ;;
    *) [ -z "$target" ] || usage; target=$1; shift ;;
  esac
done
[[ "$seconds" =~ ^[0-9]+$ ]] || { echo "fuzz.sh: --seconds $seconds is not a whole number" >&2; exit 2; }
[[ -z "$runs" || "$runs" =~ ^[0-9]+$ ]] || { echo "fuzz.sh: --runs $runs is not a whole number" >&2; exit 2; }
[[ "$timeout" =~ ^[1-9][0-9]*$ ]] || { echo "fuzz.sh: --timeout $timeout is not a whole number of seconds from 1" >&2; exit 2; }
if [ -n "$target" ]; then
  [ -n "${MAX_LEN[$target]:-}" ] || { echo "fuzz.sh: no target '$target' (tools/fuzz.sh --list)" >&2; exit 2; }
  selected=("$target")
else
  selected=("${TARGETS[@]}")
fi

configure_and_build() {
  if [ ! -f "$build/build.ninja" ]; then
    local launcher=()
    command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
    cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
      -DCMAKE_CXX_COMPILER=clang++ -DDEIXIS_FUZZ=ON -DDEIXIS_BUILD_BENCHMARKS=OFF "${launcher[@]}" >/dev/null
  fi
  cmake --build "$build" -j"$(nproc)" --target fuzz_seeds "${selected[@]/#/fuzz_}"
}

# Seeds, plus every input that once was a finding, in a fresh work corpus.
prepare_corpus() {  # target work
  local corpus=$2/corpus
  if ((keep == 0)) || [ ! -d "$corpus" ]; then
    rm -rf "$corpus"
    "$build/bin/fuzz/fuzz_seeds" "$2/seeds" "$1"
    mkdir -p "$corpus"
    cp "$2/seeds/$1/"* "$corpus/"
    rm -rf "$2/seeds"
    if [ -d "tests/fuzz/regressions/$1" ]; then
      find "tests/fuzz/regressions/$1" -type f ! -name '.*' -exec cp {} "$corpus/" \;
    fi
  fi
}

# TMPDIR of a run: the entries' scratch files, and whatever a killed run leaves. In RAM where
# /dev/shm is writable (SQLite's syncs cost nothing there), else in the work folder.
scratch_folder() {  # work
  if [ -d /dev/shm ] && [ -w /dev/shm ]; then
    mktemp -d /dev/shm/deixis-fuzz.XXXXXX && return
  fi
  mkdir -p "$1/tmp" && echo "$1/tmp"
}

# Runs every input libFuzzer saved as slower than 1 s (only with --timeout above 1) alone, up to
# three times; prints a line for each and returns 1 when one never finishes within 1 s.
retime_slow_units() {  # target work
  local unit status=0 try
  while IFS= read -r unit; do
    for try in 1 2 3; do
      if "$build/bin/fuzz/fuzz_$1" -timeout=1 -rss_limit_mb=2048 "$unit" >/dev/null 2>&1; then
        echo "  slow under load, $try run(s) alone to finish within 1 s: $unit" >&2
        continue 2
      fi
    done
    echo "  HANG: over 1 s in each of 3 runs alone: $unit" >&2
    status=1
  done < <(find "$2/findings" -name 'slow-unit-*' -newer "$2/started")
  return "$status"
}

# One target; prints its line and returns 1 on a finding.
run_target() {  # target
  local name=$1 work="$build/fuzz-work/$1"
  mkdir -p "$work/findings"
  local scratch
  scratch=$(scratch_folder "$work")
  prepare_corpus "$name" "$work"
  local limit=(-max_total_time="$seconds")
  [ -n "$runs" ] && limit=(-runs="$runs")
  ((timeout > 1)) && limit+=(-report_slow_units=1)
  local status=0
  touch "$work/started"
  TMPDIR="$scratch" ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1} \
    UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1} \
    "$build/bin/fuzz/fuzz_$name" -max_len="${MAX_LEN[$name]}" -timeout="$timeout" -rss_limit_mb=2048 \
    "${limit[@]}" -print_final_stats=1 -artifact_prefix="$work/findings/" "$work/corpus" \
    >"$work/log.txt" 2>&1 || status=$?
  if ((status == 0 && timeout > 1)); then
    TMPDIR="$scratch" retime_slow_units "$name" "$work" || status=$?
  fi
  [ "$scratch" = "$work/tmp" ] || rm -rf "$scratch"
  local executions per_second coverage features corpus_size
  executions=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/log.txt" | tail -1)
  per_second=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$work/log.txt" | tail -1)
  coverage=$(grep -o 'cov: [0-9]*' "$work/log.txt" | tail -1 | cut -d' ' -f2)
  features=$(grep -o 'ft: [0-9]*' "$work/log.txt" | tail -1 | cut -d' ' -f2)
  corpus_size=$(find "$work/corpus" -type f | wc -l)
  printf '%-16s %12s %10s %8s %8s %8s  %s\n' "$name" "${executions:-?}" "${per_second:-?}" "${coverage:-?}" \
    "${features:-?}" "$corpus_size" "$( ((status == 0)) && echo ok || echo "FINDING (exit $status)")"
  if ((status != 0)); then
    echo "  log: $work/log.txt" >&2
    grep -m3 -E '^==[0-9]+==ERROR|runtime error|SUMMARY|ALARM|out-of-memory|deadly signal' "$work/log.txt" | sed 's/^/  /' >&2 || true
    find "$work/findings" -type f -newer "$work/started" | sed 's/^/  saved: /' >&2
    return 1
  fi
}

if ((build_first)); then
  configure_and_build
else
  for name in "${selected[@]}"; do
    [ -x "$build/bin/fuzz/fuzz_$name" ] || { echo "fuzz.sh: --no-build: $build/bin/fuzz/fuzz_$name is not built" >&2; exit 2; }
  done
fi
printf '%-16s %12s %10s %8s %8s %8s  %s\n' target executions 'exec/s' cov ft corpus result
failed=0
for name in "${selected[@]}"; do
  run_target "$name" || failed=1
done
if ((failed)); then
  echo "fuzz.sh: findings above; fix the parser and add the input under tests/fuzz/regressions/<target>/" >&2
fi
exit "$failed"
