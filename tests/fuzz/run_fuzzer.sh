#!/usr/bin/env bash
# A bounded libFuzzer run, as the test suite runs it: the seed corpus (copied: nothing is written into the
# source tree), SECONDS of fuzzing, a report. A crash, a hang (-timeout) or a property failure fails the test
# and prints the input; add it to tests/fuzz/regressions/NAME/ so the ordinary suite replays it for good.
# Usage: run_fuzzer.sh FUZZER NAME SEED_DIR SECONDS
set -euo pipefail
fuzzer="$1"; name="$2"; seeds="$3"; seconds="$4"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/corpus" "$work/artifacts"
cp "$seeds"/* "$work/corpus/" 2>/dev/null || true
set +e
ASAN_OPTIONS="${ASAN_OPTIONS:-}:detect_leaks=1" LSAN_OPTIONS="suppressions=$(dirname "$0")/lsan.supp" "$fuzzer" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=4096 \
  -max_len=65536 -artifact_prefix="$work/artifacts/" -print_final_stats=1 "$work/corpus" >"$work/log" 2>&1
rc=$?
set -e
grep -E "^(stat::number_of_executed_units|stat::peak_rss_mb|#[0-9]+ *DONE)" "$work/log" | sed "s/^/$name: /" || true
echo "$name: corpus grew to $(ls "$work/corpus" | wc -l) inputs"
if [ "$rc" -ne 0 ] || [ -n "$(ls "$work/artifacts")" ]; then
  tail -60 "$work/log"
  for a in "$work"/artifacts/*; do
    [ -e "$a" ] || continue
    echo "$name: finding $(basename "$a") ($(wc -c <"$a") bytes), base64:"
    base64 -w 100 "$a"
  done
  echo "FAIL: $name found a problem (add the input to tests/fuzz/regressions/$name/)"
  exit 1
fi
echo "$name: no findings in ${seconds}s"
