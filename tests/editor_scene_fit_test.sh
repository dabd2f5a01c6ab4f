#!/usr/bin/env bash
# The editor's Fit panel on the loaded scene and the preview's overlay, driven with real X input (xdotool under its
# own Xvfb) on a scene another writer made (tests/scenes/make_scenes.py): the overlay's error in pixels and branch
# views of the material as it is (one stage: one branch); View > Fit to my scene..., "the scene's pixels", Measure
# (every candidate traced at every covered pixel of the three cameras, between frames); the check passes; Apply puts
# the dispatch in the material and the overlay shows its branches; Ctrl+Z takes it back. Each screenshot (the
# preview's button) must differ from the one before it.
# Usage: editor_scene_fit_test.sh RELIEF_EDITOR SOURCE_DIR
set -uo pipefail
editor="$(realpath "$1")"; src="$(realpath "$2")"
source "$(dirname "$0")/xvfb.sh"
editor_test_work
command -v xdotool >/dev/null || fail "xdotool is not installed (apt-get install xdotool)"
start_xvfb 291 340 || exit 1
export RELIEF_RECOVERY_DIR="$work/recovery" XDG_STATE_HOME="$work/state" RELIEF_CACHE_DIR="$work/cache"
python3 "$src/tests/scenes/make_scenes.py" "$work/sc" --triangles 2000 >/dev/null || fail "make_scenes.py"
mkdir -p "$work/materials" "$work/textures"
cp "$src/assets/materials/steps_pom.json" "$work/materials/" && cp "$src/assets/textures/steps_height.png" "$work/textures/" ||
  fail "could not copy the material"
cd "$work"
"$editor" "$work/materials/steps_pom.json" --scene "$work/sc/room.gltf" --autosave-ms 100000 >"$work/editor.log" 2>&1 &
editor_pid=$!
timeout 60 xdotool search --sync --onlyvisible --name '^Relief' >/dev/null 2>&1 || fail "no editor window"
sleep 3
# Waits up to $2 seconds for the log to hold $1 (an extended regular expression), past line $3 (default 0).
wait_log() {
  for _ in $(seq $(( $2 * 5 ))); do tail -n +$(( ${3:-0} + 1 )) "$work/editor.log" | grep -Eq "$1" && return 0; sleep 0.2; done
  return 1
}
lines() { wc -l <"$work/editor.log"; }
# Geometry at 1600x900: the overlay list right of the camera list, its items (off, branch, error px) 19 px apart;
# the Fit panel, dragged by its title bar 800 px to the left, over the graph.
OVERLAY_X=1205; OVERLAY_Y=60; BRANCH_Y=99; ERROR_Y=118
VIEW=107; FIT_ITEM_Y=74
SCENE_RADIO="489 79"; FETCHES="474 203"; MEASURE="278 228"; APPLY="269 430"

grep -q 'scene room.gltf: 6 draws, 1276 triangles, 3 cameras' "$work/editor.log" || fail "--scene did not load the room"
shot plain; step "--scene: the first camera"
n=$(lines); click $OVERLAY_X $OVERLAY_Y; sleep 0.8; click $OVERLAY_X $ERROR_Y
wait_log 'preview overlay: traced eye \([0-9]+x[0-9]+, [0-9]+ covered\) in [0-9]+ ms: p99 [0-9.]+ px' 60 "$n" || fail "the error overlay did not trace the view"
grep -q 'preview overlay: error px' "$work/editor.log" || fail "the overlay list did not pick the error in pixels"
tail -n +$((n + 1)) "$work/editor.log" | grep -q 'branches: pom 100%' || fail "a single stage is not one branch on every pixel"
step "overlay: error px (pom against the exact intersection, every covered pixel)" 1.5
shot error; differs plain error
click $OVERLAY_X $OVERLAY_Y; sleep 0.8; click $OVERLAY_X $BRANCH_Y; step "overlay: branch" 1.5
grep -q 'preview overlay: branch' "$work/editor.log" || fail "the overlay list did not pick the branches"
shot branch_one; differs error branch_one

click $VIEW 10; sleep 1; click $VIEW $FIT_ITEM_Y; sleep 1.5
xdotool mousemove 1100 50; sleep 0.2; xdotool mousedown 1
for i in $(seq 1 10); do xdotool mousemove $((1100 - i * 80)) 52; sleep 0.1; done
xdotool mouseup 1; step "View > Fit to my scene..., the panel dragged aside" 1
click $SCENE_RADIO; sleep 0.6; click $FETCHES; sleep 0.6
n=$(lines); click $MEASURE
wait_log 'fit: started for the scene on node 3 \(3 camera\(s\), 240 pixels wide, budget 0.5 px, cost by fetches\)' 10 "$n" ||
  fail "Measure did not start a fit for the scene's three cameras"
wait_log 'fit: scene fit done in' 240 "$n" || fail "the scene fit did not finish"
grep -Eq 'fit: scene fit done in [0-9.]+ s: .*check passed' "$work/editor.log" || fail "the scene fit's check did not pass"
step "Measure: the scene fit, its check passed at every camera"
n=$(lines); click $APPLY
wait_log 'fit: applied to node 3 \(dispatch\)' 10 "$n" || fail "Apply did not put the dispatch in the material"
wait_log 'preview overlay: traced eye .*branches: [a-z_]+.*, [a-z_]+' 60 "$n" || fail "the overlay did not show the dispatch's branches"
step "Apply: the dispatch, its branches in the overlay" 1.5
shot branch_fit; differs branch_one branch_fit
n=$(lines); xdotool mousemove 1200 600; sleep 0.2; key ctrl+z
wait_log 'preview overlay: traced eye .*branches: pom 100%' 60 "$n" || fail "Ctrl+Z did not bring the single stage back to the overlay"
step "Ctrl+Z: the material as it was" 1
echo "editor_scene_fit_test: passed"
