#!/usr/bin/env bash
# Builds the libFuzzer programs (the sanitize preset: clang-14, AddressSanitizer and
# UndefinedBehaviorSanitizer) and runs each fuzz target in turn for the given time, on a corpus
# seeded from tests/assets, examples, tests/fuzz/seeds and tests/fuzz/regressions.
#
# Usage: scripts/fuzz.sh [seconds-per-target] [target...]
#   seconds   run time of each target (default 60)
#   target    obj camera manifest samples image layout strokes points asset wavelet (default: all)
# FUZZ_RUNS=N stops a target after N executions instead (the time still caps it); FUZZ_SEED=S
# fixes libFuzzer's random seed, so that a run can be repeated (CI uses 1).
#
# Corpora grow across runs in build/fuzz/corpus/<target>/. A crash, leak, timeout (5 s) or
# out-of-memory (2 GiB) stops that target and leaves its input in build/fuzz/artifacts/<target>/;
# keep it in tests/fuzz/regressions/<target>/ once fixed (README, "Fuzzing"). Exits non-zero if
# any target failed. Prints the executions, executions per second and corpus size of each.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

seconds="${1:-60}"
[ $# -gt 0 ] && shift
all=(obj camera manifest samples image layout strokes points asset wavelet)
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=("${all[@]}")

# Inputs longer than this are never tried: long enough for the seeds, short enough to stay fast.
declare -A max_len=([obj]=32768 [camera]=4096 [manifest]=8192 [samples]=4096 [image]=32768
                    [layout]=16384 [strokes]=8192 [points]=8192 [asset]=65536 [wavelet]=16384)
for t in "${targets[@]}"; do
  [ -n "${max_len[$t]:-}" ] || { echo "fuzz: unknown target '$t' (${all[*]})" >&2; exit 2; }
done

cmake --preset sanitize > /dev/null
cmake --build --preset sanitize -j "$(nproc)" --target "${targets[@]/%/_fuzz}"

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export LSAN_OPTIONS="suppressions=$root/.ci/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

# Copies the files of the given folders (those that exist) into `dest`, named by content.
seed() {
  local dest="$1" f
  shift
  for f in "$@"; do
    [ -f "$f" ] && cp "$f" "$dest/$(sha1sum "$f" | cut -c1-16)"
  done
  return 0
}

work="$root/build/fuzz"
failed=()
summary=()
for t in "${targets[@]}"; do
  corpus="$work/corpus/$t" seeds="$work/seeds/$t" artifacts="$work/artifacts/$t"
  rm -rf "$seeds"
  mkdir -p "$corpus" "$seeds" "$artifacts"
  shopt -s nullglob globstar
  case "$t" in
    obj) seed "$seeds" tests/assets/meshes/*.obj examples/*.obj ;;
    camera) seed "$seeds" examples/**/*.camera.json ;;
  esac
  seed "$seeds" "tests/fuzz/seeds/$t"/* "tests/fuzz/regressions/$t"/*
  shopt -u nullglob globstar
  options=()
  [ -n "${FUZZ_RUNS:-}" ] && options+=(-runs="$FUZZ_RUNS")
  [ -n "${FUZZ_SEED:-}" ] && options+=(-seed="$FUZZ_SEED")
  log="$work/$t.log"
  echo "== fuzz $t for ${seconds} s (log: ${log#"$root"/})"
  status=0
  # The fixture's own seeds (files it names by hash) are written into the seed folder at start.
  ASPECT_FUZZ_FIXTURE_SEEDS="$seeds" "build/sanitize/tests/${t}_fuzz" \
    -max_total_time="$seconds" "${options[@]}" -max_len="${max_len[$t]}" -timeout=5 \
    -rss_limit_mb=2048 -malloc_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$artifacts/" "$corpus" "$seeds" > "$log" 2>&1 || status=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(grep -oE 'cov: [0-9]+ ft: [0-9]+ corp: [0-9]+/[0-9a-zA-Z]+' "$log" | tail -1 || true)
  line="$t: ${execs:-?} executions, ${rate:-?}/s, ${cov:-no coverage line}"
  if [ "$status" -ne 0 ]; then
    line+=" -- FAILED (exit $status): $(grep -m1 -E '^==[0-9]+==ERROR|^SUMMARY|runtime error|CHECK\(' "$log" || echo 'see the log')"
    failed+=("$t")
  fi
  echo "$line"
  summary+=("$line")
done

echo "== fuzz summary"
printf '%s\n' "${summary[@]}"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: ${failed[*]} failed; inputs in build/fuzz/artifacts/" >&2
  exit 1
fi
