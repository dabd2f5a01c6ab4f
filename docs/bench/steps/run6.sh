#!/bin/bash
# After issue 28, the second run (docs/BENCHMARKS.md, "The repeat walk without the outside walk"): run5.sh's kept change
# (.gpu/shaders-w) against the tree before it (.gpu/shaders-a) and against w with the gather's test reduced to the far
# corner under repeat (.gpu/shaders-y: the walk keeps the cell in the period, so c >= 0 always), on the card the device
# tool gives (the goal's figures were an H100's). Three rounds in rotated order, then the exact check of y.
# Ran on an H100; recorded in h100/: time_VN/time.{md,csv} as repeat2_VN.{md,csv}, check_exact_y/check.md as
# check_exact_repeat_y.md, run.log as run6.log.
T0=$(date +%s); DEADLINE=$((T0 + 560))
source "$(dirname "$0")/../gpu_harness.sh"
M=$(materials spikes_pyr0 noise_pyr0 texels_pyr0 walls_pyr0 smooth_pyr0 spikes_pyr05 noise_pyr05 spikes_pom32)
run() { time_with $1 $2 70; }
run a 1; run w 1; run y 1
run y 2; run a 2; run w 2
run w 3; run y 3; run a 3
RELIEF_SHADERS=$PWD/.gpu/shaders-y step check_exact_y 40 $B --exact-check --maps .gpu/maps --out $R/check_exact_y
date -u | tee -a $R/run.log
