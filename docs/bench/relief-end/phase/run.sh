#!/bin/bash
# The relief end at shifted linear samples (docs/BENCHMARKS.md, "Relief mapping's end"): p95 of the line's end (the
# `relief` stage's rule) and of the midpoint (Bevy's) on the same samples and fetches, at four phases of the linear
# samples, in the cells where rays miss their first surface (85 and 89 degrees). Usage: run.sh BUILD_DIR (from the
# repository root). Columns: map, view angle, min/max/refine steps, phase, p95 line, p95 midpoint, fetches per pixel,
# rays that missed their first surface (line, midpoint: hidden surface + no hit).
B="${1:?usage: run.sh BUILD_DIR}"
for map in smooth spikes steps noise npot; do
 for a in 85 89; do
  for set in "8 32 6" "16 64 6"; do
   read mn mx rf <<<"$set"
   for ph in 0.25 0.5 0.75 1; do
    line="$map $a $mn/$mx/$rf $ph"
    miss=""
    for mid in 0 1; do
     out=$("$B/runtime/relief" --stages docs/bench/relief-end/phase trace --height assets/textures/${map}_height.png \
       --method relief_phase --view-angle $a --size 128 --set min_steps=$mn --set max_steps=$mx --set refine_steps=$rf \
       --set phase=$ph --set midpoint=$mid 2>&1)
     p=$(echo "$out" | grep "hit error in texels" | sed 's/.*p95 \([^,]*\),.*/\1/')
     f=$(echo "$out" | grep "fetches" | sed 's/.*, \([0-9.]*\) height.*/\1/')
     m=$(echo "$out" | grep "hidden" | sed 's/.*hidden surface \([0-9.]*\)%, no hit \([0-9.]*\)%.*/\1+\2/')
     line="$line $p"; miss="$miss $m"
    done
    echo "$line $f$miss"
   done
  done
 done
done
