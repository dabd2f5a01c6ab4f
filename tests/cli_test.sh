#!/usr/bin/env bash
# The relief command line as a user runs it: exit codes and messages, and exported shaders that the
# standalone glslangValidator accepts. Usage: cli_test.sh RELIEF GLSLANG_VALIDATOR SOURCE_DIR
set -u
relief="$1"; validator="$2"; src="$3"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
fails=0; passes=0
check() {  # check NAME EXPECTED_RC PATTERN -- command...
  local name="$1" want="$2" pattern="$3"; shift 4
  local out rc
  out="$("$@" 2>&1)"; rc=$?
  if [ "$rc" -ne "$want" ]; then
    echo "FAIL $name: exit $rc, expected $want"; echo "$out" | head -20; fails=$((fails+1)); return
  fi
  if [ -n "$pattern" ] && ! grep -qE -- "$pattern" <<<"$out"; then
    echo "FAIL $name: output lacks /$pattern/"; echo "$out" | head -20; fails=$((fails+1)); return
  fi
  passes=$((passes+1))
}

check help 0 "Exit codes" -- "$relief" --help
check render-help 0 "--view-angle" -- "$relief" render --help
check unknown-command 2 "unknown command" -- "$relief" frobnicate
check bad-size 2 "expected WxH" -- "$relief" render --size 12 -o "$work/x.png"
check bad-mesh 2 "plane, sphere" -- "$relief" render --mesh teapot -o "$work/x.png"
check render-default 0 "rendered" -- "$relief" render --size 160x120 -o "$work/default.png"
[ -s "$work/default.png" ] || { echo "FAIL render-default: no PNG"; fails=$((fails+1)); }
check render-sphere 0 "sphere" -- "$relief" render --size 96x96 --mesh sphere --view-angle 30 -o "$work/s.png"
check render-method 0 "rendered" -- "$relief" render --size 96x96 --method pom -o "$work/m.png"
check render-bad-method 2 "not a parallax stage" -- "$relief" render --method texture -o "$work/m.png"

