#!/bin/bash
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig
nvidia-smi -L 2>&1 | head -1 | tee -a $OUT/run.log
B=$PWD/.gpu/relief-gpu-bench
start=$(date +%s)
timeout 150 $B --exact-check --maps .gpu/maps --out $OUT/check > $OUT/check.log 2>&1
echo "check: rc $? in $(( $(date +%s) - start )) s" | tee -a $OUT/run.log
cat $OUT/check/check.md >> $OUT/run.log 2>/dev/null
for m in noise_cone stones_sphere; do
  start=$(date +%s)
  timeout 200 $B --fit .gpu/scene/$m.json --textures .gpu/scene/tex --scene .gpu/scene/room.rscene --budget-px 0.5 --width 1280 \
    --compare --quick --out $OUT/$m > $OUT/$m.log 2>$OUT/$m.err
  echo "$m: rc $? in $(( $(date +%s) - start )) s" | tee -a $OUT/run.log
done
date -u | tee -a $OUT/run.log
