#!/bin/bash
# Issue 28's timings only; everything lands in one tarball ($OUT keeps at most 8 files).
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig
R=/tmp/r; mkdir -p $R
T0=$(date +%s); DEADLINE=$((T0 + 540))
left() { echo $(( DEADLINE - $(date +%s) )); }
pack() { tar czf $OUT/all.tgz -C $R .; cp $R/run.log $OUT/run.log; }
trap pack EXIT
nvidia-smi --query-gpu=name,driver_version,clocks.sm,clocks.max.sm --format=csv 2>&1 | tee -a $R/run.log
B=$PWD/.gpu/relief-gpu-bench
step() { local name=$1 lim=$2; shift 2; local l=$(left); [ $l -lt 10 ] && { echo "$name: skipped (time)" | tee -a $R/run.log; return; }
  [ $lim -gt $l ] && lim=$l; local s=$(date +%s)
  timeout $lim "$@" > $R/$name.log 2>&1; echo "$name: rc $? in $(( $(date +%s) - s )) s" | tee -a $R/run.log; }
for mode in fore plain; do
for m in spikes steps noise smooth npot texels walls size256 size4096; do
  ang=60,80,85,89; case $m in size*) ang=30,60,80,89;; esac
  extra=; [ $mode = fore ] && extra=--foreshortened
  step time_${mode}_$m 45 $B --time .gpu/t28/${m}_pyr05.json,.gpu/t28/${m}_pyr0.json,.gpu/t28/${m}_pom32.json,.gpu/t28/${m}_pom64.json \
    --textures .gpu/maps --angles $ang --quick $extra --out $R/time_${mode}_$m
done; done
date -u | tee -a $R/run.log
