#!/usr/bin/env bash
# tests/fuzz/run.sh --build DIR [--seconds N]: replays every committed corpus, then fuzzes each
# harness for N seconds (default 60). Prints per harness: executions, exec/s, coverage
# (libFuzzer's cov: edges and ft: features), crashes. Exit 1 when any harness crashed
# (replay or fuzzing); the crashing inputs are in DIR/crashes/HARNESS/.
# Called by `./momenta fuzz` and (with a short budget) by `./momenta test`.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
BUILD="" SECONDS_EACH=60
while (($#)); do
  case "$1" in
    --build) BUILD="$2"; shift 2 ;;
    --seconds) SECONDS_EACH="$2"; shift 2 ;;
    *) echo "usage: run.sh --build DIR [--seconds N]" >&2; exit 2 ;;
  esac
done
[[ -n "$BUILD" && -f "$BUILD/fuzzers.txt" ]] || { echo "run.sh: --build DIR (with fuzzers.txt) required" >&2; exit 2; }
[[ "$SECONDS_EACH" =~ ^[0-9]+$ ]] || { echo "run.sh: --seconds needs a whole number, got '$SECONDS_EACH'" >&2; exit 2; }

# Sanitizer reports abort (libFuzzer then writes the input); no leak checking of the
# process-lifetime statics the readers keep (they are not leaks of a run).
export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
# -timeout: one input taking > 10 s is a hang (reported as a crash). -rss_limit_mb: an input
# that makes a reader allocate > 2 GB is reported too.
COMMON=(-timeout=10 -rss_limit_mb=2048 -print_final_stats=1)

failed=0
printf '%-24s %10s %8s %7s %7s %8s  %s\n' harness executions exec/s cov ft crashes replay >&2
while read -r h; do
  [[ -n "$h" ]] || continue
  seeds="$HERE/corpus/$h"
  work="$BUILD/work/$h"
  crashes="$BUILD/crashes/$h"
  mkdir -p "$work" "$crashes"
  log="$BUILD/logs/$h"
  mkdir -p "$(dirname "$log")"
  # 1. replay: every committed input (seeds and regression crashes) must run clean.
  replay=ok
  if ! "$BUILD/$h" "${COMMON[@]}" -runs=0 "$seeds" >"$log.replay" 2>&1; then
    replay=FAILED
    failed=1
    grep -E "ERROR|SUMMARY|invariant|Running:" "$log.replay" | tail -5 >&2 || true
  fi
  # 2. fuzz: new inputs go to the working corpus (build dir), the committed seeds stay as they are.
  before=$(find "$crashes" -type f | wc -l)
  rc=0
  if ((SECONDS_EACH > 0)); then
    "$BUILD/$h" "${COMMON[@]}" -max_total_time="$SECONDS_EACH" -artifact_prefix="$crashes/" \
      "$work" "$seeds" >"$log.fuzz" 2>&1 || rc=$?
  else
    : >"$log.fuzz"
  fi
  after=$(find "$crashes" -type f | wc -l)
  new=$((after - before))
  ((rc != 0 && new == 0)) && new=1   # a crash libFuzzer could not write out still counts
  ((new > 0)) && failed=1
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log.fuzz" | tail -1)
  last=$(grep -E '^#[0-9]+' "$log.fuzz" | tail -1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  eps=$(sed -n 's/.* exec\/s: \([0-9]*\).*/\1/p' <<<"$last")
  printf '%-24s %10s %8s %7s %7s %8s  %s\n' "$h" "${execs:--}" "${eps:--}" "${cov:--}" "${ft:--}" "$new" "$replay" >&2
  if ((new > 0)); then
    grep -E "ERROR|SUMMARY|invariant|Test unit written" "$log.fuzz" | tail -6 >&2 || true
  fi
done <"$BUILD/fuzzers.txt"
if ((failed)); then
  echo "fuzz: FAILED (logs: $BUILD/logs/, crashing inputs: $BUILD/crashes/; tests/fuzz/README.md)" >&2
  exit 1
fi
echo "fuzz: no crash" >&2
