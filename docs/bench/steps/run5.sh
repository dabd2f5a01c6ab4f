#!/bin/bash
# After issue 28: what the repeat walk's outside-the-map code costs (docs/BENCHMARKS.md, "The repeat walk without
# the outside walk"). .gpu/shaders-a (the tree before, a copy of shaders/) against .gpu/shaders-w (under repeat the
# walk folds its first cell into the period, so `inside` is a constant true and the outside walk is not compiled) and
# .gpu/shaders-x (that, and the patch's corner texels wrapped by one subtraction in place of relief_wrap_index's
# modulo). Three rounds in rotated order on one warm NVIDIA GPU, then the exact check of each changed walk.
# Ran on an H200; recorded in h200/: time_VN/time.{md,csv} as repeat_VN.{md,csv}, check_exact_V/check.md as
# check_exact_repeat_V.md, run.log as run5.log.
T0=$(date +%s); DEADLINE=$((T0 + 560))
source "$(dirname "$0")/../gpu_harness.sh"
M=$(materials spikes_pyr0 noise_pyr0 texels_pyr0 walls_pyr0 smooth_pyr0 spikes_pyr05 noise_pyr05 spikes_pom32)
run() { time_with $1 $2 70; }
run a 1; run w 1; run x 1
run x 2; run a 2; run w 2
run w 3; run x 3; run a 3
for v in x w; do RELIEF_SHADERS=$PWD/.gpu/shaders-$v step check_exact_$v 40 $B --exact-check --maps .gpu/maps --out $R/check_exact_$v; done
date -u | tee -a $R/run.log
