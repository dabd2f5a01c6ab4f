#!/usr/bin/env bash
# The export package as an outside developer meets it (docs/EXPORT.md): every shipped material, the embedded
# default and a material outside the repository with its own texture are exported, moved to another folder (the
# source material and textures out of reach), and rendered there by relief-export-host, a host written only
# against the package (GL 4.5, OpenGL ES 3.0, SPIR-V through GL_ARB_gl_spirv); each image must match `relief
# render`'s (mean absolute difference at most 0.01/255 away from the mesh's edges), and each shadow caster must write
# depths on the height field. spirv-val takes every module, glslangValidator every GLSL, include and HLSL file,
# and every manifest validates against docs/export-manifest.schema.json.
# Usage: export_test.sh RELIEF HOST GLSLANG_VALIDATOR SPIRV_VAL SOURCE_DIR [VK_HOST]
# (VK_HOST: relief-export-vk-host, which draws the SPIR-V target through Vulkan; CMake requires Vulkan for the tests.
# Called without it, the script leaves the Vulkan host out.)
set -u
relief="$1"; host="$2"; validator="$3"; spirv_val="$4"; src="$5"; vkhost="${6:-}"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
export RELIEF_CACHE_DIR="$work/cache"
fails=0; passes=0
fail() { echo "FAIL $*"; fails=$((fails+1)); }
run() {  # run NAME command...: passes when the command exits 0; prints its output either way
  local name="$1"; shift
  local out
  if out="$("$@" 2>&1)"; then passes=$((passes+1)); echo "$out" | grep -E "matches|caster|valid|loosened manifests rejected" | sed "s/^/  $name: /"
  else fail "$name: $*"; echo "$out" | tail -20; fi
}

# A material outside the repository: its own (odd-sized) height texture beside it, relaxed cone mapping, mirror wrap,
# and a tiled colour sample at the mesh's uv that the walk meets before the stage (so the displacement's uniform block
# is not a prefix of the material's: the SPIR-V caster must use its own layout).
mkdir -p "$work/outside"
cp "$src/assets/textures/npot_height.png" "$work/outside/my rock height.png"
cat > "$work/outside/rock.json" <<'JSON'
{
  "format": 2,
  "name": "Outside: relaxed cone mapping on its own odd-sized map",
  "nodes": [
    {"id": 1, "type": "texture", "params": {"file": "my rock height.png", "wrap": "mirror"}},
    {"id": 2, "type": "height", "params": {"invert": true, "scale": 0.9, "bias": 0.05}},
    {"id": 3, "type": "relaxed_cone", "params": {"depth": 0.06, "self_shadow": "soft"}},
    {"id": 4, "type": "normal_from_height", "params": {"depth": 0.06}},
    {"id": 5, "type": "shade", "params": {"base_color": [0.6, 0.7, 0.8]}},
    {"id": 6, "type": "output"},
    {"id": 7, "type": "texcoord", "params": {"tiling": [3.0, 3.0], "offset": [0.25, 0.0]}},
    {"id": 8, "type": "sample"},
    {"id": 9, "type": "texture", "params": {"file": "my rock height.png", "wrap": "repeat"}}
  ],
  "links": [
    {"from": [9, "tex"], "to": [8, "map"]},
    {"from": [7, "uv"], "to": [8, "uv"]},
    {"from": [8, "rgb"], "to": [5, "albedo"]},
    {"from": [1, "tex"], "to": [2, "map"]},
    {"from": [2, "field"], "to": [3, "field"]},
    {"from": [2, "field"], "to": [4, "field"]},
    {"from": [3, "uv"], "to": [4, "uv"]},
    {"from": [4, "normal"], "to": [5, "normal"]},
    {"from": [3, "shadow"], "to": [5, "shadow"]},
    {"from": [5, "color"], "to": [6, "color"]}
  ]
}
JSON

