#!/usr/bin/env bash
# relief-editor left alone sleeps: no frames and next to no CPU while nothing changes, yet a saved shader file
# still wakes it and is reloaded and drawn. The same run with RELIEF_EDITOR_CONTINUOUS=1 (a frame every loop,
# as before) must fail both checks, which shows they can. Usage: editor_idle_test.sh RELIEF_EDITOR SOURCE_DIR
set -uo pipefail
editor="$1"; src="$2"
source "$(dirname "$0")/xvfb.sh"
editor_test_work
start_xvfb 241 290 || exit 1
export RELIEF_RECOVERY_DIR="$work/recovery" XDG_STATE_HOME="$work/state" RELIEF_CACHE_DIR="$work/cache"
cp -r "$src/shaders" "$work/shaders"
tck=$(getconf CLK_TCK)

cpu_ticks() { awk '{print $14 + $15}' "/proc/$editor_pid/stat"; }
wait_for() {  # wait_for PATTERN COUNT SECONDS
  for _ in $(seq $(( $3 * 10 ))); do
    [ "$(grep -c "$1" "$work/editor.log")" -ge "$2" ] && return 0
    kill -0 "$editor_pid" 2>/dev/null || fail "the editor ended"
    sleep 0.1
  done
  fail "no '$1' ($2) within $3 s"
}
reload_frame() { grep "reload latency" "$work/editor.log" | sed -n "${1}p" | sed 's/^\[frame \([0-9]*\)\].*/\1/'; }

# run MODE: starts the editor, saves the shader, leaves it alone for 3 s, saves again. Sets quiet_ticks (CPU
# while alone) and quiet_frames (frames drawn while alone: from the frame after which the editor first went to
# sleep after the first reload, or from the first reload where it never slept, to the second reload). The
# half-second settle after the first reload is not counted: how many frames it holds depends on the machine's
# speed (40 to 45 on a 2-core CI machine), while a sleeping editor draws none whatever the speed.
run() {
  cp "$src/shaders/stages/shade.glsl" "$work/shaders/stages/shade.glsl"
  if [ "$1" = continuous ]; then
    RELIEF_EDITOR_CONTINUOUS=1 RELIEF_EDITOR_TRACE_IDLE=1 "$editor" --shaders "$work/shaders" --restore no >"$work/editor.log" 2>&1 &
  else
    RELIEF_EDITOR_TRACE_IDLE=1 "$editor" --shaders "$work/shaders" --restore no >"$work/editor.log" 2>&1 &
  fi
  editor_pid=$!
  wait_for "build ok" 1 120
  sleep 2
  echo "// saved once" >>"$work/shaders/stages/shade.glsl"
  wait_for "reload latency" 1 30
  sleep 1.5  # ImGui settles for half a second after the last change
  local c0 c1
  c0=$(cpu_ticks); sleep 3; c1=$(cpu_ticks)
  quiet_ticks=$(( c1 - c0 ))
  echo "// saved twice" >>"$work/shaders/stages/shade.glsl"
  wait_for "reload latency" 2 30
  # The frame after which it first went to sleep after the first reload: every frame from there to the second
  # reload was drawn while alone (a loop that keeps waking to draw counts them all).
  local slept
  slept=$(awk '/reload latency/ { n++ } n == 1 && f == "" && /idle after frame/ { sub(/.*idle after frame /, ""); sub(/;.*/, ""); f = $0 }
               END { print f }' "$work/editor.log")
  [ -n "$slept" ] || slept=$(reload_frame 1)
  quiet_frames=$(( $(reload_frame 2) - slept ))
  grep "reload latency" "$work/editor.log" | sed 's/^/    /'
  kill "$editor_pid"; wait "$editor_pid" 2>/dev/null; editor_pid=""
  echo "  $1: $quiet_ticks CPU ticks (of $tck a second) in 3 s alone; $quiet_frames frames drawn while alone, up to the second reload (frames $(reload_frame 1) to $(reload_frame 2))"
}

echo "== the editor left alone"
run idle
idle_ticks=$quiet_ticks; idle_frames=$quiet_frames
echo "== the same with a frame every loop (RELIEF_EDITOR_CONTINUOUS=1)"
run continuous
cont_ticks=$quiet_ticks; cont_frames=$quiet_frames

# Alone for 3 s: under a third of one core, and asleep: no frame until the second save wakes it (which draws
# the reload's frame, and the one whose latency is logged).
limit=$tck  # one CPU second in 3 s: a third of one core
[ "$idle_ticks" -lt "$limit" ] || fail "the idle editor used $idle_ticks ticks in 3 s (limit $limit)"
[ "$idle_frames" -le 3 ] || fail "the idle editor drew $idle_frames frames while alone for 3 s"
[ "$cont_ticks" -ge "$limit" ] || fail "the continuous editor used only $cont_ticks ticks: the CPU check cannot tell them apart"
[ "$cont_frames" -gt "$idle_frames" ] || fail "the continuous editor drew no more frames ($cont_frames) than the idle one"
echo "editor idle test passed"
