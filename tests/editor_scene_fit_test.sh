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
# Whether the log holds $1 (an extended regular expression) past line $2; wait_log waits up to $2 seconds for $1 past
# line $3 (default 0).
logged_since() { tail -n +$(( $2 + 1 )) "$work/editor.log" | grep -Eq "$1"; }
wait_log() {
  for _ in $(seq $(( $2 * 5 ))); do logged_since "$1" "${3:-0}" && return 0; sleep 0.2; done
  return 1
}
lines() { wc -l <"$work/editor.log"; }
# act_until PATTERN SECONDS TRIES MESSAGE CMD...: runs CMD (a click) until the log holds PATTERN past the line where it
# began, waiting SECONDS after each try, and fails with MESSAGE after TRIES. A click lost on a loaded machine is made
# again, never one whose line came late: a menu item, a checkbox and Apply act again on a second click.
act_until() {
  local pattern=$1 secs=$2 tries=$3 why=$4 from
  shift 4
  from=$(lines)
  for _ in $(seq "$tries"); do
    logged_since "$pattern" "$from" && return 0
    "$@"
    wait_log "$pattern" "$secs" "$from" && return 0
  done
  fail "$why"
}
# Geometry at 1600x900: the overlay list right of the camera list, its items (off, branch, error px) 19 px apart;
# the Fit panel, dragged by its title bar to the left, over the graph.
OVERLAY_X=1205; OVERLAY_Y=60; BRANCH_Y=99; ERROR_Y=118
VIEW=107; FIT_ITEM_Y=74

grep -q 'scene room.gltf: 6 draws, 1276 triangles, 3 cameras' "$work/editor.log" || fail "--scene did not load the room"
shot plain; step "--scene: the first camera"
n=$(lines); click $OVERLAY_X $OVERLAY_Y; sleep 0.8; click $OVERLAY_X $ERROR_Y
wait_log 'preview overlay: traced eye \([0-9]+x[0-9]+, [0-9]+ covered\) in [0-9]+ ms: p99 [0-9.]+ px' 60 "$n" || fail "the error overlay did not trace the view"
grep -q 'preview overlay: error px' "$work/editor.log" || fail "the overlay list did not pick the error in pixels"
logged_since 'branches: pom 100%' "$n" || fail "a single stage is not one branch on every pixel"
step "overlay: error px (pom against the exact intersection, every covered pixel)" 1.5
shot error; differs plain error
click $OVERLAY_X $OVERLAY_Y; sleep 0.8; click $OVERLAY_X $BRANCH_Y; step "overlay: branch" 1.5
grep -q 'preview overlay: branch' "$work/editor.log" || fail "the overlay list did not pick the branches"
shot branch_one; differs error branch_one

# Each click on the panel is checked by the line the panel logs for it (opened, where it ended after the drag, its
# mode, its cost) and made again where that line did not come (act_until). The panel's controls are found from where
# it ended.
open_fit_panel() {  # View > Fit to my scene...; a retry first closes the menu a lost click left open
  [ -n "${fit_menu_tried:-}" ] && key Escape
  fit_menu_tried=1
  click $VIEW 10; sleep 1; click $VIEW $FIT_ITEM_Y
}
n=$(lines)
act_until 'fit panel: opened' 5 3 "View > Fit to my scene... did not open the Fit panel" open_fit_panel
panel_at() {  # the panel's last logged position past line $1, as "X Y"
  tail -n +$(( $1 + 1 )) "$work/editor.log" | sed -nE 's/^.*fit panel: at \(([0-9-]+), ([0-9-]+)\)$/\1 \2/p' | tail -1
}
wait_log 'fit panel: at ' 5 "$n" || fail "the Fit panel did not log where it opened"
read -r px py <<<"$(panel_at "$n")"
[ -n "${py:-}" ] || fail "the Fit panel's position line did not parse"
for try in 1 2 3 4; do
  [ "$px" -le 400 ] && break
  [ "$try" = 4 ] && fail "the Fit panel was not dragged aside in three drags (it stays at $px, $py)"
  n=$(lines)
  xdotool mousemove $((px + 140)) $((py + 10)); sleep 0.2; xdotool mousedown 1
  for i in $(seq 1 10); do xdotool mousemove $((px + 140 - i * 80)) $((py + 12)); sleep 0.1; done
  xdotool mouseup 1
  wait_log 'fit panel: at ' 5 "$n" && read -r px py <<<"$(panel_at "$n")"
done
step "View > Fit to my scene..., the panel dragged aside to ($px, $py)" 0.5
# Offsets in the panel (its title bar's left end at px, py): the scene radio, the cost checkbox, Measure and Apply.
SCENE_RADIO="$((px + 249)) $((py + 39))"; FETCHES="$((px + 234)) $((py + 163))"
MEASURE="$((px + 38)) $((py + 188))"; APPLY="$((px + 29)) $((py + 390))"
act_until "fit panel: for the scene's pixels" 5 3 "the radio did not put the Fit panel in the scene's mode" click $SCENE_RADIO
act_until 'fit panel: cost by fetches' 5 3 "the checkbox did not make the scene fit cost by fetches" click $FETCHES
sleep 0.3
n=$(lines)
act_until 'fit: started for the scene on node 3 \(3 camera\(s\), 240 pixels wide, budget 0.5 px, cost by fetches\)' 10 3 \
  "Measure did not start a fit for the scene's three cameras" click $MEASURE
wait_log 'fit: scene fit done in' 240 "$n" || fail "the scene fit did not finish"
grep -Eq 'fit: scene fit done in [0-9.]+ s: .*check passed' "$work/editor.log" || fail "the scene fit's check did not pass"
step "Measure: the scene fit, its check passed at every camera"
n=$(lines)
act_until 'fit: applied to node 3 \(dispatch\)' 15 2 "Apply did not put the dispatch in the material" click $APPLY
wait_log 'preview overlay: traced eye .*branches: [a-z_]+.*, [a-z_]+' 60 "$n" || fail "the overlay did not show the dispatch's branches"
step "Apply: the dispatch, its branches in the overlay" 1.5
shot branch_fit; differs branch_one branch_fit
n=$(lines); xdotool mousemove 1200 600; sleep 0.2; key ctrl+z
wait_log 'preview overlay: traced eye .*branches: pom 100%' 60 "$n" || fail "Ctrl+Z did not bring the single stage back to the overlay"
step "Ctrl+Z: the material as it was" 1
echo "editor_scene_fit_test: passed"
