#!/bin/bash
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig
nvidia-smi -L 2>&1 | head -1 | tee -a $OUT/run.log
B=$PWD/.gpu/relief-gpu-bench
L=$(ls .gpu/time/spikes_*.json | tr '\n' ',' | sed 's/,$//')
for rep in 1; do for v in old new; do
  case $v in new) S=$PWD/shaders;; old) S=$PWD/.gpu/shaders-old;; esac
  start=$(date +%s)
  RELIEF_SHADERS=$S timeout 60 $B --time $L --textures .gpu/time --angles 60:80:20 --out $OUT/time-$v-$rep > $OUT/time-$v-$rep.log 2>&1
  echo "time $v $rep: rc $? in $(( $(date +%s) - start )) s" | tee -a $OUT/run.log
  grep "^| [0-9m]" $OUT/time-$v-$rep/time.md >> $OUT/run.log
done; done
date -u | tee -a $OUT/run.log
