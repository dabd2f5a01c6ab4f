#!/usr/bin/env bash
# relief-editor on a glTF scene, driven with real X input (xdotool under its own Xvfb), on files another writer made
# (tests/scenes/make_scenes.py): --scene opens it on its first camera; the camera list picks another; a drag on the
# preview takes the orbit camera from there; the file changed on disk is reloaded, and a broken one keeps the last
# scene with the reason in the log; File > Open scene... opens another (one without cameras: the orbit camera,
# framed); File > Quit. Each step's screenshot (the preview's button) must differ from the one before.
# Usage: editor_scene_test.sh RELIEF_EDITOR SOURCE_DIR
set -uo pipefail
editor="$(realpath "$1")"; src="$(realpath "$2")"
source "$(dirname "$0")/xvfb.sh"
editor_test_work
command -v xdotool >/dev/null || fail "xdotool is not installed (apt-get install xdotool)"
start_xvfb 191 240 || exit 1
export RELIEF_RECOVERY_DIR="$work/recovery" XDG_STATE_HOME="$work/state" RELIEF_CACHE_DIR="$work/cache"
python3 "$src/tests/scenes/make_scenes.py" "$work/sc" --triangles 2000 >/dev/null || fail "make_scenes.py"
cd "$work"
"$editor" "$src/assets/materials/steps_pom.json" --scene "$work/sc/room.gltf" --autosave-ms 100000 >"$work/editor.log" 2>&1 &
editor_pid=$!
timeout 60 xdotool search --sync --onlyvisible --name '^Relief' >/dev/null 2>&1 || fail "no editor window"
sleep 3
# Geometry at 1600x900: the camera list beside the mesh list; its items (orbit, eye, overview, grazing) 19 px apart.
CAMERAS_X=1077; CAMERAS_Y=60; OVERVIEW_Y=118

grep -q 'scene room.gltf: 6 draws, 1276 triangles, 3 cameras' "$work/editor.log" || fail "--scene did not load the room"
shot eye; step "--scene: the first camera"
click $CAMERAS_X $CAMERAS_Y; sleep 0.8; click $CAMERAS_X $OVERVIEW_Y; step "the camera list: overview" 1.5
grep -q 'preview camera: overview' "$work/editor.log" || fail "the camera list did not pick the overview camera"
shot overview; differs eye overview
click 1200 330; step "a plain click on the preview" 1
grep -q 'preview camera: orbit' "$work/editor.log" && fail "a plain click left the scene's camera"
echo "  ok: a plain click keeps the scene's camera"
xdotool mousemove 1200 330; sleep 0.3; xdotool mousedown 1
for i in $(seq 1 10); do xdotool mousemove $((1200 + i * 12)) $((330 + i * 3)); sleep 0.12; done
xdotool mouseup 1; step "a drag on the preview: the orbit camera, from the overview" 1.5
grep -q 'preview camera: orbit, from overview' "$work/editor.log" || fail "a drag did not take the orbit camera"
shot orbit; differs overview orbit

python3 - "$work/sc/room.gltf" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
for n in d["nodes"]:
    if n["name"] == "ball":
        n["translation"], n["scale"] = [-2.0, 1.0, 0.5], [1.5, 1.5, 1.5]
json.dump(d, open(sys.argv[1] + ".new", "w"))
PY
mv "$work/sc/room.gltf.new" "$work/sc/room.gltf"; step "the scene file changed on disk" 2
grep -q 'scene file changed: reloading' "$work/editor.log" || fail "the changed scene was not reloaded"
shot reloaded; differs orbit reloaded
echo '{ broken' >"$work/sc/room.gltf"; step "the scene file broken on disk" 2
grep -q 'scene not loaded: .*room.gltf: not a readable glTF 2.0 file.*keeps the last one' "$work/editor.log" ||
  fail "a broken scene file was not reported"
shot broken

click 22 10; sleep 1; click 34 177; type_path "$work/sc/blobs.glb"; step "File > Open scene... blobs.glb" 2
grep -q 'scene blobs.glb: 2 draws, 4608 triangles, 0 cameras' "$work/editor.log" || fail "File > Open scene did not load blobs.glb"
shot blobs; differs reloaded blobs
click 22 10; sleep 1; click 34 200; sleep 2
if kill -0 "$editor_pid" 2>/dev/null; then fail "File > Quit did not quit"; fi
wait "$editor_pid"; rc=$?; editor_pid=""
[ "$rc" -eq 0 ] || fail "File > Quit ended with $rc"
echo "editor_scene_test: passed"
