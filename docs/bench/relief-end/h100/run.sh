#!/bin/bash
# usage: .gpu/run.sh MAP...  (on the GPU machine, from the repository root; results under $OUT)
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig
nvidia-smi -L 2>&1 | head -2 | tee -a $OUT/run.log
for m in "$@"; do
  mkdir -p /tmp/maps-$m && cp .gpu/maps/$m.raw /tmp/maps-$m/
  start=$(date +%s)
  timeout 170 .gpu/relief-gpu-bench --stages tests/stages --maps /tmp/maps-$m --out /tmp/o-$m >> $OUT/run.log 2>&1
  echo "map $m: rc $? in $(( $(date +%s) - start )) s" | tee -a $OUT/run.log
  cp /tmp/o-$m/results.csv $OUT/$m.csv 2>/dev/null
done
date -u | tee -a $OUT/run.log
