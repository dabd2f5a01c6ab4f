#!/bin/bash
# Issue 28, part 3: what reading the node's minimum costs the exact walk (docs/BENCHMARKS.md, "Three more changes"). The max
# pyramid is RG32F (maximum, minimum) since the footprint bound; tolerance 0 reads only the maximum. Timed on one warm
# NVIDIA GPU, both with the CPU bake (RELIEF_BAKE=cpu: the same data): .gpu/relief-gpu-bench as built from the tree, and
# .gpu/relief-gpu-bench-r32f built with r32f.diff (RELIEF_EXPERIMENT_PYR_R32F uploads the CPU-baked pyramid's maxima only,
# as R32F; the shader's .g then reads 0, which only the footprint bound uses). Three rounds in rotated order.
# Recorded in h200/: time_VN/time.{md,csv} as min_read_VN.{md,csv}, check_r/check.md as check_exact_r32f.md, run.log as run2.log.
T0=$(date +%s); DEADLINE=$((T0 + 560))
source "$(dirname "$0")/../gpu_harness.sh"  # .gl, $R, step, materials, time_with, $B, the tarball (as run, inline)
export RELIEF_BAKE=cpu
M=$(materials spikes_pyr0 noise_pyr0 texels_pyr0 smooth_pyr0 walls_pyr0 steps_pyr0 spikes_pom32)
run() {  # run VARIANT ROUND
  case $1 in
    rg) step time_rg$2 70 .gpu/relief-gpu-bench --time $M --textures .gpu/maps --angles 60,80,89 --quick --out $R/time_rg$2;;
    r) RELIEF_EXPERIMENT_PYR_R32F=1 step time_r$2 70 .gpu/relief-gpu-bench-r32f --time $M --textures .gpu/maps --angles 60,80,89 --quick --out $R/time_r$2;;
  esac
}
RELIEF_EXPERIMENT_PYR_R32F=1 step check_r 60 .gpu/relief-gpu-bench-r32f --exact-check --maps .gpu/maps --out $R/check_r
run rg 1; run r 1; run r 2; run rg 2; run rg 3; run r 3
date -u | tee -a $R/run.log
