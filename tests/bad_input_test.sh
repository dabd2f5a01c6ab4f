#!/usr/bin/env bash
# The bad-input matrix (docs/ROBUSTNESS.md): one row per case, each asserting the exit code and a message
# that names the file and the node or field. None may crash (a signal gives an exit code above 128, which
# no row expects) or hang (each command runs under `timeout`).
# Usage: bad_input_test.sh RELIEF SOURCE_DIR
set -u
relief="$1"; src="$2"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
fails=0; passes=0
row() {  # row NAME EXPECTED_RC PATTERN -- command...
  local name="$1" want="$2" pattern="$3"; shift 4
  local out rc
  out="$(timeout 120 "$@" 2>&1)"; rc=$?
  if [ "$rc" -ne "$want" ]; then
    echo "FAIL $name: exit $rc, expected $want"; echo "$out" | head -10; fails=$((fails+1)); return
  fi
  if ! grep -qE -- "$pattern" <<<"$out"; then
    echo "FAIL $name: message lacks /$pattern/"; echo "$out" | head -10; fails=$((fails+1)); return
  fi
  echo "ok   $name ($rc): $(grep -E -m1 -- "$pattern" <<<"$out" | cut -c1-150)"
  passes=$((passes+1))
}
m="$work/m"
mkdir -p "$m/textures"
cp "$src"/assets/textures/stones_*.png "$m/textures/"
# The default material with its textures beside it (paths inside its folder).
sed 's|\.\./textures/|textures/|g' "$src/assets/materials/default.json" >"$m/good.json"
good="$(cat "$m/good.json")"
mat() { printf '%s' "$2" >"$m/$1.json"; echo "$m/$1.json"; }
edit() { python_free_replace "$good" "$1" "$2"; }
python_free_replace() { local text="$1" from="$2" to="$3"; printf '%s' "${text/"$from"/"$to"}"; }

row good 0 "valid" -- "$relief" validate "$m/good.json"

