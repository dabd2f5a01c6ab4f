#!/bin/bash
# usage: .gpu/check.sh  (on the GPU machine, from the repository root; results under $OUT)
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig
nvidia-smi -L 2>&1 | head -2 | tee -a $OUT/run.log
B=$PWD/.gpu/relief-gpu-bench
for v in new old noray; do
  case $v in new) S=$PWD/shaders;; old) S=$PWD/.gpu/shaders-old;; noray) S=$PWD/.gpu/shaders-noray;; esac
  start=$(date +%s)
  RELIEF_SHADERS=$S timeout 150 $B --exact-check --maps .gpu/maps --out $OUT/check-$v > $OUT/check-$v.log 2>&1
  echo "check $v: rc $? in $(( $(date +%s) - start )) s" | tee -a $OUT/run.log
  cat $OUT/check-$v/check.md >> $OUT/run.log 2>/dev/null
done
for v in new old; do
  case $v in new) S=$PWD/shaders;; old) S=$PWD/.gpu/shaders-old;; esac
  start=$(date +%s)
  RELIEF_SHADERS=$S timeout 120 $B --fit .gpu/bricks/bricks.json --textures .gpu/bricks --view-angles 0:80 --budget 0.5 -o $OUT/bricks-fit-$v.json > $OUT/fit-$v.log 2>&1
  echo "fit $v: rc $? in $(( $(date +%s) - start )) s" | tee -a $OUT/run.log
done
date -u | tee -a $OUT/run.log
