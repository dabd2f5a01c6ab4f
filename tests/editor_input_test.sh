#!/usr/bin/env bash
# relief-editor driven with real X input (xdotool under its own Xvfb), as a user drives it, on a material outside
# the repository: every File, Edit and View shortcut and menu item, the preview's screenshot button, the save-as
# prompt (Ctrl+Shift+S), the overwrite question, File > New from a height map. After each step the editor must
# still be running and the file the step makes must exist. Usage: editor_input_test.sh RELIEF_EDITOR RELIEF SOURCE_DIR
set -uo pipefail
editor="$1"; relief="$2"; src="$3"
source "$(dirname "$0")/xvfb.sh"
editor_test_work
command -v xdotool >/dev/null || fail "xdotool is not installed (apt-get install xdotool)"
start_xvfb 141 190 || exit 1
export RELIEF_RECOVERY_DIR="$work/recovery" XDG_STATE_HOME="$work/state" RELIEF_CACHE_DIR="$work/cache"

# A library outside the repository: materials/ beside textures/.
lib="$work/lib"
mkdir -p "$lib/materials" "$lib/textures"
cp "$src"/assets/textures/stones_*.png "$lib/textures/"
cp "$src/assets/materials/default.json" "$lib/materials/m.json"
cd "$work"
RELIEF_EDITOR_TRACE_IDLE=1 "$editor" "$lib/materials/m.json" --autosave-ms 300 >"$work/editor.log" 2>&1 &
editor_pid=$!
xdotool search --sync --onlyvisible --name '^Relief' >/dev/null 2>&1 || fail "no editor window"
sleep 2
# Keys are held across a few frames: a build can take half a second on llvmpipe, and ImGui sees a key only if
# it is down when a frame starts.
# A dialog opens on the frame after its key: under load (CI runs two tests at once) that frame can be late, and
# keys sent before it is drawn can be lost, so type_path (tests/xvfb.sh) waits a second and the Return half a second.
menu() {  # menu X_OF_MENU Y_OF_ITEM
  click "$1" 10; sleep 0.5; click "$(( $1 + 12 ))" "$2"
}
nodes() { grep -c '"type"' "$1"; }
# Menu geometry at 1600x900 with DejaVu 15 px (docs/EDITOR.md): File at x 22, Edit 62, View 107; items 19 px apart.
FILE=22; EDIT=62; VIEW=107

echo "== pointer jumps"
# Motion and press in one frame (a tablet, a touch screen, xdotool): the jump selects and drags nothing.
pom_pos() { grep -A4 '"id": 6,' "$lib/materials/m.json" | tr -d ' \n' | sed 's/.*"pos":\[\([^]]*\)\].*/\1/'; }
before_pos=$(pom_pos)
cp "$lib/materials/m.json" "$work/m.orig"
xdotool mousemove 1200 700; sleep 0.8
xdotool mousemove 385 168 mousedown 1; sleep 0.3; xdotool mouseup 1; step "a jump onto the POM node and a click"
xdotool mousemove 1200 300; sleep 0.8
xdotool mousemove 1300 320 mousedown 1; sleep 0.3; xdotool mouseup 1; step "a jump onto the preview and a click"
key ctrl+s; step "Ctrl+S"
[ "$(pom_pos)" = "$before_pos" ] || fail "a click after a pointer jump moved the POM node ($before_pos -> $(pom_pos))"
cmp -s "$lib/materials/m.json" "$work/m.orig" || fail "a click after a pointer jump changed the material"
echo "  ok: the node stayed at $before_pos and nothing was edited"

echo "== short taps: a press and its release inside one frame still act (issue 26, item 18)"
# xdotool key holds nothing: the key is down for well under a frame. The editor queues input between frames.
before=$(nodes "$lib/materials/m.json")
click 385 168; step "select the POM node"
xdotool key ctrl+c; sleep 0.3; xdotool key ctrl+v; sleep 0.5; xdotool key ctrl+s; step "Ctrl+C, Ctrl+V and Ctrl+S as taps" 1.5
[ "$(nodes "$lib/materials/m.json")" -eq $((before + 1)) ] || fail "tapped Ctrl+C, Ctrl+V, Ctrl+S did not paste and save a node"
pasted_clear() {  # the newest POM node lies below the original's box, not on it (issue 26, item 19)
  python3 - "$1" <<'PY'
import json, sys
pom = sorted((n for n in json.load(open(sys.argv[1]))["nodes"] if n["type"] == "pom"), key=lambda n: n["id"])
orig, new = pom[0]["pos"], pom[-1]["pos"]
sys.exit(0 if len(pom) > 1 and new[1] >= orig[1] + 80 else 1)
PY
}
pasted_clear "$lib/materials/m.json" || fail "the pasted POM node landed on the original"
xdotool key ctrl+z; sleep 0.5; xdotool key ctrl+s; step "Ctrl+Z and Ctrl+S as taps" 1.5
[ "$(nodes "$lib/materials/m.json")" -eq "$before" ] || fail "tapped Ctrl+Z, Ctrl+S did not undo the paste and save"
echo "  ok: taps pasted, saved and undid"

