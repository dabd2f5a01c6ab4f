#!/usr/bin/env bash
# glTF scenes as a user meets them, on files another writer made (tests/scenes/make_scenes.py, plain Python):
# Khronos's validator accepts the good ones; `relief scene` reads them and names the file and the mesh, primitive or
# node for each bad one (exit 3); Relief's generated tangents match the reference MikkTSpace (npm mikktspace) with the
# same handedness at every corner and within 0.5 degrees on the smooth meshes; `relief render --scene` draws every
# camera; `relief scene-stats` gives every camera's view-angle and footprint histograms. Usage: scene_test.sh RELIEF NODE_MODULES SOURCE_DIR
set -u
relief="$1"; modules="$2"; src="$3"
for m in mikktspace gltf-validator; do
  [ -f "$modules/$m/package.json" ] || { echo "FAIL: $modules has no $m (./quickstart.sh installs it with npm)"; exit 1; }
done
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
export RELIEF_CACHE_DIR="$work/cache"
fails=0; passes=0
pass() { passes=$((passes + 1)); echo "ok   $1"; }
fail() { fails=$((fails + 1)); echo "FAIL $1"; }
python3 "$src/tests/scenes/make_scenes.py" "$work" --triangles 20000 || { echo "FAIL: make_scenes.py"; exit 1; }
good=(room.gltf room_embedded.gltf room.glb tangents.gltf blobs.glb big.glb)

if node "$src/tests/scenes/validate.cjs" "$modules" "${good[@]/#/$work/}" >"$work/validator.txt"; then pass "gltf-validator"; else fail "gltf-validator"; fi
cat "$work/validator.txt"

for f in "${good[@]}"; do
  if "$relief" scene "$work/$f" >"$work/out.txt" 2>&1; then pass "scene-$f"; else fail "scene-$f"; cat "$work/out.txt"; fi
done
"$relief" scene "$work/room.gltf" --json >"$work/room.json" 2>&1
python3 -c "
import json, sys
j = json.load(open('$work/room.json'))
assert [c['name'] for c in j['cameras']] == ['eye', 'overview', 'grazing'], j['cameras']
assert len(j['draws']) == 6 and j['triangles'] == 1276, j
" && pass "scene-json" || fail "scene-json"

# Bad scenes: exit 3, one line naming the file and what is wrong.
check_bad() {
  local file="$1" says="$2" out rc
  out="$("$relief" scene "$work/$file" 2>&1)"; rc=$?
  if [ "$rc" -eq 3 ] && [[ "$out" == *"$file"* ]] && [[ "$out" == *"$says"* ]] && [ "$(echo "$out" | wc -l)" -eq 1 ]; then
    pass "bad-$file"
  else
    fail "bad-$file (exit $rc): $out"
  fi
}
check_bad bad_missing_buffer.gltf "nowhere.bin"
check_bad bad_lines.gltf 'mesh "floor" (0), primitive 0: is made of lines'
check_bad bad_no_uv.gltf 'has no TEXCOORD_0'
check_bad bad_huge_count.gltf 'over the limit'
check_bad bad_nan_position.gltf 'POSITION 2 is not finite'
check_bad bad_index_range.gltf 'index 5 is 4000'
check_bad bad_cycle.gltf 'cycle'
check_bad bad_not_gltf.gltf 'not a readable glTF 2.0 file'
check_bad bad_short_buffer.gltf 'not a readable glTF 2.0 file'

# Tangents against the reference MikkTSpace, corner by corner.
for f in room.gltf blobs.glb; do
  "$relief" scene "$work/$f" --corners "$work/corners.json" >/dev/null 2>&1
  if node "$src/tests/scenes/mikktspace_check.cjs" "$modules/mikktspace" "$work/corners.json" \
       --smooth floor,wall,sphere,blob,blob_mirrored >"$work/mikk.txt"; then
    pass "mikktspace-$f"
  else
    fail "mikktspace-$f"
  fi
  cat "$work/mikk.txt"
done
# The check can fail: a corner's handedness turned over in the file is reported.
python3 -c "
import json
m = json.load(open('$work/corners.json'))
m[0]['tangent'][3] = -m[0]['tangent'][3]
json.dump(m, open('$work/corners_bad.json', 'w'))
"
node "$src/tests/scenes/mikktspace_check.cjs" "$modules/mikktspace" "$work/corners_bad.json" >"$work/mikk.txt" 2>&1; rc=$?
if [ "$rc" -eq 1 ] && grep -q "handedness differs at 1 .*FAIL" "$work/mikk.txt"; then
  pass "mikktspace-detects-a-flip"
else
  fail "mikktspace-detects-a-flip (exit $rc)"; cat "$work/mikk.txt"
fi

# Render through every camera (and the framing camera of a scene without one); a wrong camera name is refused.
for c in eye overview grazing; do
  if "$relief" render "$src/assets/materials/stones_sphere.json" --scene "$work/room.gltf" --camera "$c" --size 160x120 \
       -o "$work/room-$c.png" >"$work/out.txt" 2>&1 && grep -q "camera \"$c\"" "$work/out.txt"; then
    pass "render-$c"
  else
    fail "render-$c"; cat "$work/out.txt"
  fi
