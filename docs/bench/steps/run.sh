#!/bin/bash
# Issue 28, part 3: two changes to the pyramid walk's step, timed A/B/C on one warm NVIDIA GPU (docs/BENCHMARKS.md,
# "Three more changes, measured"). .gpu/ as for docs/bench/tolerance/run28.sh (relief-gpu-bench, maps, t28), plus three copies of
# shaders/: .gpu/shaders-a as it is, .gpu/shaders-b with both_reads.diff applied to stages/pyramidal.glsl (the node's
# extremes and the cell's patch read at the top of every step, by every ray), .gpu/shaders-c with cell_max.diff on top of
# b (at level 0 the cell's own maximum, from the same read, passes over a cell without solving its patch).
# The exact check (tolerance 0) of b and c, then three rounds of the timings in rotated order; one tarball back.
# Recorded in h200/: time_VN/time.{md,csv} as both_reads_VN.{md,csv}, check_exact_V/check.md as check_exact_V.md, run.log.
T0=$(date +%s); DEADLINE=$((T0 + 560))  # the device tool's limit counts the unpacking
source "$(dirname "$0")/../gpu_harness.sh"  # .gl, $R, step, materials, time_with, $B, the tarball (as run, inline)
for v in b c; do
  export RELIEF_SHADERS=$PWD/.gpu/shaders-$v
  step check_exact_$v 60 $B --exact-check --maps .gpu/maps --out $R/check_exact_$v
done
M=$(materials spikes_pyr0 noise_pyr0 texels_pyr0 smooth_pyr0 walls_pyr0 spikes_pyr05 texels_pyr05 spikes_pom32)
for k in 1 2 3; do
  case $k in 1) order="a b c";; 2) order="b c a";; 3) order="c a b";; esac
  for v in $order; do time_with $v $k 60; done
done
date -u | tee -a $R/run.log
