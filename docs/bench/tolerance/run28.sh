#!/bin/bash
# Issue 28's goals on the GPU: costs with the tolerance (two frames), the tolerance's check, the noise_cone scene fit,
# the bakes, the bricks fit in pixels. Everything lands in $OUT/all.tgz: the device tool brings back at most 8 files
# (the first run of 2026-12-24 wrote one per step and lost the rest).
T0=$(date +%s); DEADLINE=$((T0 + 570))  # counted from the start: the device tool's limit includes the unpacking
source "$(dirname "$0")/../gpu_harness.sh"  # .gl, $R, step, $B, the tarball
timings() {  # timings MODE [--foreshortened]
  for m in spikes steps noise smooth npot texels walls size256 size4096; do
    ang=60,80,85,89; case $m in size*) ang=30,60,80,89;; esac
    step time_$1_$m 45 $B --time .gpu/t28/${m}_pyr05.json,.gpu/t28/${m}_pyr0.json,.gpu/t28/${m}_pom32.json,.gpu/t28/${m}_pom64.json \
      --textures .gpu/maps --angles $ang --quick $2 --out $R/time_$1_$m
  done
}
timings fore --foreshortened
step check_tol 90 $B --exact-check --maps .gpu/maps --out $R/check_tol --tolerance-px 0.5
step scene_noise_cone 200 $B --fit .gpu/scene/noise_cone.json --textures .gpu/scene/tex --scene .gpu/scene/room.rscene --budget-px 0.5 \
  --width 640 --compare --quick --out $R/noise_cone
step bakes 60 $B --bake-timing 1024
step bricks_px 120 $B --fit .gpu/bricks/bricks.json --textures .gpu/bricks --view-angles 0:80 --budget-px 0.5 --texel-density 1 -o $R/bricks_px_fit.json
timings plain
date -u | tee -a $R/run.log