done
"$relief" render --scene "$work/blobs.glb" --size 160x120 -o "$work/blobs.png" >"$work/out.txt" 2>&1 &&
  grep -q 'camera "(framing)"' "$work/out.txt" && pass "render-framing" || { fail "render-framing"; cat "$work/out.txt"; }
out="$("$relief" render --scene "$work/room.gltf" --camera nope -o "$work/x.png" 2>&1)"; rc=$?
[ "$rc" -eq 2 ] && [[ "$out" == *'"eye", "overview", "grazing"'* ]] && pass "render-unknown-camera" || fail "render-unknown-camera: $out"
out="$("$relief" render --scene "$work/room.gltf" --view-angle 30 -o "$work/x.png" 2>&1)"; rc=$?
[ "$rc" -eq 2 ] && [[ "$out" == *"--camera"* ]] && pass "render-orbit-option-refused" || fail "render-orbit-option-refused: $out"
out="$("$relief" render --scene "$work/bad_no_uv.gltf" -o "$work/x.png" 2>&1)"; rc=$?
[ "$rc" -eq 3 ] && [[ "$out" == *"bad_no_uv.gltf"* ]] && [ ! -e "$work/x.png" ] && pass "render-bad-scene" || fail "render-bad-scene: $out"

# The scene's pixels: every camera's histograms, as JSON and a plot; a camera that is not there is refused.
if "$relief" scene-stats "$src/assets/materials/stones_sphere.json" --scene "$work/room.gltf" --camera all --size 160x120 \
     -o "$work/stats" >"$work/out.txt" 2>&1 && [ -s "$work/stats/scene_stats.png" ] && python3 -c "
import json
j = json.load(open('$work/stats/scene_stats.json'))
cams = j['cameras']
assert [c['camera'] for c in cams] == ['eye', 'overview', 'grazing'], cams
for c in cams:
    assert 0.5 < c['coverage'] <= 1.0, c['coverage']
    assert sum(c['angle_histogram']['counts']) == c['covered'] == sum(c['footprint_histogram']['counts'])
    assert abs(sum(c['angle_histogram']['fractions']) - 1.0) < 1e-9
# the grazing camera sees more of its pixels at 70 degrees or more than the overview camera does
g, o = cams[2], cams[1]
assert sum(g['angle_histogram']['counts'][14:]) > sum(o['angle_histogram']['counts'][14:])
"; then pass "scene-stats"; else fail "scene-stats"; cat "$work/out.txt"; fi
out="$("$relief" scene-stats --scene "$work/room.gltf" --camera nope 2>&1)"; rc=$?
[ "$rc" -eq 2 ] && [[ "$out" == *'(or all)'* ]] && pass "scene-stats-unknown-camera" || fail "scene-stats-unknown-camera: $out"

# A texcoord node's tiling in front of the stage: twice the tiling, twice the texels per pixel (scene-stats reads the
# stage's uv), and the scene trace enters there too.
cp "$src/assets/textures/steps_height.png" "$work/"
python3 -c "
import json
m = json.load(open('$src/assets/materials/steps_pom.json'))
m['nodes'][0]['params']['file'] = 'steps_height.png'
json.dump(m, open('$work/pom.json', 'w'))
m['nodes'].append({'id': 20, 'type': 'texcoord', 'params': {'tiling': [2, 2]}})
m['links'].append({'from': [20, 'uv'], 'to': [3, 'uv']})
json.dump(m, open('$work/pom_tiled.json', 'w'))
"
"$relief" scene-stats "$work/pom.json" --scene "$work/room.gltf" --size 160x120 -o "$work/s1" >/dev/null 2>&1
"$relief" scene-stats "$work/pom_tiled.json" --scene "$work/room.gltf" --size 160x120 -o "$work/s2" >/dev/null 2>&1
python3 -c "
import json
a = json.load(open('$work/s1/scene_stats.json'))['cameras'][0]['footprint_p50']
b = json.load(open('$work/s2/scene_stats.json'))['cameras'][0]['footprint_p50']
assert abs(b / a - 2.0) < 0.02, (a, b)
" && pass "scene-stats-tiling" || fail "scene-stats-tiling"

# The error in pixels on the scene: every camera traced (the same covered pixels as scene-stats), an error image per
# camera, the exact stage's error far below 8-step POM's; the options a scene decides are refused.
"$relief" trace --material "$work/pom.json" --set min_steps=8 --set max_steps=8 --scene "$work/room.gltf" --camera all \
  --size 160x120 -o "$work/trace" >"$work/out.txt" 2>&1 &&
"$relief" trace --material "$src/assets/materials/stones_sphere.json" --scene "$work/room.gltf" --camera all --size 160x120 \
  -o "$work/trace_exact" >>"$work/out.txt" 2>&1 &&
