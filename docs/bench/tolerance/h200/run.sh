#!/bin/bash
# As run on 2026-12-24 (docs/BENCHMARKS.md, "The tolerance on the bench's frames"; docs/SCENES.md, "The comparison, measured").
# .gpu/ as for run28.sh, plus .gpu/shaders-a (a copy of shaders/) and .gpu/shaders-b (the same with reciprocal.diff applied
# to stages/pyramidal.glsl).
# The exact checks (tolerance 0 and 0.5 px) and the scene comparisons, timed in rotated rounds; one tarball back.
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig
R=/tmp/r; mkdir -p $R
T0=$(date +%s); DEADLINE=$((T0 + 430))
left() { echo $(( DEADLINE - $(date +%s) )); }
pack() { tar czf $OUT/all.tgz -C $R .; cp $R/run.log $OUT/run.log; }
trap pack EXIT
nvidia-smi --query-gpu=name,driver_version,clocks.sm,clocks.max.sm --format=csv 2>&1 | tee -a $R/run.log
B=$PWD/.gpu/relief-gpu-bench
step() { local name=$1 lim=$2; shift 2; local l=$(left); [ $l -lt 10 ] && { echo "$name: skipped (time)" | tee -a $R/run.log; return; }
  [ $lim -gt $l ] && lim=$l; local s=$(date +%s)
  timeout $lim "$@" > $R/$name.log 2>$R/$name.err; echo "$name: rc $? in $(( $(date +%s) - s )) s" | tee -a $R/run.log; }
step check_exact 60 $B --exact-check --maps .gpu/maps --out $R/check_exact
step check_tol 60 $B --exact-check --maps .gpu/maps --out $R/check_tol --tolerance-px 0.5
# Part 3, one change: the pyramid walk's exits by one reciprocal per ray (shaders-b) against two divisions per step (shaders-a).
export RELIEF_SHADERS=$PWD/.gpu/shaders-b
step check_exact_b 60 $B --exact-check --maps .gpu/maps --out $R/check_exact_b
M=.gpu/t28/spikes_pyr0.json,.gpu/t28/noise_pyr0.json,.gpu/t28/texels_pyr0.json,.gpu/t28/smooth_pyr0.json,.gpu/t28/spikes_pom32.json
for k in 1 2; do for v in a b; do
  export RELIEF_SHADERS=$PWD/.gpu/shaders-$v
  step ab_${v}$k 60 $B --time $M --textures .gpu/maps --angles 60,80,89 --quick --out $R/ab_${v}$k
done; done
unset RELIEF_SHADERS
for m in noise_cone stones_sphere; do
  step scene_$m 150 $B --fit .gpu/scene/$m.json --textures .gpu/scene/tex --scene .gpu/scene/room.rscene --budget-px 0.5 \
    --width 640 --compare --quick --out $R/scene_$m
done
date -u | tee -a $R/run.log
