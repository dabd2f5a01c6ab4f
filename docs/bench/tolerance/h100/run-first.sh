#!/bin/bash
# Issue 28's goals on the GPU: bakes, costs with the tolerance, the tolerance's check, the bricks fit in pixels.
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig
T0=$(date +%s); DEADLINE=$((T0 + 570))
left() { echo $(( DEADLINE - $(date +%s) )); }
nvidia-smi -L 2>&1 | head -1 | tee -a $OUT/run.log
nvidia-smi --query-gpu=name,driver_version,clocks.sm,clocks.max.sm --format=csv 2>&1 | tee -a $OUT/run.log
B=$PWD/.gpu/relief-gpu-bench
step() { local name=$1 lim=$2; shift 2; local l=$(left); [ $l -lt 10 ] && { echo "$name: skipped (time)" | tee -a $OUT/run.log; return; }
  [ $lim -gt $l ] && lim=$l; local s=$(date +%s)
  timeout $lim "$@" > $OUT/$name.log 2>&1; echo "$name: rc $? in $(( $(date +%s) - s )) s" | tee -a $OUT/run.log; }
for m in spikes steps noise smooth npot texels walls size256 size4096; do
  ang=60,80,85,89; case $m in size*) ang=30,60,80,89;; esac
  step time_fore_$m 45 $B --time .gpu/t28/${m}_pyr05.json,.gpu/t28/${m}_pyr0.json,.gpu/t28/${m}_pom32.json,.gpu/t28/${m}_pom64.json \
    --textures .gpu/maps --angles $ang --quick --foreshortened --out $OUT/time_fore_$m
done
step check_tol 90 $B --exact-check --maps .gpu/maps --out $OUT/check_tol --tolerance-px 0.5
step scene_noise_cone 200 $B --fit .gpu/scene/noise_cone.json --textures .gpu/scene/tex --scene .gpu/scene/room.rscene --budget-px 0.5 \
  --width 640 --compare --quick --out $OUT/noise_cone
step bakes 60 $B --bake-timing 1024
step bricks_px 120 $B --fit .gpu/bricks/bricks.json --textures .gpu/bricks --view-angles 0:80 --budget-px 0.5 --texel-density 1 -o $OUT/bricks_px_fit.json
for m in spikes steps noise smooth npot texels walls size256 size4096; do
  ang=60,80,85,89; case $m in size*) ang=30,60,80,89;; esac
  step time_plain_$m 45 $B --time .gpu/t28/${m}_pyr05.json,.gpu/t28/${m}_pyr0.json,.gpu/t28/${m}_pom32.json,.gpu/t28/${m}_pom64.json \
    --textures .gpu/maps --angles $ang --quick --out $OUT/time_plain_$m
done
date -u | tee -a $OUT/run.log
