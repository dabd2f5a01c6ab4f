# The frame of the GPU scripts (docs/bench/tolerance/run28.sh, docs/bench/steps/run*.sh), sourced on the device machine
# from the repository root once DEADLINE is set (seconds since the epoch; the device tool's limit counts the unpacking).
# It unpacks the .gl libraries, writes the card to $R/run.log, packs $R into $OUT/all.tgz with run.log beside it on
# exit (the device tool brings back at most 8 files), and gives $B, the bench, and
#   step NAME LIMIT CMD...: CMD with its output in $R/NAME.log, cut at LIMIT seconds or the time left (skipped under 10),
#   its exit code and seconds in run.log;
#   materials NAME...: the materials .gpu/t28/NAME.json as one comma-separated list (for --time);
#   time_with V N LIMIT: step time_VN, the bench's --time of the script's $M at 60, 80 and 89 degrees (--quick) with the
#   stage files .gpu/shaders-V, into $R/time_VN (docs/bench/steps/run*.sh).
# The scripts under docs/bench/tolerance/h100 and h200 are records of earlier runs and keep these lines inline.
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig
R=/tmp/r; mkdir -p $R
left() { echo $(( DEADLINE - $(date +%s) )); }
pack() { tar czf $OUT/all.tgz -C $R .; cp $R/run.log $OUT/run.log; }
trap pack EXIT
nvidia-smi --query-gpu=name,driver_version,clocks.sm,clocks.max.sm --format=csv 2>&1 | tee -a $R/run.log
B=$PWD/.gpu/relief-gpu-bench
step() { local name=$1 lim=$2; shift 2; local l=$(left); [ $l -lt 10 ] && { echo "$name: skipped (time)" | tee -a $R/run.log; return; }
  [ $lim -gt $l ] && lim=$l; local s=$(date +%s)
  timeout $lim "$@" > $R/$name.log 2>&1; echo "$name: rc $? in $(( $(date +%s) - s )) s" | tee -a $R/run.log; }
materials() { local m l=""; for m in "$@"; do l="$l${l:+,}.gpu/t28/$m.json"; done; echo "$l"; }
time_with() { RELIEF_SHADERS=$PWD/.gpu/shaders-$1 step time_$1$2 $3 $B --time $M --textures .gpu/maps --angles 60,80,89 --quick --out $R/time_$1$2; }