# --- material files -------------------------------------------------------------------------------
row malformed-json 1 "truncated.json: .*malformed JSON" -- "$relief" validate "$(mat truncated '{"format": 2, "nodes": [')"
row empty-file 1 "empty.json: .*malformed JSON" -- "$relief" validate "$(mat empty '')"
row not-an-object 1 "array.json: expected a JSON object" -- "$relief" validate "$(mat array '[1, 2, 3]')"
row no-format 1 "noformat.json: format: missing" -- "$relief" validate "$(mat noformat '{"nodes": []}')"
row newer-format 1 "newer.json: format: format 99 is newer" -- "$relief" validate "$(mat newer '{"format": 99, "nodes": []}')"
row wrong-type-param 1 "wrongtype.json: node 6 \(pom\).*depth" -- "$relief" validate "$(mat wrongtype "$(edit '"depth": 0.06' '"depth": "deep"')")"
row wrong-type-id 1 "wrongid.json: nodes\[0\].id: missing or non-integer" -- "$relief" validate "$(mat wrongid "$(edit '"id": 1,' '"id": "one",')")"
row wrong-type-links 1 "wronglinks.json: links: expected an array" -- "$relief" validate "$(mat wronglinks '{"format": 2, "nodes": [], "links": 7}')"
row unknown-top-field 1 "unknowntop.json: colour: unknown field \"colour\"" -- "$relief" validate "$(mat unknowntop "$(edit '"format": 2,' '"format": 2, "colour": 1,')")"
row unknown-node-field 1 "unknownfield.json: node 6 \(pom\): unknown field \"speed\"" -- "$relief" validate "$(mat unknownfield "$(edit '"type": "pom",' '"type": "pom", "speed": 3,')")"
row unknown-node-type 1 "unknowntype.json: node 6 \(frobnicator\).*unknown node type" -- "$relief" validate "$(mat unknowntype "$(edit '"type": "pom"' '"type": "frobnicator"')")"
row unknown-parameter 1 "unknownparam.json: node 6 \(pom\): node type \"pom\" has no parameter \"speed\"" -- "$relief" validate "$(mat unknownparam "$(edit '"depth": 0.06' '"depth": 0.06, "speed": 2')")"
row huge-number 1 "huge.json: node 6 \(pom\).*depth.*outside" -- "$relief" validate "$(mat huge "$(edit '"depth": 0.06' '"depth": 1e308')")"
row overflowing-number 1 "overflow.json: malformed JSON: .*number overflow" -- "$relief" validate "$(mat overflow "$(edit '"depth": 0.06' '"depth": 1e999')")"
row nan-param 1 "nan.json: malformed JSON.*line 71" -- "$relief" validate "$(mat nan "$(edit '"depth": 0.06' '"depth": NaN')")"
row nan-string-param 1 "nanstr.json: node 6 \(pom\).*depth" -- "$relief" validate "$(mat nanstr "$(edit '"depth": 0.06' '"depth": "NaN"')")"
row infinite-param 1 "inf.json: malformed JSON: .*number overflow" -- "$relief" validate "$(mat inf "$(edit '"depth": 0.06' '"depth": -1e999')")"
row huge-id 1 "hugeid.json: nodes\[0\].id: node id 1000000000000 out of range" -- "$relief" validate "$(mat hugeid "$(edit '"id": 1,' '"id": 1000000000000,')")"
row int-param-fraction 1 "fraction.json: node 6 \(pom\).*min_steps" -- "$relief" validate "$(mat fraction "$(edit '"min_steps": 8' '"min_steps": 8.5')")"
row enum-choice 1 "enum.json: node 6 \(pom\).*self_shadow" -- "$relief" validate "$(mat enum "$(edit '"min_steps": 8' '"self_shadow": "sometimes"')")"
row cycle 1 "cycle.json: .*cycle" -- "$relief" validate "$(mat cycle "$(edit '"links": [' '"links": [{"from": [7, "normal"], "to": [6, "view"]},')")"
row dangling-link 1 "dangling.json: .*node 42" -- "$relief" validate "$(mat dangling "$(edit '"links": [' '"links": [{"from": [42, "uv"], "to": [7, "uv"]},')")"
row duplicate-id 1 "dupid.json: .*duplicate" -- "$relief" validate "$(mat dupid "$(edit '"id": 2,' '"id": 1,')")"
row no-output 1 "nooutput.json: .*output" -- "$relief" validate "$(mat nooutput '{"format": 2, "nodes": [{"id": 1, "type": "texcoord"}], "links": []}')"
# Deep nesting: the JSON parser recurses, so depth is refused before parsing.
printf '%*s' 200000 '' | tr ' ' '[' >"$m/deep.json"
row deep-nesting 1 "deep.json: JSON nested 200000 levels deep; materials are limited to 64" -- "$relief" validate "$m/deep.json"
# A long chain (every walk is iterative): 5000 height nodes feeding each other's uv is invalid at its end,
# and is reported without a stack overflow.
{
  printf '{"format": 2, "nodes": [{"id": 1, "type": "output"}, {"id": 2, "type": "texture", "params": {"file": "textures/stones_height.png"}}'
  for i in $(seq 3 5002); do printf ', {"id": %d, "type": "sample"}' "$i"; done
  printf '], "links": [{"from": [3, "rgba"], "to": [1, "color"]}'
  for i in $(seq 3 5001); do printf ', {"from": [%d, "rgba"], "to": [%d, "uv"]}' "$((i + 1))" "$i"; done
  printf ']}'
} >"$m/chain.json"
row deep-chain 1 "chain.json: node 5002 \(sample\) port map: required input is not connected" -- "$relief" validate "$m/chain.json"
{
  printf '{"format": 2, "nodes": [{"id": 1, "type": "output"}'
  for i in $(seq 2 20001); do printf ', {"id": %d, "type": "texcoord"}' "$i"; done
  printf '], "links": []}'
} >"$m/wide.json"
row huge-graph 1 "wide.json: nodes: 20001 nodes; materials are limited to 10000" -- "$relief" validate "$m/wide.json"
head -c 17000000 /dev/zero | tr '\0' ' ' >"$m/enormous.json"
row enormous-file 1 "enormous.json: the file is 17000000 bytes; materials are limited to 16777216" -- "$relief" validate "$m/enormous.json"
row missing-file 3 "nosuch.json" -- "$relief" validate "$m/nosuch.json"
mkdir -p "$m/adir.json"
row material-is-a-folder 3 "adir.json: not a regular file" -- "$relief" validate "$m/adir.json"

