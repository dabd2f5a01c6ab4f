#!/bin/bash
# The relief end comparison of docs/BENCHMARKS.md: p95 etc. for three end rules at equal fetches.
# Columns: map, view angle, min/max/refine steps, stage, p95, p99, mean, max (texels), hidden surface, no hit, fetches per pixel.
B="${1:?usage: run.sh BUILD_DIR (from the repository root)}"
R="$B/runtime/relief"
for map in smooth spikes steps noise npot; do
 for a in 0 30 60 80 85 89; do
  for set in "8 32 6" "16 64 6"; do
   read mn mx rf <<<"$set"
   for m in relief_lower_end bevy_relief relief; do
    out=$($R --stages tests/stages trace --height assets/textures/${map}_height.png --method $m --view-angle $a --size 128 --set min_steps=$mn --set max_steps=$mx --set refine_steps=$rf 2>&1)
    e=$(echo "$out" | grep "hit error" | sed 's/.*mean \([^,]*\), p95 \([^,]*\), p99 \([^,]*\), max \(.*\)/\2 \3 \1 \4/')
    h=$(echo "$out" | grep "hidden" | sed 's/.*hidden surface \([^,]*\), no hit \([^,]*\),.*, \([0-9.]*\) height.*/\1 \2 \3/')
    echo "$map $a $mn/$mx/$rf $m $e $h"
   done
  done
 done
done
