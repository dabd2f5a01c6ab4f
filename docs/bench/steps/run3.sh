#!/bin/bash
# Issue 28, part 3: the maxima of a node and its three siblings in one read, timed against the walk as it is
# (docs/BENCHMARKS.md, "Fewer reads"). .gpu/ as for docs/bench/tolerance/run28.sh, plus
# .gpu/shaders-a (a copy of shaders/), .gpu/shaders-g (with sibling_block.diff: a textureGather of the 2x2 block of nodes
# at the node's level, kept while the walk stays in the block; at tolerance 0 only, a tolerance reads as before) and
# .gpu/shaders-h (with sibling_block_both.diff: the blocks at any tolerance, the block's minima read by a second gather
# for its first node not passed over). The exact checks, then two rounds of the timings in rotated order, one warm GPU.
# Recorded in h200/: time_VN/time.{md,csv} as sibling_VN.{md,csv}, check_exact_g/check.md as check_exact_sibling.md,
# check_tol_h/check.md as check_tol_sibling_both.md, run.log as run3.log.
T0=$(date +%s); DEADLINE=$((T0 + 560))
source "$(dirname "$0")/../gpu_harness.sh"  # .gl, $R, step, materials, time_with, $B, the tarball (as run, inline)
RELIEF_SHADERS=$PWD/.gpu/shaders-g step check_exact_g 60 $B --exact-check --maps .gpu/maps --out $R/check_exact_g
RELIEF_SHADERS=$PWD/.gpu/shaders-h step check_tol_h 60 $B --exact-check --maps .gpu/maps --out $R/check_tol_h --tolerance-px 0.5
M=$(materials spikes_pyr0 noise_pyr0 texels_pyr0 walls_pyr0 spikes_pyr05 noise_pyr05 texels_pyr05 walls_pyr05 spikes_pom32)
run() { time_with $1 $2 70; }
run a 1; run g 1; run h 1; run h 2; run g 2; run a 2
date -u | tee -a $R/run.log