# Every shipped material validates, exports for all three targets, and glslangValidator accepts the files.
for m in "$src"/assets/materials/*.json; do
  name="$(basename "$m" .json)"
  check "validate-$name" 0 "valid" -- "$relief" validate "$m"
  check "export-$name" 0 "wrote" -- "$relief" export "$m" -o "$work/export-$name" --target all
  for t in glsl450 gles300; do
    for f in "$work/export-$name/$t"/material.vert "$work/export-$name/$t"/material.frag; do
      check "glslangValidator-$name-$t-$(basename "$f")" 0 "" -- "$validator" "$f"
    done
  done
  for f in "$work/export-$name/spirv"/material.vert "$work/export-$name/spirv"/material.frag; do
    check "glslangValidator-$name-spirv-$(basename "$f")" 0 "" -- "$validator" -V "$f" -o "$work/check.spv"
  done
  for f in "$work/export-$name/spirv"/material.vert.spv "$work/export-$name/spirv"/material.frag.spv \
           "$work/export-$name/material.json"; do
    [ -s "$f" ] || { echo "FAIL export-$name: $f missing"; fails=$((fails+1)); }
  done
done

# Normal maps between the frames: a clean conversion, and the warning where a layout shares texels.
check convert-normals-sphere 0 "262144 of 262144 texels covered" -- "$relief" convert-normals "$src/assets/textures/stones_normal.png" --to object --mesh sphere -o "$work/os.png"
[ -s "$work/os.png" ] || { echo "FAIL convert-normals-sphere: no PNG"; fails=$((fails+1)); }
# The output format keeps the bits: a JPEG (lossy, 8 bits) is refused before any work; EXR is float, TIFF 16-bit
# (issue 26, item 13: -o x.jpg wrote a lossy JPEG and reported 16-bit).
check convert-normals-refuses-jpeg 2 "writes .png or .tif .*\.jpg would not keep the 16-bit normals" -- "$relief" convert-normals "$src/assets/textures/stones_normal.png" --to object --mesh plane -o "$work/os.jpg"
[ ! -e "$work/os.jpg" ] || { echo "FAIL convert-normals-refuses-jpeg: wrote a JPEG"; fails=$((fails+1)); }
check convert-normals-exr 0 "32-bit float" -- "$relief" convert-normals "$src/assets/textures/stones_normal.png" --to object --mesh plane -o "$work/os.exr"
check convert-normals-tiff 0 "16-bit\)" -- "$relief" convert-normals "$src/assets/textures/stones_normal.png" --to object --mesh plane -o "$work/os.tif"
check convert-normals-torus-warns 0 "serve several places of the torus" -- "$relief" convert-normals "$src/assets/textures/stones_normal.png" --to object --mesh torus -o "$work/os_t.png"
check convert-normals-back 0 "tangent space" -- "$relief" convert-normals "$work/os.png" --to tangent --mesh sphere -o "$work/ts.png" --bits 8
check convert-normals-bad-mesh 2 "expected plane, sphere" -- "$relief" convert-normals "$work/os.png" --to object --mesh teapot -o "$work/x.png"
check convert-normals-grey 2 "needs three channels" -- "$relief" convert-normals "$src/assets/textures/stones_height.png" --to object --mesh plane -o "$work/x.png"

# An export never lands among other files, or over the material it comes from.
mkdir -p "$work/busy" && touch "$work/busy/notes.txt"
check export-into-a-busy-folder 3 "holds other files and no earlier export" -- "$relief" export -o "$work/busy"
check export-over-an-earlier-export 0 "wrote" -- "$relief" export -o "$work/export-default" --target glsl450
# Re-exporting into an earlier export removes what the earlier manifest listed and the new one does not (issue 26,
# item 2: a pom export over a pyramidal one kept threejs/material.js and baked/b_n3_maxpyramid.exr); a file the
# earlier manifest did not list stays.
check export-pyramidal-first 0 "wrote" -- "$relief" export "$src/assets/materials/spikes_pyramidal.json" -o "$work/reexport" --target glsl450,threejs
[ -f "$work/reexport/threejs/material.js" ] && ls "$work/reexport/baked/"*.exr >/dev/null 2>&1 ||
  { echo "FAIL export-pyramidal-first: no three.js module or bake"; fails=$((fails+1)); }
echo "mine" > "$work/reexport/notes.txt"
check export-pom-over-it 0 "removed threejs/material.js" -- "$relief" export "$src/assets/materials/steps_pom.json" -o "$work/reexport" --target glsl450
for f in threejs baked; do
  [ ! -e "$work/reexport/$f" ] || { echo "FAIL export-pom-over-it: $f/ of the earlier export is still there"; fails=$((fails+1)); }
done
[ -f "$work/reexport/notes.txt" ] && [ -f "$work/reexport/glsl450/material.frag" ] ||
  { echo "FAIL export-pom-over-it: removed a file it did not list, or wrote nothing"; fails=$((fails+1)); }
python3 - "$work/reexport" <<'PY' || { echo "FAIL export-pom-over-it: a listed file is missing"; fails=$((fails+1)); }
import json, os, sys
d = sys.argv[1]
m = json.load(open(os.path.join(d, "material.json")))
listed = [m["schema"]] + [v for t in m["targets"].values() for k, v in t.items() if isinstance(v, str) and "/" in v]
listed += [s["file"] for s in m["samplers"]]
missing = [f for f in listed if not os.path.isfile(os.path.join(d, f))]
assert not missing, missing
PY

# A JSON file named like the manifest that is no manifest (a material made by relief new, {"format": 1}) is
# "other files", never a crash (issue 26, item 1: an uncaught type_error, exit 134).
mkdir -p "$work/numeric-format" && echo '{"format": 1}' > "$work/numeric-format/material.json"
check export-beside-numeric-format 3 "holds other files and no earlier export" -- "$relief" export -o "$work/numeric-format"
mkdir -p "$work/own-folder" && cp "$src/assets/textures/stones_height.png" "$work/own-folder/h.png"
check new-into-own-folder 0 "" -- "$relief" new --height "$work/own-folder/h.png" -o "$work/own-folder/material.json"
check export-into-the-materials-folder 3 "holds other files and no earlier export" -- "$relief" export "$work/own-folder/material.json" -o "$work/own-folder"

# --copy-textures (issue 26, item 3): maps from anywhere are copied into textures/ beside the material, which then
# validates without --trust-paths; without it the same maps are refused, and nothing is left behind.
mkdir -p "$work/maps-elsewhere" "$work/copylib/materials"
cp "$src/assets/textures/stones_height.png" "$src/assets/textures/stones_normal.png" "$work/maps-elsewhere/"
check new-outside-refused 1 "copy-textures copies the maps" -- "$relief" new --height "$work/maps-elsewhere/stones_height.png" -o "$work/copylib/materials/m.json"
[ -e "$work/copylib/materials/textures" ] && { echo "FAIL new-outside-refused: it left a textures/ folder"; fails=$((fails+1)); }
check new-copy-textures 0 "wrote" -- "$relief" new --height "$work/maps-elsewhere/stones_height.png" \
  --normal "$work/maps-elsewhere/stones_normal.png" --copy-textures -o "$work/copylib/materials/m.json"
check new-copy-textures-validates 0 "valid" -- "$relief" validate "$work/copylib/materials/m.json"
check new-copy-textures-copies 0 "stones_normal.png" -- ls "$work/copylib/materials/textures"

# RELIEF_EGL_PLATFORM names a platform or nothing (issue 26, item 14: a bogus value ended in "install Mesa").
out="$(RELIEF_EGL_PLATFORM=bogus "$relief" render -o "$work/bogus.png" 2>&1)"; rc=$?
if [ "$rc" -ne 4 ] || ! grep -q "RELIEF_EGL_PLATFORM=bogus: expected device or surfaceless" <<<"$out" || grep -q "install" <<<"$out"; then
  echo "FAIL egl-platform-bogus: exit $rc"; echo "$out"; fails=$((fails+1))
else
  passes=$((passes+1))
fi
check egl-platform-surfaceless 0 "rendered .* on llvmpipe" -- env RELIEF_EGL_PLATFORM=surfaceless "$relief" render -o "$work/surfaceless.png" --size 64x48

# One command table (runtime/cli/main.cpp): every command refuses an unknown option the same way, with one line and
# exit 2 (a misspelt option's value is not read as a second argument, so no second, wrong error follows).
for c in new render validate export graph methods trace bench fit bake convert-normals; do
  out="$("$relief" "$c" --bogus-option 2>&1)"; rc=$?
  if [ "$rc" -ne 2 ] || [ "$(printf '%s\n' "$out" | wc -l)" -ne 1 ] || ! grep -q "^relief $c: unknown option '--bogus-option' (relief $c --help)$" <<<"$out"; then
    echo "FAIL unknown-option-$c: exit $rc"; echo "$out" | head -5; fails=$((fails+1))
  else
    passes=$((passes+1))
  fi
done
out="$("$relief" render --sise 10x10 2>&1)"; rc=$?
if [ "$rc" -ne 2 ] || [ "$(printf '%s\n' "$out" | wc -l)" -ne 1 ] || ! grep -q "did you mean --size" <<<"$out"; then
  echo "FAIL misspelt-option-one-error: exit $rc"; echo "$out"; fails=$((fails+1))
else
  passes=$((passes+1))
fi
check unknown-command-did-you-mean 2 "unknown command 'rendr' \(did you mean render\?\)" -- "$relief" rendr

# Invalid materials: exit 1 with `file: node N (type) port P: message`.
cat > "$work/bad.json" <<'JSON'
{"format": 2, "nodes": [
  {"id": 1, "type": "output"},
  {"id": 2, "type": "shade"},
  {"id": 3, "type": "pom"}],
 "links": [{"from": [2, "color"], "to": [1, "color"]}, {"from": [3, "uv"], "to": [2, "normal"]}]}
JSON
check invalid-material 1 "bad.json: node 3 \(pom\) port field: required input is not connected" -- "$relief" validate "$work/bad.json"
echo '{"format": 2, "nodes": [' > "$work/broken.json"
check malformed-json 1 "broken.json: malformed JSON" -- "$relief" validate "$work/broken.json"
check missing-material 3 "missing.json" -- "$relief" validate "$work/missing.json"
check graph-text 0 "pom" -- "$relief" graph "$src/assets/materials/default.json"
check graph-dot 0 "digraph" -- "$relief" graph "$src/assets/materials/default.json" --dot
# A label with record syntax in it ({, |, <, >) is escaped, so the node stays one record (issue 26, item 16).
python3 - "$src/assets/materials/default.json" "$work/labelled.json" <<'PY'
import json, os, sys
m = json.load(open(sys.argv[1]))
for n in m["nodes"]:
    if n["type"] == "pom": n["label"] = 'a{b|c<d>}"e'
    if n["type"] == "texture": n["params"]["file"] = os.path.join(os.path.dirname(sys.argv[1]), n["params"]["file"])
json.dump(m, open(sys.argv[2], "w"))
PY
check graph-dot-escapes-records 0 'a\\\{b\\\|c\\<d\\>\\\}\\"e' -- "$relief" --trust-paths graph "$work/labelled.json" --dot
check methods 0 "cost:" -- "$relief" methods
# The tools find shaders/ from any working directory, and --shaders points at another copy.
check other-cwd 0 "valid" -- bash -c "cd / && '$relief' validate '$src/assets/materials/default.json'"
mkdir -p "$work/shaders-copy" && cp -r "$src/shaders/." "$work/shaders-copy/"
sed -i 's/float step_d = 1.0 \/ float(n);/float step_d = 1.0 \/ float(n) + broken_on_purpose;/' "$work/shaders-copy/stages/linear.glsl"
check shaders-override 5 "node 6 \(stages/linear.glsl:[0-9]+\).*broken_on_purpose" -- \
  "$relief" --shaders "$work/shaders-copy" validate "$src/assets/materials/default.json"

# User stages: the example stage file is all it takes; listed with its file, traced against the exact ground
# truth, rendered, exported; a broken stage file is named with its line and left out; a stages/ folder beside a
# material is searched.
stages="$src/examples/stages"
check user-stage-methods 0 "user stage: .*examples/stages/interval.glsl" -- "$relief" --stages "$stages" methods
check user-stage-trace 0 "interval vs exact .*" -- "$relief" --stages "$stages" trace --height "$src/assets/textures/stones_height.png" \
  --method interval --view-angle 60 --size 32 -o "$work/interval.exr"
check user-stage-render 0 "rendered" -- "$relief" --stages "$stages" render --size 96x96 --method interval -o "$work/interval.png"
check user-stage-env 0 "interval  \[parallax\]" -- env RELIEF_STAGES="$stages" "$relief" methods
check user-stage-unknown-without 2 "not a parallax stage" -- "$relief" render --method interval -o "$work/interval.png"
# relief-gpu-bench reads --stages and RELIEF_STAGES as relief does (issue 29, part 5): a material with the user
# stage is timed; without its folder the stage is unknown; a folder that is not one is refused.
gpubench="$(dirname "$relief")/relief-gpu-bench"
"$relief" new --height "$src/assets/textures/stones_height.png" --copy-textures -o "$work/gb/m.json" >/dev/null
sed -i 's/"type": "pom"/"type": "interval"/' "$work/gb/m.json"
check gpu-bench-raw 0 "" -- "$relief" --stages "$stages" bench --material "$work/gb/m.json" --write-raw "$work/gb/raw"
check gpu-bench-stages 0 "^\| 60 \| [0-9.]+" -- "$gpubench" --stages "$stages" --time "$work/gb/m.json" --textures "$work/gb/raw" \
  --angles 60:60:10 --out "$work/gb/out"
check gpu-bench-env 0 "^\| 60 \| [0-9.]+" -- env RELIEF_STAGES="$stages" "$gpubench" --time "$work/gb/m.json" --textures "$work/gb/raw" \
  --angles 60:60:10 --out "$work/gb/out2"
check gpu-bench-without 1 "unknown node type .interval.*--stages DIR" -- "$gpubench" --time "$work/gb/m.json" --textures "$work/gb/raw" --angles 60:60:10 --out "$work/gb/out3"
check gpu-bench-not-a-folder 2 "--stages .*: not a folder" -- "$gpubench" --stages "$work/nope" --bake-timing 8
# Its measurements for issue 28's goals: --time at listed angles, on the foreshortened plane (a plane at one texel per
# pixel seen at the angle), on a generated sizeN map; angles off the range refused; the exact check of a tolerance in
# pixels, with its worst ray in pixels; the angle fit's budget in pixels needs its texel density.
check gpu-bench-time-list 0 "^\| 80 \| [0-9.]+" -- "$gpubench" --stages "$stages" --time "$work/gb/m.json" --textures "$work/gb/raw" \
  --angles 30,80 --quick --foreshortened --out "$work/gb/fore"
grep -q "1/cos(angle) along it (--foreshortened)" "$work/gb/fore/time.md" && passes=$((passes+1)) ||
  { echo "FAIL gpu-bench-foreshortened: time.md does not say the plane is foreshortened"; fails=$((fails+1)); }
check gpu-bench-angles-range 2 "Usage" -- "$gpubench" --time "$work/gb/m.json" --textures "$work/gb/raw" --angles 30,95 --out "$work/gb/bad"
sed 's#"file": "[^"]*height[^"]*"#"file": "size64.png"#' "$work/gb/m.json" >"$work/gb/gen.json"
grep -q '"size64.png"' "$work/gb/gen.json" || { echo "FAIL gpu-bench-generated-map: the material still reads its own map"; fails=$((fails+1)); }
check gpu-bench-generated-map 0 "^\| 60 \| [0-9.]+" -- "$gpubench" --stages "$stages" --time "$work/gb/gen.json" --textures "$work/gb/raw" \
  --angles 60 --quick --out "$work/gb/gen"
check gpu-bench-tolerance-check 0 "pyramidal tolerance_px=0.5 .*views: 0 rays missed their first surface" -- "$gpubench" --exact-check \
  --maps "$work/gb/raw" --out "$work/gb/check" --tolerance-px 0.5 --grid 8 --check-angles 60 --azimuths 30
# The worst ray in pixels: above 0 (the early end is taken) and within the tolerance (the test's 0.005 px of float).
awk -F'|' '$2 ~ /pyramidal tolerance_px=0.5/ && $3 + 0 == 1 && $4 + 0 == 0 { w = $8 + 0; ok = (w > 0.02 && w <= 0.505) } END { exit !ok }' \
  "$work/gb/check/check.md" && passes=$((passes+1)) ||
  { echo "FAIL gpu-bench-tolerance-px: check.md's worst ray is not within (0.02, 0.505] px"; cat "$work/gb/check/check.md"; fails=$((fails+1)); }
check gpu-bench-budget-px-alone 2 "--budget-px and --texel-density go together" -- "$gpubench" --fit "$work/gb/m.json" \
  --textures "$work/gb/raw" --budget-px 0.5
mkdir -p "$work/bad-stages"
printf '// @stage broken_one\n// @title t\n// @cost 1\n// @failure none\n// @call relief_x($start)\n// @colour red\n' >"$work/bad-stages/b.glsl"
check user-stage-broken 0 "b.glsl:6: unknown directive @colour" -- "$relief" --stages "$work/bad-stages" methods
check user-stage-not-a-folder 2 "not a folder" -- "$relief" --stages "$work/nope" methods
mkdir -p "$work/lib/stages"
cp "$stages/interval.glsl" "$work/lib/stages/"
cp "$src/assets/textures/stones_height.png" "$work/lib/"
sed -e 's#"type": "pom"#"type": "interval"#' -e 's#\.\./textures/##g' "$src/assets/materials/default.json" >"$work/lib/m.json"
cp "$src/assets/textures/stones_normal.png" "$src/assets/textures/stones_albedo.png" "$work/lib/" 2>/dev/null
check user-stage-beside-material 0 "valid" -- "$relief" validate "$work/lib/m.json"
check user-stage-export 0 "wrote" -- "$relief" export "$work/lib/m.json" -o "$work/lib-export" --target all

# relief new from the user's own maps; the material renders from any folder; a copied materials/ + textures/
# tree of shipped materials keeps working; untrusted paths are still refused.
mkdir -p "$work/mine/maps" "$work/mine/elsewhere"
cp "$src/assets/textures/stones_height.png" "$work/mine/maps/h.png"
cp "$src/assets/textures/stones_normal.png" "$work/mine/maps/n.png"
cp "$src/assets/textures/stones_albedo.png" "$work/mine/maps/c.png"
check relief-new 0 "wrote .*my.json" -- "$relief" new --height "$work/mine/maps/h.png" -o "$work/mine/my.json"
check relief-new-validates 0 "valid" -- "$relief" validate "$work/mine/my.json"
check relief-new-render-elsewhere 0 "rendered" -- bash -c "cd '$work/mine/elsewhere' && '$relief' render ../my.json --size 64x48 -o x.png"
# One path model (issue 26, item 3): --trust-paths and --root are honoured, missing folders are made, and the
# "try:" hint carries the options it needs, quoted, so that running it as printed works.
for variant in trust root; do
  if [ "$variant" = trust ]; then opts=(--trust-paths); dest="$work/mine/new folder/deep/t.json"
  else opts=(--root "$work/mine"); dest="$work/mine/lib dir/r.json"; fi
  out="$("$relief" "${opts[@]}" new --height "$work/mine/maps/h.png" -o "$dest" 2>&1)"; rc=$?
  hint="$(sed -n 's/.*; try: //p' <<<"$out")"
  if [ "$rc" -ne 0 ] || [ ! -f "$dest" ] || ! grep -q -- "${opts[0]}" <<<"$hint"; then
    echo "FAIL relief-new-$variant: exit $rc"; echo "$out"; fails=$((fails+1))
  elif ! (cd "$work" && eval "${hint/#relief/\"\$relief\"} --size 32x24" >/dev/null 2>&1); then
    echo "FAIL relief-new-$variant-hint: the printed hint does not run: $hint"; fails=$((fails+1))
  else
    passes=$((passes+1))
  fi
done
check relief-new-grey-normal 2 "a normal map needs three channels \(it has 1\)" -- "$relief" new --height "$work/mine/maps/h.png" --normal "$work/mine/maps/h.png" -o "$work/mine/gn.json"
check trace-set-fractional-int 2 "min_steps is an int: expected a whole number" -- "$relief" trace --height "$work/mine/maps/h.png" --method pom --set min_steps=7.9
check trace-set-bad-float 2 "depth is a float: expected a number" -- "$relief" trace --height "$work/mine/maps/h.png" --method pom --set depth=deep
check relief-new-vector-method 2 "displaces by a vector map, not a height field" -- "$relief" new --height "$work/mine/maps/h.png" --method vertex_vector -o "$work/mine/v.json"
[ ! -e "$work/mine/v.json" ] || { echo "FAIL relief-new-vector-method: wrote a material"; fails=$((fails+1)); }
check relief-new-all-maps 0 "wrote" -- "$relief" new --height "$work/mine/maps/h.png" --normal "$work/mine/maps/n.png" \
  --albedo "$work/mine/maps/c.png" --method pyramidal --depth 0.08 -o "$work/mine/all.json"
check relief-new-all-maps-render 0 "rendered" -- "$relief" render "$work/mine/all.json" --size 64x48 -o "$work/mine/all.png"
check relief-new-keeps-existing 3 "exists" -- "$relief" new --height "$work/mine/maps/h.png" -o "$work/mine/my.json"
check relief-new-bad-method 2 "did you mean pom" -- "$relief" new --height "$work/mine/maps/h.png" --method pomm -o "$work/mine/x.json"
check relief-new-missing-map 3 "nope.png" -- "$relief" new --height "$work/mine/nope.png" -o "$work/mine/x.json"
check relief-new-eight-bit-warning 0 "8-bit height map" -- "$relief" new --height "$src/assets/textures/stones_albedo.png" -o "$work/mine/w.json"
mkdir -p "$work/mine/mats"
check relief-new-outside-library 1 "leaves the material's folder" -- "$relief" new --height "$work/mine/maps/h.png" -o "$work/mine/mats/x.json"
check relief-new-with-root 0 "wrote" -- "$relief" --root "$work/mine" new --height "$work/mine/maps/h.png" -o "$work/mine/mats/x.json"
mkdir -p "$work/copied"
cp -r "$src/assets/materials" "$src/assets/textures" "$work/copied/"
check copied-tree-validate 0 "valid" -- "$relief" --assets "$work/nowhere" validate "$work/copied/materials/steps_pom.json"
check copied-tree-render 0 "rendered" -- "$relief" render "$work/copied/materials/noise_cone.json" --size 64x48 -o "$work/copied/c.png"
mkdir -p "$work/copied/other"
cp "$work/copied/materials/steps_pom.json" "$work/copied/other/inner.json"
check copied-tree-untrusted 1 "leaves the material's folder" -- "$relief" --assets "$work/nowhere" validate "$work/copied/other/inner.json"
check version 0 "^relief [0-9]+\.[0-9]+\.[0-9]+$" -- "$relief" --version
check did-you-mean-command 2 "did you mean render" -- "$relief" rendr
check did-you-mean-option 2 "did you mean --samples" -- "$relief" render --smaples 2

# Measuring a user's own material: relief trace --material traces exactly what --height traces for the same
# surface; relief fit writes a material within its budget at every angle (checked by tracing it densely),
# and a budget nothing meets is exit 6 with the best reachable error named.
mkdir -p "$work/fit/maps"
cp "$src/assets/textures/steps_height.png" "$work/fit/maps/h.png"
check fit-new 0 "wrote" -- "$relief" new --height "$work/fit/maps/h.png" -o "$work/fit/m.json"
by_material="$("$relief" trace --material "$work/fit/m.json" --view-angle 63 --azimuth 30 --size 32 2>&1 | grep -E "hit error|hidden")"
by_height="$("$relief" trace --height "$work/fit/maps/h.png" --method pom --depth 0.05 --view-angle 63 --azimuth 30 --size 32 2>&1 | grep -E "hit error|hidden")"
if [ -n "$by_material" ] && [ "$by_material" = "$by_height" ]; then passes=$((passes+1)); else
  echo "FAIL trace-material-vs-height:"; echo "  --material: $by_material"; echo "  --height:   $by_height"; fails=$((fails+1)); fi
by_material="$("$relief" trace --material "$work/fit/m.json" --set depth=0.1 --view-angle 70 --size 32 2>&1 | grep -E "hit error|hidden")"
by_height="$("$relief" trace --height "$work/fit/maps/h.png" --method pom --depth 0.1 --view-angle 70 --size 32 2>&1 | grep -E "hit error|hidden")"
if [ -n "$by_material" ] && [ "$by_material" = "$by_height" ]; then passes=$((passes+1)); else
  echo "FAIL trace-material-set-depth:"; echo "  --material: $by_material"; echo "  --height:   $by_height"; fails=$((fails+1)); fi
# The error in pixels: the same rays at 4 texels per pixel are a quarter of the pixels at 1 (the texels unchanged).
px1="$("$relief" trace --material "$work/fit/m.json" --view-angle 63 --size 16 2>&1 | sed -n 's/.*in pixels.*mean \([0-9.]*\),.*/\1/p')"
px4="$("$relief" trace --material "$work/fit/m.json" --view-angle 63 --size 16 --texel-density 4 2>&1 | sed -n 's/.*in pixels (a plane at 4 texels per pixel): mean \([0-9.]*\),.*/\1/p')"
if [ -n "$px1" ] && [ -n "$px4" ] && awk -v a="$px1" -v b="$px4" 'BEGIN { exit !(a > 0 && (b * 4 - a) < 0.0005 && (a - b * 4) < 0.0005) }'; then
  passes=$((passes+1)); else echo "FAIL trace-texel-density: mean $px1 px at 1 texel/px, $px4 px at 4"; fails=$((fails+1)); fi