"$relief" trace --material "$work/pom_tiled.json" --scene "$work/room.gltf" --size 160x120 -o "$work/trace_tiled" >>"$work/out.txt" 2>&1
if [ $? -eq 0 ] && python3 -c "
import json, struct
pom = json.load(open('$work/trace/scene_trace.json'))
exact = json.load(open('$work/trace_exact/scene_trace.json'))
stats = json.load(open('$work/stats/scene_stats.json'))
assert [c['camera'] for c in pom['cameras']] == ['eye', 'overview', 'grazing']
for p, e, s in zip(pom['cameras'], exact['cameras'], stats['cameras']):
    assert p['covered'] == e['covered'] == s['covered'], (p['covered'], s['covered'])
    assert 0 < p['p95_px'] <= p['p99_px'] <= p['max_px'], p
    assert e['p99_px'] < 0.01 and e['hidden_surface_px'] == 0 and e['non_finite'] == 0, e
    assert p['p99_px'] > 10 * e['p99_px'], (p['p99_px'], e['p99_px'])
    png = open('$work/trace/' + p['image'], 'rb').read(24)
    assert png[:8] == b'\\x89PNG\\r\\n\\x1a\\n' and struct.unpack('>II', png[16:24]) == (160, 120), png
tiled = json.load(open('$work/trace_tiled/scene_trace.json'))['cameras'][0]
assert tiled['covered'] == pom['cameras'][0]['covered'] and tiled['p99_px'] > 0
"; then pass "trace-scene"; else fail "trace-scene"; cat "$work/out.txt"; fi
for bad in "--view-angle 30" "--azimuth 10" "--texel-density 2" "--method exact"; do
  out="$("$relief" trace --material "$work/pom.json" --scene "$work/room.gltf" $bad 2>&1)"; rc=$?
  [ "$rc" -eq 2 ] && [[ "$out" == *"${bad%% *}"* ]] && pass "trace-scene-refuses ${bad%% *}" || fail "trace-scene-refuses $bad: $out"
done
out="$("$relief" trace --material "$work/pom.json" --scene "$work/room.gltf" --camera nope 2>&1)"; rc=$?
[ "$rc" -eq 2 ] && [[ "$out" == *'(or all)'* ]] && pass "trace-scene-unknown-camera" || fail "trace-scene-unknown-camera: $out"
out="$("$relief" trace --material "$work/pom.json" --camera eye 2>&1)"; rc=$?
[ "$rc" -eq 2 ] && [[ "$out" == *'needs --scene'* ]] && pass "trace-camera-needs-scene" || fail "trace-camera-needs-scene: $out"

# The scene fit: within the budget at every camera (its check), the fitted material written, valid, and traced again on
# the scene within the budget; without --budget-px, or with a texel budget, it is refused.
if "$relief" fit "$work/pom.json" --scene "$work/room.gltf" --camera all --size 120x90 --budget-px 0.5 \
     --methods parallax,pom,pyramidal --cost fetches -o "$work/fitted.json" >"$work/fit.txt" 2>&1 &&
   grep -q "within the budget at every camera" "$work/fit.txt" && grep -q "scene fit / single" "$work/fit.txt" &&
   "$relief" validate "$work/fitted.json" >/dev/null 2>&1 &&
   "$relief" trace --material "$work/fitted.json" --scene "$work/room.gltf" --camera all --size 120x90 -o "$work/fit_trace" \
     >>"$work/fit.txt" 2>&1 && python3 -c "
import json
t = json.load(open('$work/fit_trace/scene_trace.json'))
for c in t['cameras']:
    assert c['p99_px'] <= 0.5 and c['hidden_surface_px'] == 0 and c['no_hit_px'] == 0 and c['non_finite'] == 0, c
m = json.load(open('$work/fitted.json'))
assert any(n['type'] == 'dispatch' for n in m['nodes']), [n['type'] for n in m['nodes']]
"; then pass "fit-scene"; else fail "fit-scene"; cat "$work/fit.txt"; fi
out="$("$relief" fit "$work/pom.json" --scene "$work/room.gltf" 2>&1)"; rc=$?
[ "$rc" -eq 2 ] && [[ "$out" == *'--budget-px'* ]] && pass "fit-scene-needs-budget-px" || fail "fit-scene-needs-budget-px: $out"
out="$("$relief" fit "$work/pom.json" --scene "$work/room.gltf" --budget-px 0.5 --budget 1 2>&1)"; rc=$?
[ "$rc" -eq 2 ] && [[ "$out" == *'--budget:'* ]] && pass "fit-scene-refuses-texel-budget" || fail "fit-scene-refuses-texel-budget: $out"
out="$("$relief" fit "$work/pom.json" --budget 1 --compare 2>&1)"; rc=$?
[ "$rc" -eq 2 ] && [[ "$out" == *'needs --scene'* ]] && pass "fit-compare-needs-scene" || fail "fit-compare-needs-scene: $out"

# The raw scene for the GPU machine: written, and a file that is not a scene is refused by name.
"$relief" scene "$work/room.gltf" --write-raw "$work/room.rscene" >/dev/null 2>&1 && [ -s "$work/room.rscene" ] &&
  head -c 14 "$work/room.rscene" | grep -q "RELIEFSCENE 1" && pass "scene-write-raw" || fail "scene-write-raw"

echo "scene_test: $passes passed, $fails failed"
[ "$fails" -eq 0 ]