materials=("$src"/assets/materials/*.json default "$work/outside/rock.json")
if [ -n "${RELIEF_TEST_LIGHT:-}" ]; then  # the sanitizer run: one of each bake kind, a plain one and the outside one
  materials=("$src"/assets/materials/{steps_pyramidal,stones_sphere,noise_cone,steps_pom}.json "$work/outside/rock.json")
fi
mkdir -p "$work/moved"
for m in "${materials[@]}"; do
  if [ "$m" = default ]; then name=default; args=(); else name="$(basename "$m" .json)"; args=("$m"); fi
  pkg="$work/pkg-$name"
  "$relief" export "${args[@]}" -o "$pkg" >"$work/export.log" 2>&1 || { fail "export-$name"; cat "$work/export.log"; continue; }
  "$relief" render "${args[@]}" -o "$work/ref-$name.png" >/dev/null 2>&1 || { fail "render-$name"; continue; }
  # Moved away from where it was written: nothing in it may point back. The outside material's own folder (its
  # texture) goes out of reach too.
  mv "$pkg" "$work/moved/$name"; pkg="$work/moved/$name"
  [ "$m" = "$work/outside/rock.json" ] && mv "$work/outside" "$work/outside-gone"
  # Against the schema the package carries (and it is the repository's).
  cmp -s "$pkg/material.schema.json" "$src/docs/export-manifest.schema.json" || fail "schema-$name: the package's schema is not docs/'s"
  run "schema-$name" /usr/bin/python3 "$src/tests/validate_manifest.py" "$pkg/material.schema.json" "$pkg/material.json"
  casters=(--caster)
  grep -q '"displacement":' "$pkg/material.json" || casters=()
  run "host-$name-glsl450" "$host" "$pkg" --target glsl450 -o "$work/host-$name-glsl450.png" --compare "$work/ref-$name.png" "${casters[@]}"
  run "host-$name-gles300" "$host" "$pkg" --target gles300 -o "$work/host-$name-gles300.png" --compare "$work/ref-$name.png"
  run "host-$name-spirv" "$host" "$pkg" --target spirv -o "$work/host-$name-spirv.png" --compare "$work/ref-$name.png" "${casters[@]}"
  [ -n "$vkhost" ] && run "host-$name-vulkan" "$vkhost" "$pkg" -o "$work/host-$name-vulkan.png" --compare "$work/ref-$name.png"
  for f in "$pkg"/spirv/*.spv; do run "spirv-val-$name-$(basename "$f")" "$spirv_val" "$f"; done
  for t in glsl450 gles300; do
    for f in "$pkg/$t"/*.vert "$pkg/$t"/*.frag; do run "glslang-$name-$t-$(basename "$f")" "$validator" "$f"; done
  done
  for f in "$pkg"/spirv/*.vert "$pkg"/spirv/*.frag; do run "glslang-$name-spirv-$(basename "$f")" "$validator" -V "$f" -o "$work/x.spv"; done
  # The displacement includes on their own, after the #version line a host writes.
  for t in glsl450 gles300 spirv; do
    inc="$pkg/$t/material_displace.glsl"
    [ -f "$inc" ] || continue
    case $t in
      glsl450) head="#version 450 core"; flags=() ;;
      gles300) head=$'#version 300 es\nprecision highp float;\nprecision highp sampler3D;'; flags=() ;;
      spirv) head="#version 450"; flags=(-V -o "$work/x.spv") ;;
    esac
    { echo "$head"; cat "$inc"; echo "void main() { ReliefDisplacement r = relief_displace(vec2(0.5), vec3(0.0, 0.6, 0.8), vec3(0.0, 0.0, 1.0), vec2(0.001, 0.0), vec2(0.0, 0.001)); }"; } >"$work/include.frag"
    run "glslang-$name-$t-include" "$validator" "${flags[@]}" "$work/include.frag"
  done
  for f in "$pkg"/hlsl/*.hlsl; do
    stage=frag; case "$f" in *.vert.hlsl) stage=vert ;; esac
    run "glslang-hlsl-$name-$(basename "$f")" "$validator" -D -V -e main -S "$stage" "$f" -o "$work/x.spv"
  done
done

# The schema is strict: each loosened copy of a manifest (a format that does not exist, a value of the wrong type, an
# attribute elsewhere, a caster without its section, ...) is rejected at that field (issue 29, part 1).
if [ -d "$work/moved/stones_sphere" ]; then
  run "schema-rejects-each-loosened-manifest" /usr/bin/python3 "$src/tests/manifest_schema_test.py" \
    "$src/docs/export-manifest.schema.json" "$work/moved/stones_sphere/material.json"
else fail "schema-rejects-each-loosened-manifest: no stones_sphere package"; fi

# The checks can fail: a manifest without its conventions, and a host comparing against another material's image.
pkg="$work/moved/steps_pyramidal"
if [ -d "$pkg" ]; then
  /usr/bin/python3 -c "import json,sys; m=json.load(open(sys.argv[1])); del m['conventions']; m['samplers'][0]['role']='baked'; json.dump(m, open(sys.argv[2],'w'))" \
    "$pkg/material.json" "$work/broken.json"
  if /usr/bin/python3 "$src/tests/validate_manifest.py" "$src/docs/export-manifest.schema.json" "$work/broken.json" >"$work/v.log" 2>&1 ||
     ! grep -q "conventions" "$work/v.log"; then fail "schema-rejects-a-broken-manifest"; cat "$work/v.log"; else passes=$((passes+1)); fi
  # (another material's image: the host must say DIFFERS and exit 1, not merely fail)
  "$host" "$pkg" --target glsl450 -o "$work/x.png" --compare "$work/ref-stones_sphere.png" >"$work/d.log" 2>&1; rc=$?
  if [ ! -f "$work/ref-stones_sphere.png" ] || [ "$rc" -ne 1 ] || ! grep -q DIFFERS "$work/d.log"; then
    fail "host-detects-a-different-image (exit $rc)"; cat "$work/d.log"
  else passes=$((passes+1)); fi
  if "$host" "$pkg" --target glsl450 -o "$work/x.png" --flat-caster >"$work/flat.log" 2>&1 || ! grep -q "OFF THE SURFACE" "$work/flat.log"; then
    fail "caster-check-rejects-a-flat-caster"; cat "$work/flat.log"
  else passes=$((passes+1)); sed 's/^/  flat control: /' "$work/flat.log" | tail -1; fi
fi

echo "export: $passes passed, $fails failed"
[ "$fails" -eq 0 ]