check trace-texel-density-bad 2 "texel-density" -- "$relief" trace --material "$work/fit/m.json" --texel-density 0
check trace-material-exact 0 "exact:" -- "$relief" trace --material "$work/fit/m.json" --method exact --size 16 -o "$work/fit/e.exr"
check trace-material-depth 2 "the material sets it" -- "$relief" trace --material "$work/fit/m.json" --depth 0.1
check trace-material-vertex 2 "displaces its mesh" -- "$relief" trace --material "$src/assets/materials/stones_vertex.json"
check bench-depth-alone 2 "goes with --height" -- "$relief" bench --depth 0.1
# The watertight check (issue 28, part 2): every exact stage on the single-texel spikes, none through a surface,
# at the view where the stage files before it lost a ray that touches a spike's corner.
check bench-exact-check 0 "relaxed_cone .* 0 rays missed their first surface" -- "$relief" bench --exact-check \
  --height "$src/assets/textures/texels_height.png" --check-angles 89,80 --azimuths 30 --grid 128 --out "$work/exact"
check bench-exact-check-md 0 "^\| pyramidal \| 2 \| 0 \| 0 \|" -- cat "$work/exact/check.md"
# A stage that misses: the patch test made to find nothing, so the exact stages end on the floor; the check says so
# and exits 7.
mkdir -p "$work/leaky" && cp -r "$src/shaders/." "$work/leaky/"
sed -i 's/^float relief_patch_hit(\(.*\)) {$/&\n    return -1.0;/' "$work/leaky/common/patch.glsl"
check bench-exact-check-fails 7 "the check failed" -- env RELIEF_SHADERS="$work/leaky" "$relief" bench --exact-check --quick \
  --height "$src/assets/textures/texels_height.png" --out "$work/exact-leaky"
