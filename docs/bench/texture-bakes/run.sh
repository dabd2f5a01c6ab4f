#!/bin/bash
# On the GPU machine, from the repository root (see README.md here): the bakes from the uploaded height texture,
# then the watertight check and the bricks fit with the final stage files (../watertight/check-final.sh).
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig
nvidia-smi -L 2>&1 | head -1 | tee -a $OUT/run.log
B=$PWD/.gpu/relief-gpu-bench
start=$(date +%s)
timeout 240 $B --bake-timing 1024,2048 > $OUT/bakes.md 2>&1
echo "bakes: rc $? in $(( $(date +%s) - start )) s" | tee -a $OUT/run.log
bash docs/bench/watertight/check-final.sh
