#!/bin/bash
# Issue 28, part 3: what the footprint bound's code costs the exact walk when it is not used (docs/BENCHMARKS.md, "Less
# code"): .gpu/shaders-a (a copy of shaders/) against .gpu/shaders-n, the same with pyramidal's tolerance_px
# declared structural (`@param tolerance_px float 0 0 4 structural`), so that a material at tolerance 0 passes the literal
# 0.0 and the compiler drops the bound's code. Two rounds in rotated order on one warm NVIDIA GPU, then the exact check.
# The tree now declares it `literal_at=0` (docs/STAGES.md), which generates the same code at 0 (a live uniform otherwise).
# Recorded in h100/: time_VN/time.{md,csv} as literal_VN.{md,csv}, check_exact_n/check.md as check_exact_literal.md,
# run.log as run4.log.
T0=$(date +%s); DEADLINE=$((T0 + 330))
source "$(dirname "$0")/../gpu_harness.sh"  # .gl, $R, step, materials, time_with, $B, the tarball (as run, inline)
M=$(materials spikes_pyr0 noise_pyr0 texels_pyr0 walls_pyr0 smooth_pyr0 spikes_pom32)
run() { time_with $1 $2 60; }
run a 1; run n 1; run n 2; run a 2
RELIEF_SHADERS=$PWD/.gpu/shaders-n step check_exact_n 30 $B --exact-check --maps .gpu/maps --out $R/check_exact_n
date -u | tee -a $R/run.log
