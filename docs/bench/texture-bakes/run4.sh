#!/bin/bash
# On the GPU machine, from the repository root: the cost of the patch test's margin, two forms against the
# stage files of this commit, in turn and twice (.gpu/shaders-before, -a: the height term as a constant, heights
# being in [0, 1]; -b: a, and the across term from the ray's whole path instead of the cell's exit).
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig
nvidia-smi -L 2>&1 | head -1 | tee -a $OUT/run.log
B=$PWD/.gpu/relief-gpu-bench
L=$(ls .gpu/time/spikes_*.json | tr '\n' ',' | sed 's/,$//')
for rep in 1 2; do for v in before a b; do
  start=$(date +%s)
  RELIEF_SHADERS=$PWD/.gpu/shaders-$v timeout 90 $B --time $L --textures .gpu/time --angles 60:80:20 --out $OUT/t > $OUT/t.log 2>&1
  echo "time $v $rep: rc $? in $(( $(date +%s) - start )) s" | tee -a $OUT/run.log
  grep "^| [0-9m]" $OUT/t/time.md >> $OUT/run.log
  cp $OUT/t/time.md $OUT/time-$v-$rep.md
done; done
rm -rf $OUT/t $OUT/t.log
date -u | tee -a $OUT/run.log
