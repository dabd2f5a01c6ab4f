#!/usr/bin/env bash
# relief bench --quick produces the CSV, JSON, Markdown table and the plot on a CPU-only machine; so does the
# map-size sweep (--sizes), with its table and plot against map size.
set -u
relief="$1"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
out="$("$relief" bench --quick --out "$work/b" 2>&1)"; rc=$?
fails=0
[ "$rc" -eq 0 ] || { echo "FAIL bench exit $rc"; echo "$out" | tail -20; fails=1; }
for f in results.csv results.json results.md pareto.png; do
  [ -s "$work/b/$f" ] || { echo "FAIL missing $f"; fails=1; }
done
# 15 quick settings x 3 maps (smooth, spikes, steps) x 5 angles (0, 30, 60, 80, 89).
rows=$(($(wc -l < "$work/b/results.csv") - 1))
[ "$rows" -eq 225 ] || { echo "FAIL expected 225 cases, got $rows"; fails=1; }
grep -q "^\[1/225, " <<<"$out" || { echo "FAIL no progress lines ([k/N, time left])"; fails=1; }
grep -q "Pareto" <<<"$out" || { echo "FAIL no Pareto settings named"; fails=1; }
head -c 8 "$work/b/pareto.png" | od -An -c | grep -q "P   N   G" || { echo "FAIL pareto.png is not a PNG"; fails=1; }
# Every method appears, and no case produced a non-finite hit.
for m in parallax parallax_offset_limited parallax_slope parallax_iterative linear binary secant relief pom pyramidal sphere cone relaxed_cone; do
  grep -q "^$m," "$work/b/results.csv" || { echo "FAIL $m missing"; fails=1; }
done
awk -F'"' 'NR > 1 { split($3, f, ","); if (f[11] + 0 > 0) bad++ } END { exit bad > 0 }' "$work/b/results.csv" \
  || { echo "FAIL non-finite hits"; fails=1; }
# The map-size sweep: generated maps, 6 settings (POM 32 and 64, the four exact stages) x 2 sizes x 4 angles,
# its table against size and its plot; every exact stage exact on every size.
out="$("$relief" bench --quick --sizes 32,64 --out "$work/s" 2>&1)" || { echo "FAIL bench --sizes"; echo "$out" | tail -20; fails=1; }
rows=$(($(wc -l < "$work/s/results.csv") - 1))
[ "$rows" -eq 48 ] || { echo "FAIL size sweep: expected 48 cases, got $rows"; fails=1; }
for f in sizes.md sizes.png; do [ -s "$work/s/$f" ] || { echo "FAIL size sweep: missing $f"; fails=1; }; done
grep -q "| 32² cost | p95 | 64² cost | p95 | 64² / 32² |" "$work/s/sizes.md" || { echo "FAIL sizes.md has no size columns"; fails=1; }
for m in pyramidal sphere cone relaxed_cone; do
  n=$(awk -F'"' -v m="$m" 'NR > 1 && $1 == m "," { split($3, f, ","); if (f[6] + 0 <= 0.05) ok++ } END { print ok + 0 }' "$work/s/results.csv")
  [ "$n" -eq 8 ] || { echo "FAIL size sweep: $m within 0.05 texel (p95) in $n of 8 cases"; fails=1; }
done
"$relief" bench --sizes 2,64 --quick --out "$work/x" >/dev/null 2>&1 && { echo "FAIL --sizes 2 accepted"; fails=1; }
if [ "$fails" -eq 0 ]; then echo "1 passed, 0 failed"; else echo "0 passed, 1 failed"; fi
exit "$fails"
