#!/bin/bash
# On the GPU machine, from the repository root: the bakes from the uploaded height texture, and two variants of
# the cone map's search in the same call, twice in turn: .gpu/relief-gpu-bench (the search as before),
# -b (nodes rejected without the square root), -c (b, and the children pushed in order of their bound).
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig
nvidia-smi -L 2>&1 | head -1 | tee -a $OUT/run.log
start=$(date +%s)
timeout 200 .gpu/relief-gpu-bench --bake-timing 1024,2048 > $OUT/bakes.md 2>&1
echo "bakes: rc $? in $(( $(date +%s) - start )) s" | tee -a $OUT/run.log
for rep in 1 2; do for v in "" -b -c; do
  timeout 60 .gpu/relief-gpu-bench$v --bake-timing 1024 > $OUT/x.md 2>&1
  echo "variant '$v' rep $rep: rc $?" | tee -a $OUT/run.log
  grep -E "conemap|relaxedcone" $OUT/x.md | head -2 | tee -a $OUT/run.log
done; done
rm -f $OUT/x.md
