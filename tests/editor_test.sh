#!/usr/bin/env bash
# relief-editor as a user runs it, under its own Xvfb with Mesa: it opens the default material and shows the
# graph, preview, inspector and code; hot reload of a shaders/ file (in-place, rename-and-replace,
# delete-then-create, half-written, bursts) and of the material on disk; a broken edit keeps the last good
# shader and shows the error on its node; compare mode measures against the exact ground truth; killing
# the editor mid-edit offers the autosaved graph on the next start; bad input gives a message and an exit code.
# Usage: editor_test.sh RELIEF_EDITOR SOURCE_DIR [RELIEF]   (RELIEF: the command line, for the probe's check)
set -euo pipefail
editor="$1"
src="$2"
relief="${3:-$(dirname "$editor")/../runtime/relief}"
work="$(mktemp -d)"
xvfb_pid=""
editor_pid=""
cleanup() {
  [ -n "$editor_pid" ] && kill -9 "$editor_pid" 2>/dev/null || true
  [ -n "$xvfb_pid" ] && kill "$xvfb_pid" 2>/dev/null || true
  if [ -n "${RELIEF_KEEP_EDITOR_TEST:-}" ]; then echo "kept $work"; else rm -rf "$work"; fi
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# A display of our own.
source "$(dirname "$0")/xvfb.sh"
start_xvfb 90 140 || exit 1
export RELIEF_RECOVERY_DIR="$work/recovery"
export XDG_STATE_HOME="$work/state"
export RELIEF_CACHE_DIR="$work/cache"

# A private copy of shaders/ and the default material with its textures: the test edits them.
cp -r "$src/shaders" "$work/shaders"
mkdir -p "$work/assets/materials"
cp -r "$src/assets/textures" "$work/assets/textures"
cp "$src/assets/materials/default.json" "$work/assets/materials/default.json"
mat="$work/assets/materials/default.json"
original_mat="$(cat "$mat")"
run() { "$editor" --shaders "$work/shaders" --assets "$work/assets" "$@"; }

echo "== opens the default material and shows every panel"
cat >"$work/open.txt" <<EOF
select 6
wait 5
expect_clean
screenshot $work/open.png
palette cone
wait 2
set 6 depth 0.08
request quit
wait 2
expect_asking
undo
wait 2
quit
EOF
run --script "$work/open.txt" >"$work/open.log" 2>&1 || { cat "$work/open.log"; fail "the editor did not start"; }
[ -s "$work/open.png" ] || fail "no screenshot"
grep -q "build ok" "$work/open.log" || fail "no shader was built"

echo "== hot reload: shader edits in four save styles, a broken edit, the material on disk"
cat >"$work/reload.txt" <<'EOF'
wait 3
capture a
edit inplace $SHADERS/stages/shade.glsl :: return vec4(c, 1.0); => return vec4(c.bgr, 1.0);
wait_reload
capture b
expect_differ a b
expect_clean
edit rename $SHADERS/stages/shade.glsl :: return vec4(c.bgr, 1.0); => return vec4(c.bgr, 1.0) +;
wait_reload
capture c
expect_same b c
expect_error 9
expect_status_line node 9
edit recreate $SHADERS/stages/shade.glsl :: return vec4(c.bgr, 1.0) +; => return vec4(c, 1.0);
wait_reload
capture d
expect_same a d
expect_clean
edit halfwrite $SHADERS/stages/shade.glsl :: return vec4(c, 1.0); => return vec4(c.rrr, 1.0);
wait_reload
capture e
expect_differ a e
edit inplace $SHADERS/stages/shade.glsl :: return vec4(c.rrr, 1.0); => return vec4(c, 1.0);
wait_reload
burst 300 $SHADERS/stages/shade.glsl :: return vec4(c, 1.0); => return vec4(c.gbr, 1.0);
wait_ms 600
capture f
expect_same a f
expect_clean
burst 200 $SHADERS/stages/shade.glsl :: return vec4(c, 1.0); => return vec4(c, 1.0) +;
wait_ms 600
capture f2
expect_same a f2
expect_clean
edit rename $MATERIAL :: "depth": 0.06 => "depth": 0.1
wait_reload
expect_param 6 depth 0.1
expect_dirty no
capture g
expect_differ a g
edit inplace $MATERIAL :: "depth": 0.1 => "depth": 0.1,,
wait_reload
expect_param 6 depth 0.1
capture h
expect_same g h
edit inplace $MATERIAL :: "depth": 0.1,, => "depth": 0.06
wait_reload
wait 2
capture i
expect_same a i
set 9 specular 0.3
note_reloads
save
wait_ms 300
wait 2
expect_no_reload
expect_dirty no
undo
save
wait_ms 300
expect_no_reload
quit
EOF
run "$mat" --script "$work/reload.txt" >"$work/reload.log" 2>&1 || { cat "$work/reload.log"; fail "the hot-reload script failed"; }
grep -q "node 9 (stages/shade.glsl" "$work/reload.log" || fail "the broken edit's error did not name node 9 and the file"
grep -q "the material file on disk cannot be read" "$work/reload.log" || fail "a broken material file on disk was not reported"
n_latency=$(grep -c "reload latency" "$work/reload.log" || true)
[ "$n_latency" -ge 7 ] || fail "expected a latency line per reload, got $n_latency"
grep "reload latency" "$work/reload.log" | sed 's/^/  /'
cmp -s "$work/shaders/stages/shade.glsl" "$src/shaders/stages/shade.glsl" || fail "the shader file did not end as it began"

echo "== compare mode: two methods, error heatmaps against the exact ground truth"
cat >"$work/compare.txt" <<'EOF'
select 6
compare relief
wait 3
wait_ms 1200
expect_compare
quit
EOF
run --script "$work/compare.txt" >"$work/compare.log" 2>&1 || { cat "$work/compare.log"; fail "compare mode failed"; }
grep "compare:" "$work/compare.log" | sed 's/^/  /'

echo "== compare mode measures what relief trace measures, at reference plane 0.5 (the one probe)"
# smooth_parallax.json's stage sits at reference plane 0.5: its rays enter the top surface away from the polygon's
# uv, and the ground truth must follow them (compare mode once measured it against the top surface's rays: pom and
# parallax both at mean 9.14 texels, where relief trace gives 0.0005 and 0.25).
cp "$src/assets/materials/smooth_parallax.json" "$work/assets/materials/smooth_parallax.json"
printf '%s\n' "select 3" "compare pom" "wait 3" "wait_ms 1200" "expect_compare" "quit" >"$work/compare_ref.txt"
run "$work/assets/materials/smooth_parallax.json" --script "$work/compare_ref.txt" >"$work/compare_ref.log" 2>&1 ||
  { cat "$work/compare_ref.log"; fail "compare mode on smooth_parallax.json failed"; }
for method in parallax pom; do
  line=$(grep "compare: $method vs exact" "$work/compare_ref.log" | tail -1)
  [ -n "$line" ] || { cat "$work/compare_ref.log"; fail "compare mode did not measure $method"; }
  rays=$(echo "$line" | sed -n 's/.*(\([0-9]*\)x[0-9]* rays.*/\1/p')
  view=$(echo "$line" | sed -n 's/.* view \([-0-9.e]*\) deg.*/\1/p')
  az=$(echo "$line" | sed -n 's/.* azimuth \([-0-9.e]*\) deg.*/\1/p')
  ed_mean=$(echo "$line" | sed -n 's/.*): mean \([0-9.e+-]*\) .*/\1/p')
  "$relief" --shaders "$work/shaders" trace --material "$work/assets/materials/smooth_parallax.json" --method "$method" \
    --view-angle "$view" --azimuth "$az" --size "$rays" >"$work/trace_$method.log" 2>&1 ||
    { cat "$work/trace_$method.log"; fail "relief trace --method $method failed"; }
  tr_mean=$(sed -n 's/.*hit error in texels: mean \([0-9.e+-]*\),.*/\1/p' "$work/trace_$method.log")
  echo "  $method at view $view deg, azimuth $az deg, ${rays}x$rays rays: compare mode mean $ed_mean, relief trace mean $tr_mean texels"
  python3 -c '
import sys
m, a, b = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
assert abs(a - b) <= 1e-3 + 1e-2 * b, f"{m}: compare mode mean {a} vs relief trace mean {b}"
# The error itself: POM at its default steps lands within a tenth of a texel of the exact hit on this smooth map.
assert m != "pom" or a < 0.1, f"pom: mean error {a} texels: measured against the wrong rays?"
' "$method" "${ed_mean:-nan}" "${tr_mean:-nan}" || fail "compare mode and relief trace disagree on $method"
done

echo "== the Fit panel: measure, apply (one undo step), undo"
cat >"$work/fit.txt" <<'EOF'
fit 0 60 0.5 quick fetches pom,pyramidal
wait_fit
full_check
wait_fit
wait 2
apply_fit
wait 3
expect_clean
expect_dirty yes
undo
wait 3
expect_dirty no
quit
EOF
run --script "$work/fit.txt" >"$work/fit.log" 2>&1 || { cat "$work/fit.log"; fail "the Fit panel failed"; }
grep -q "fit: applied to node" "$work/fit.log" || fail "the fit was not applied"
# The first pass (quick) prints its estimate, checks quickly, and the full check follows as its own step (issue 26, item 17).
grep -q "fit: estimated [0-9]* s in all" "$work/fit.log" || fail "the fit printed no estimate"
grep -q "checked quickly" "$work/fit.log" || fail "the first pass was not a quick one"
grep -q "fit: full check started" "$work/fit.log" || fail "the full check did not start"
grep -q "fully checked" "$work/fit.log" || fail "the full check did not finish"
grep "fit: done\|fit: applied" "$work/fit.log" | sed 's/^/  /'

echo "== relief new's layout: no link runs under a node it does not join (issue 26, item 19)"
for extra in "" "--normal $src/assets/textures/stones_normal.png --albedo $src/assets/textures/stones_albedo.png"; do
  rm -rf "$work/new"
  # shellcheck disable=SC2086
  "$relief" new --height "$src/assets/textures/stones_height.png" $extra --copy-textures -o "$work/new/material.json" >/dev/null ||
    fail "relief new failed"
  nid=$(python3 -c 'import json,sys; print(next(n["id"] for n in json.load(open(sys.argv[1]))["nodes"] if n["type"].startswith("normal")))' "$work/new/material.json")
  printf 'wait 4\nexpect_links_clear\nselect %s\nwait 3\nquit\n' "$nid" >"$work/links.txt"
  run "$work/new/material.json" --script "$work/links.txt" >"$work/links.log" 2>&1 || { cat "$work/links.log"; fail "a link runs under a node in relief new's layout ($extra)"; }
  # The normal stage (normal_from_height or normal_map): its type box shows every normal type whole.
  grep -q "node $nid's type box .* (whole)" "$work/links.log" || fail "the type box cuts types short: $(grep 'type box' "$work/links.log")"
done
echo "  ok: links clear of the nodes, with and without normal and colour maps; the type box shows normal_from_height whole"

echo "== a user stage dropped into a watched stage folder: palette, render, trace and compare against the exact"
mkdir -p "$work/user-stages"
cat >"$work/userstage.txt" <<EOF
select 6
wait 5
expect_clean
capture before
copy $src/examples/stages/interval.glsl $work/user-stages/interval.glsl
wait_stage interval
expect_palette interval
palette interval
wait 2
set_type 6 interval
wait 5
expect_clean
capture after
expect_differ before after
compare pom
wait 3
wait_ms 1200
expect_compare
screenshot $work/userstage.png
remove $work/user-stages/interval.glsl
wait_stage interval absent
wait 3
quit
EOF
run "$mat" --stages "$work/user-stages" --script "$work/userstage.txt" >"$work/userstage.log" 2>&1 || { cat "$work/userstage.log"; fail "the user stage did not work in the editor"; }
grep -E "stage folders changed|palette has|compare:" "$work/userstage.log" | sed 's/^/  /'

echo "== a stages/ folder made beside the material after the editor started joins the watched folders"
# EDITOR.md: a stages/ folder beside the material is searched; one made later is too (issue 26, item 6).
mkdir -p "$work/late/materials"
cp -r "$work/assets/textures" "$work/late/textures"
cp "$mat" "$work/late/materials/m.json"
cat >"$work/late.txt" <<EOF
wait 5
expect_clean
mkdir $work/late/materials/stages
copy $src/examples/stages/interval.glsl $work/late/materials/stages/interval.glsl
wait_stage interval
expect_palette interval
quit
EOF
run "$work/late/materials/m.json" --script "$work/late.txt" >"$work/late.log" 2>&1 || { cat "$work/late.log"; fail "a stages/ folder made after the start was not watched"; }

echo "== a deleted texture: the last good shader keeps drawing with it (issue 26, item 12)"
mkdir -p "$work/del/materials"
cp -r "$work/assets/textures" "$work/del/textures"
cp "$mat" "$work/del/materials/m.json"
cat >"$work/del.txt" <<EOF
wait 5
expect_clean
capture before
remove $work/del/textures/stones_albedo.png
wait_reload
wait 5
expect_error 3
capture after
expect_same before after
quit
EOF
run "$work/del/materials/m.json" --script "$work/del.txt" >"$work/del.log" 2>&1 || { cat "$work/del.log"; fail "a deleted texture changed what the last good shader draws"; }

echo "== killed mid-edit: the next start offers the autosaved graph"
cat >"$work/edit.txt" <<'EOF'
set 6 depth 0.09
set 9 specular 0.4
wait_autosave
log autosaved-now
hang
EOF
run "$mat" --autosave-ms 100 --script "$work/edit.txt" >"$work/crash.log" 2>&1 &
editor_pid=$!
for _ in $(seq 600); do grep -q "autosaved-now" "$work/crash.log" && break; sleep 0.05; done
grep -q "autosaved-now" "$work/crash.log" || { cat "$work/crash.log"; fail "no autosave happened"; }
kill -9 "$editor_pid"
wait "$editor_pid" 2>/dev/null || true
editor_pid=""
[ "$(cat "$mat")" = "$original_mat" ] || fail "the material file changed although the user never saved"
cat >"$work/ask.txt" <<EOF
wait 3
expect_prompt
screenshot $work/prompt.png
quit
EOF
run "$mat" --script "$work/ask.txt" >"$work/ask.log" 2>&1 || { cat "$work/ask.log"; fail "no restore prompt"; }
grep -q "recovery: asking" "$work/ask.log" || fail "the restore prompt was not shown"
cat >"$work/restore.txt" <<'EOF'
wait 2
expect_param 6 depth 0.09
expect_param 9 specular 0.4
expect_dirty yes
undo
expect_param 6 depth 0.06
redo
save
expect_dirty no
quit
EOF
run "$mat" --restore yes --script "$work/restore.txt" >"$work/restore.log" 2>&1 || { cat "$work/restore.log"; fail "restoring failed"; }
grep -q '"depth": 0.09' "$mat" || fail "the restored graph was not saved"
ls "$RELIEF_RECOVERY_DIR"/*.json >/dev/null 2>&1 && fail "the recovery file outlived a clean save"

echo "== a bake's status names each bake once and ends with the build"
# A dispatch of two sphere branches with different slices bakes two volumes of one node (issue 26, item 8): the
# status says which, once each, and the build's end replaces "baking ..." (CPU bakes, as on llvmpipe).
cp "$src/assets/materials/stones_sphere.json" "$work/assets/materials/two.json"
python3 - "$work/assets/materials/two.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
for n in m["nodes"]:
    if n["type"] == "sphere":
        n["type"] = "dispatch"
        n["params"] = {"depth": 0.06}
        n["branches"] = [{"max_angle": 40, "method": "sphere", "params": {"slices": 16}}, {"method": "sphere", "params": {"slices": 24}}]
json.dump(m, open(sys.argv[1], "w"), indent=2)
PY
cat >"$work/bake.txt" <<'EOF'
wait 5
expect_clean
expect_status !baking
expect_status baked distance3d 16 slices (node 3), distance3d 24 slices (node 3)
quit
EOF
rm -rf "$RELIEF_CACHE_DIR"
RELIEF_BAKE=cpu run "$work/assets/materials/two.json" --script "$work/bake.txt" >"$work/bake.log" 2>&1 || { cat "$work/bake.log"; fail "the bake's status is wrong"; }
grep -q "baking distance3d 16 slices (node 3), distance3d 24 slices (node 3)\.\.\." "$work/bake.log" || { cat "$work/bake.log"; fail "the bake was not announced, each volume once"; }

echo "== bad input: a message naming the file, and an exit code"
printf '{ "format": 2, "nodes": [ {"id": 1, ' >"$work/bad.json"
set +e
out=$(run "$work/bad.json" --frames 2 2>&1); rc=$?
set -e
[ "$rc" -eq 1 ] || fail "a malformed material gave exit code $rc"
echo "$out" | grep -q "bad.json" || fail "the message does not name the file: $out"
set +e
"$editor" --frames x >/dev/null 2>&1; rc1=$?
"$editor" --bogus >/dev/null 2>&1; rc2=$?
DISPLAY= "$editor" --frames 1 >/dev/null 2>&1; rc3=$?
set -e
[ "$rc1" -eq 2 ] && [ "$rc2" -eq 2 ] || fail "bad arguments gave $rc1 and $rc2, expected 2"
[ "$rc3" -eq 4 ] || fail "no display gave $rc3, expected 4"
echo "editor test passed"