# --- textures -------------------------------------------------------------------------------------
tex() {  # tex NAME FILE: the good material with its height map replaced by FILE
  local name="$1" file="$2"
  mkdir -p "$m/$name/textures"
  cp "$m"/textures/stones_normal.png "$m"/textures/stones_albedo.png "$m/$name/textures/"
  [ -n "$file" ] && cp -r "$file" "$m/$name/textures/stones_height.png"
  printf '%s' "$good" >"$m/$name/m.json"
  echo "$m/$name/m.json"
}
row missing-image 3 "m.json: node 1 \(texture\): parameter file: texture file .*stones_height.png not found" -- "$relief" validate "$(tex missing '')"
printf 'garbage, not a PNG' >"$m/garbage.bin"
row corrupt-image 3 "m.json: node 1 \(texture\): .*stones_height.png: not a readable image" -- "$relief" render "$(tex corrupt "$m/garbage.bin")" -o "$work/x.png"
head -c 300 "$m/textures/stones_height.png" >"$m/truncated.bin"
row truncated-image 3 "m.json: node 1 \(texture\): .*stones_height.png: .*(read error|Read error|not a readable image|truncated|end of file)" -- "$relief" render "$(tex truncated "$m/truncated.bin")" -o "$work/x.png"
row enormous-image 3 "m.json: node 1 \(texture\): .*stones_height.png: .*40000x40000.*limit" -- "$relief" render "$(tex enormous "$src/tests/bad_inputs/enormous_40000x40000.png")" -o "$work/x.png"
row enormous-side 3 "m.json: node 1 \(texture\): .*stones_height.png: .*100000x1.*limit" -- "$relief" render "$(tex wide "$src/tests/bad_inputs/wide_1x100000.png")" -o "$work/x.png"
row zero-size-image 3 "m.json: node 1 \(texture\): .*stones_height.png" -- "$relief" render "$(tex zero "$src/tests/bad_inputs/zero_size.png")" -o "$work/x.png"
row five-channels 3 "m.json: node 1 \(texture\): .*unsupported channel count 5" -- "$relief" render "$(tex five "$src/tests/bad_inputs/five_channels.exr")" -o "$work/x.png"
mkdir -p "$m/adir.png"
row image-is-a-folder 3 "m.json: node 1 \(texture\).*not found" -- "$relief" validate "$(tex folder "$m/adir.png")"

# --- untrusted paths ------------------------------------------------------------------------------
row absolute-texture-path 1 "abs.json: node 1 \(texture\): parameter file: the absolute path /etc/passwd is refused" -- "$relief" validate "$(mat abs "$(edit 'textures/stones_height.png' '/etc/passwd')")"
row texture-path-leaves-folder 1 "up.json: node 1 \(texture\): parameter file: the path ../../../../etc/passwd leaves the material's folder" -- "$relief" validate "$(mat up "$(edit 'textures/stones_height.png' '../../../../etc/passwd')")"
cp "$src"/assets/textures/stones_height.png "$work/outside.png"
row trusted-paths-flag 0 "valid" -- "$relief" --trust-paths validate "$(mat trusted "$(edit 'textures/stones_height.png' "$work/outside.png")")"
ln -s "$work" "$m/escape"
row symlink-out-of-folder 1 "link.json: node 1 \(texture\): parameter file: the path escape/outside.png leaves the material's folder" -- "$relief" validate "$(mat link "$(edit 'textures/stones_height.png' 'escape/outside.png')")"

echo "$passes rows passed, $fails failed"
[ "$fails" -eq 0 ]
