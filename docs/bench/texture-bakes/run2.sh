#!/bin/bash
# On the GPU machine, from the repository root: the bakes from the uploaded height texture with the final bakers
# (.gpu/relief-gpu-bench), and the first version of this change (.gpu/relief-gpu-bench-a: the texture mapped
# into a buffer by a pass of its own, the cone search unsorted) in the same call.
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig
nvidia-smi -L 2>&1 | head -1 | tee -a $OUT/run.log
for rep in 1 2; do
  start=$(date +%s)
  timeout 200 .gpu/relief-gpu-bench --bake-timing 1024,2048 > $OUT/bakes-$rep.md 2>&1
  echo "bakes $rep: rc $? in $(( $(date +%s) - start )) s" | tee -a $OUT/run.log
done
start=$(date +%s)
timeout 100 .gpu/relief-gpu-bench-a --bake-timing 1024 > $OUT/bakes-a.md 2>&1
echo "bakes (first version): rc $? in $(( $(date +%s) - start )) s" | tee -a $OUT/run.log