check bench-exact-check-bad-grid 2 "--grid 1.5: expected a whole number" -- "$relief" bench --exact-check --grid 1.5 \
  --height "$src/assets/textures/texels_height.png" --out "$work/exact-bad"
check fit-help 0 "--view-angles" -- "$relief" fit --help
check fit-bad-angles 2 "MIN:MAX" -- "$relief" fit "$work/fit/m.json" --view-angles 80:10
check fit-bad-method 2 "did you mean pom" -- "$relief" fit "$work/fit/m.json" --methods pomm
# A valid material the command cannot apply to is a usage error, not a malformed material (issue 26, item 20).
check fit-vertex 2 "no per-pixel trace to measure" -- "$relief" fit "$src/assets/materials/stones_vertex.json" --view-angles 0:60 --budget 0.5
check fit-unreachable 6 "best reachable" -- "$relief" fit "$work/fit/m.json" --methods parallax --budget 0.001 \
  --view-angles 30:60 --step 15 --quick --cost fetches --grid 32
# The candidates table names every setting whole, however long (issue 26, item 20).
check fit-names-whole 6 "relief max_steps=128 min_steps=64 refine_steps=6 " -- "$relief" fit "$work/fit/m.json" --methods relief \
  --budget 0.001 --view-angles 30:60 --step 15 --quick --cost fetches --grid 32
check fit-writes 0 "Checked: .*all within the budget" -- "$relief" fit "$work/fit/m.json" --view-angles 0:60 --budget 0.5 \
  --step 5 --grid 32 --quick --cost fetches --methods pom,pyramidal,sphere -o "$work/fit/fitted.json"
check fit-validates 0 "valid" -- "$relief" validate "$work/fit/fitted.json"
check fit-within-budget 0 "0 over the budget" -- bash "$src/tests/fit_check.sh" "$relief" "$work/fit/fitted.json" 0.5 0 60 3 "0 100 220" 32

echo "$passes passed, $fails failed"
[ "$fails" -eq 0 ]