echo "== Escape dismisses the unsaved-changes prompt (issue 26, item 19)"
click 385 168; key ctrl+c; key ctrl+v; step "an unsaved edit (a pasted node)"
key ctrl+n; step "Ctrl+N with unsaved changes asks first"
key Escape; step "Escape"
grep -q "new cancelled: the unsaved changes are kept" "$work/editor.log" || fail "Escape did not cancel the unsaved-changes prompt"
key ctrl+z; key ctrl+s; step "undo the paste and save"

echo "== shortcuts"
key ctrl+z; step "Ctrl+Z with nothing to undo"
click 385 168; step "select the POM node"
key ctrl+c; step "Ctrl+C"
key ctrl+v; step "Ctrl+V"
sleep 1; ls "$RELIEF_RECOVERY_DIR"/*.json >/dev/null 2>&1 || fail "no autosave after an edit"; echo "  ok: autosaved"
key ctrl+z; step "Ctrl+Z"
key ctrl+shift+z; step "Ctrl+Shift+Z"
key ctrl+z; key ctrl+y; step "Ctrl+Y"
key Delete; step "Delete"
key ctrl+z; key f; step "F (frame all)"
before=$(nodes "$lib/materials/m.json")
key ctrl+v; step "Ctrl+V again (an edit to save)"
key ctrl+s; step "Ctrl+S"
after=$(nodes "$lib/materials/m.json")
[ "$after" -gt "$before" ] || fail "Ctrl+S did not save the pasted node ($before -> $after types)"
key ctrl+shift+s; type_path "$lib/materials/copy.json"; step "Ctrl+Shift+S into copy.json"
[ -s "$lib/materials/copy.json" ] || fail "Save as wrote no copy.json"
"$relief" validate "$lib/materials/copy.json" >/dev/null 2>&1 || fail "the saved copy does not validate"
key ctrl+o; type_path "$lib/materials/m.json"; step "Ctrl+O m.json"
sleep 0.5; grep -q "opened $lib/materials/m.json" "$work/editor.log" || fail "Ctrl+O did not open m.json"
key ctrl+n; type_path "$lib/textures/stones_height.png"; step "Ctrl+N from a height map"
key ctrl+s; type_path "$lib/materials/new.json"; step "Ctrl+S of the new (untitled) material asks for a name"
[ -s "$lib/materials/new.json" ] || fail "the new material was not saved"
"$relief" validate "$lib/materials/new.json" >"$work/validate.log" 2>&1 || { cat "$work/validate.log"; fail "the new material does not validate"; }
grep -q '"type": "normal_from_height"' "$lib/materials/new.json" || fail "the new material has no normals from its height map"

mkdir -p "$work/maps"
cp "$src/assets/textures/smooth_height.png" "$work/maps/hills.png"
key ctrl+n; type_path "$work/maps/hills.png"; step "Ctrl+N from a height map outside the library"
mkdir -p "$work/blocked"; : >"$work/blocked/textures"  # a file where the copies' folder would go
key ctrl+shift+s; type_path "$work/blocked/hills.json"; step "Save as where the textures cannot be copied: copying offered"
key Return; step "Enter: the copy fails, naming the folder it could not make (issue 26, item 11)"
grep -q "not saved: cannot create the folder $work/blocked/textures" "$work/editor.log" ||
  fail "the failed copy did not say which folder it could not make: $(grep 'not saved' "$work/editor.log" | tail -1)"
[ -e "$work/blocked/hills.json" ] && fail "a material was saved although its textures were not copied"
key ctrl+s; type_path "$lib/materials/hills.json"; step "saving it there is refused and copying offered"
[ -e "$lib/materials/hills.json" ] && fail "a material that validate would refuse was saved"
key Return; step "Enter copies the texture beside the material and saves"
[ -s "$lib/materials/textures/hills.png" ] || fail "the texture was not copied into materials/textures"
"$relief" validate "$lib/materials/hills.json" >"$work/validate.log" 2>&1 || { cat "$work/validate.log"; fail "the saved material does not validate"; }

echo "== compare mode: the editor draws on while the new figures settle (issue 26, item 10)"
# Drawing only the one frame of a measurement left old text behind the right heatmap until the mouse moved.
menu $VIEW 36; sleep 5; step "View > Compare two methods, measured"
line=$(grep "idle after frame" "$work/editor.log" | tail -1)
python3 - "$line" <<'PY' || fail "the editor slept right after the compare measurement: $line"
import re, sys
m = re.search(r"idle after frame (\d+); the last compare measurement at frame (-?\d+)", sys.argv[1])
idle, measured = int(m.group(1)), int(m.group(2))
sys.exit(0 if measured >= 0 and idle - measured >= 3 else 1)
PY
echo "  ok: $line"
menu $VIEW 36; step "View > Compare off"

echo "== the stage palette stays inside the window, with many user stages (issue 26, item 19)"
mkdir -p "$work/many"
for i in $(seq 1 24); do sed "s/interval/interval$i/g" "$src/examples/stages/interval.glsl" >"$work/many/interval$i.glsl"; done
mv "$work/many" "$lib/materials/stages"; sleep 2
xdotool mousemove 600 470; sleep 0.3; key Tab; step "Tab over the canvas opens the palette" 1.2
line=$(grep "palette: " "$work/editor.log" | tail -1)
python3 - "$line" <<'PY' || fail "the palette does not fit the window: $line"
import re, sys
m = re.search(r"palette: (\d+)x(\d+) at (-?\d+),(-?\d+) in a (\d+)x(\d+) window \((\d+) rows\)", sys.argv[1])
w, h, x, y, W, H, rows = map(int, m.groups())
sys.exit(0 if rows > 50 and x >= 0 and y >= 0 and x + w <= W and y + h <= H else 1)
PY
echo "  ok: $line"
n_before=$(grep -c "palette: " "$work/editor.log")
key Escape; step "Escape closes the palette"
key Tab; step "Tab opens it again" 1.2
[ "$(grep -c "palette: " "$work/editor.log")" -gt "$n_before" ] || fail "Escape did not close the palette (Tab did not open it anew)"
key Escape; step "Escape closes it again"
rm -rf "$lib/materials/stages"; sleep 1.5
echo "== menus"
menu $FILE 154; type_path "$work/exported"; step "File > Export shaders"
[ -s "$work/exported/glsl450/material.frag" ] && [ -s "$work/exported/spirv/material.frag.spv" ] || fail "the export wrote no shaders (named as relief export names them: material.*)"
menu $FILE 93; step "File > Reload from disk"
click 1311 85; type_path "$lib/materials/shot.png"; step "the preview's screenshot button asks for a file"
sleep 0.5; [ -s "$lib/materials/shot.png" ] || fail "the screenshot was not written"
menu $VIEW 55; step "View > Wireframe"
menu $VIEW 36; sleep 1.5; step "View > Compare two methods"
menu $VIEW 36; step "View > Compare off"
menu $VIEW 55; step "View > Wireframe off"
menu $EDIT 134; step "Edit > Frame all"
click 380 205; menu $EDIT 77; step "Edit > Copy (the POM node of the new material)"
menu $EDIT 96; step "Edit > Paste"
menu $EDIT 36; step "Edit > Undo"
menu $EDIT 55; step "Edit > Redo"
menu $EDIT 36; step "Edit > Undo again"
menu $FILE 115; step "File > Save (the edits above)"
menu $FILE 55; type_path "$lib/materials/copy.json"; step "File > Open copy.json"
sleep 0.5; grep -q "opened $lib/materials/copy.json" "$work/editor.log" || fail "File > Open did not open copy.json"
menu $FILE 74; sleep 0.4; key Escape; step "File > Open recent"
menu $FILE 115; step "File > Save"
grep -q "saved $lib/materials/copy.json" "$work/editor.log" || fail "File > Save did not save copy.json"
cp "$lib/materials/m.json" "$work/m.before"
menu $FILE 135; type_path "$lib/materials/m.json"; step "File > Save as onto an existing file asks first"
key Escape; step "Escape keeps the existing file"
cmp -s "$lib/materials/m.json" "$work/m.before" || fail "Save as replaced an existing file without asking"
menu $FILE 36; sleep 0.5; key Escape; step "File > New (cancelled)"
menu $FILE 200  # File > Quit, below File > Open scene...
for _ in $(seq 50); do kill -0 "$editor_pid" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$editor_pid" 2>/dev/null; then fail "File > Quit did not quit"; fi
wait "$editor_pid"; rc=$?; editor_pid=""
[ "$rc" -eq 0 ] || fail "File > Quit ended with $rc"
echo "  ok: File > Quit (exit 0)"
grep -qi "terminate\|abort\|exception" "$work/editor.log" && fail "the log shows an uncaught error"
# The editor reports a caught exception as "... did not work (...)" or "... failed (...)": none may have happened.
grep -q "did not work (\| failed (" "$work/editor.log" && fail "the editor caught an error: $(grep -m1 "did not work (\| failed (" "$work/editor.log")"
echo "editor input test passed"
