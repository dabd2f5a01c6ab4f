#!/bin/bash
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig
nvidia-smi -L 2>&1 | head -1 | tee -a $OUT/run.log
B=$PWD/.gpu/relief-gpu-bench
start=$(date +%s)
timeout 60 $B --exact-check --maps .gpu/maps --out $OUT/check > $OUT/check.log 2>&1
echo "check: rc $? in $(( $(date +%s) - start )) s" | tee -a $OUT/run.log
cat $OUT/check/check.md >> $OUT/run.log
start=$(date +%s)
timeout 100 $B --fit .gpu/bricks/bricks.json --textures .gpu/bricks --view-angles 0:80 --budget 0.5 -o $OUT/bricks-fit.json > $OUT/fit.log 2>&1
echo "fit: rc $? in $(( $(date +%s) - start )) s" | tee -a $OUT/run.log
date -u | tee -a $OUT/run.log
