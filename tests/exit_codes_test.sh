#!/usr/bin/env bash
# One exit-code table for every command (docs/CLI.md), checked for each error class and each command that can
# meet it: validate, render, export, bake and trace. Usage: exit_codes_test.sh RELIEF SOURCE_DIR
set -u
relief="$1"; src="$2"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
export RELIEF_CACHE_DIR="$work/cache"
fails=0; passes=0
expect() {  # expect CLASS COMMAND WANT -- command...
  local class="$1" cmd="$2" want="$3"; shift 4
  local out rc
  out="$("$@" 2>&1)"; rc=$?
  if [ "$rc" -ne "$want" ]; then
    echo "FAIL $cmd / $class: exit $rc, expected $want"; echo "$out" | head -5; fails=$((fails+1))
  else
    passes=$((passes+1))
  fi
}
mkdir -p "$work/lib/materials" "$work/lib/textures"
cp "$src"/assets/textures/stones_*.png "$work/lib/textures/"
good="$work/lib/materials/good.json"
cp "$src/assets/materials/default.json" "$good"
mat() { sed -e "$2" "$good" >"$work/lib/materials/$1.json"; echo "$work/lib/materials/$1.json"; }
malformed="$work/lib/materials/malformed.json"; printf '{ "format": 2, "nodes": [ ' >"$malformed"
unknown_type="$(mat unknown 's#"type": "pom"#"type": "pomm"#')"
unknown_param="$(mat param 's#"depth":#"deepth":#')"
missing_tex="$(mat missingtex 's#stones_normal.png#no_such_map.png#')"
untrusted="$(mat untrusted 's#\.\./textures/stones_albedo.png#/etc/passwd#')"
missing_file="$work/lib/materials/absent.json"
cp -r "$src/shaders" "$work/shaders-broken"
printf 'this is not glsl;\n' >>"$work/shaders-broken/stages/pom.glsl"

# class                  -> validate render export bake
row() {  # row CLASS FILE VALIDATE RENDER EXPORT BAKE [GLOBAL OPTIONS...]
  local class="$1" file="$2" v="$3" r="$4" e="$5" b="$6"; shift 6
  expect "$class" validate "$v" -- "$relief" "$@" validate "$file"
  expect "$class" render "$r" -- "$relief" "$@" render "$file" --size 32x32 -o "$work/out.png"
  expect "$class" export "$e" -- "$relief" "$@" export "$file" -o "$work/export"
  expect "$class" bake "$b" -- "$relief" "$@" bake "$file"
}
row valid "$good" 0 0 0 0
row malformed "$malformed" 1 1 1 1
row unknown-node-type "$unknown_type" 1 1 1 1
row unknown-parameter "$unknown_param" 1 1 1 1
row untrusted-path "$untrusted" 1 1 1 1
row missing-texture "$missing_tex" 3 3 3 3
row missing-material "$missing_file" 3 3 3 3
row shader-rejected "$good" 5 5 5 0 --shaders "$work/shaders-broken"  # bake generates no shader to reject
for c in validate render export bake trace; do
  expect bad-option "$c" 2 -- "$relief" "$c" --no-such-option
done
h="$src/assets/textures/stones_height.png"
expect valid trace 0 -- "$relief" trace --height "$h" --method pom --size 8 -o "$work/t.exr"
expect missing-height trace 3 -- "$relief" trace --height "$work/nope.png" --method pom --size 8 -o "$work/t.exr"
expect unknown-method trace 2 -- "$relief" trace --height "$h" --method pomm --size 8 -o "$work/t.exr"
expect shader-rejected trace 5 -- "$relief" --shaders "$work/shaders-broken" trace --height "$h" --method pom --size 8 -o "$work/t.exr"
expect unwritable-output trace 3 -- "$relief" trace --height "$h" --method pom --size 8 -o "$work/no/such/dir/t.exr"
expect unwritable-output render 3 -- "$relief" render --size 32x32 -o "$work/no/such/dir/x.png"
expect unknown-method render 2 -- "$relief" render --method pomm -o "$work/x.png"
echo "$passes passed, $fails failed"
[ "$fails" -eq 0 ]
