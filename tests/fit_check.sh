#!/usr/bin/env bash
# Traces a (fitted) material with `relief trace --material` at every angle of a range and several azimuths
# and checks its p99 hit error, rays that missed their first surface (hidden surface or no hit, as the fit counts
# them) and non-finite results against a budget.
# Usage: fit_check.sh RELIEF MATERIAL BUDGET MIN MAX STEP "AZIMUTHS" SIZE
# Prints one line per view that misses and a summary; exits 1 when any view misses.
set -u
relief="$1" material="$2" budget="$3" lo="$4" hi="$5" step="$6" azimuths="$7" size="$8"
worst=0 worst_at="" misses=0 views=0
for a in $(seq "$lo" "$step" "$hi"); do
  for z in $azimuths; do
    out="$("$relief" trace --material "$material" --view-angle "$a" --azimuth "$z" --size "$size" 2>&1)" || {
      echo "trace failed at $a deg, azimuth $z:"; echo "$out"; exit 1; }
    p99="$(echo "$out" | sed -n 's/.*p99 \([0-9.]*\),.*/\1/p')"
    hidden="$(echo "$out" | sed -n 's/.*hidden surface \([0-9.]*\)%.*/\1/p')"
    nohit="$(echo "$out" | sed -n 's/.*no hit \([0-9.]*\)%.*/\1/p')"
    hidden="$(awk -v h="$hidden" -v m="$nohit" 'BEGIN { print h + m }')"
    nonfinite="$(echo "$out" | sed -n 's/.*non-finite \([0-9.]*\)%.*/\1/p')"
    views=$((views + 1))
    if awk -v p="$p99" -v w="$worst" 'BEGIN { exit !(p > w) }'; then worst="$p99"; worst_at="$a deg, azimuth $z"; fi
    if awk -v p="$p99" -v b="$budget" -v h="$hidden" -v n="$nonfinite" 'BEGIN { exit !(p > b || h > 0 || n > 0) }'; then
      echo "MISS $a deg, azimuth $z: p99 $p99 texels, hidden $hidden%, non-finite $nonfinite%"
      misses=$((misses + 1))
    fi
  done
done
echo "$views views ($lo-$hi deg every $step, azimuths $azimuths, ${size}x$size rays): worst p99 $worst texels ($worst_at); $misses over the budget of $budget"
[ "$misses" -eq 0 ]
