#!/usr/bin/env bash
# Relief as a package, as an outside developer meets it: `cmake --install` into a scratch prefix; the embedding
# examples built out of tree against it with find_package(Relief) and run (the generated shader printed; a
# render into the program's own framebuffer); the installed `relief` run from another folder; the .deb made by
# cpack, checked with dpkg-deb, unpacked into a scratch root and run from there.
# Usage: package_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build="$1"; src="$2"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
export RELIEF_CACHE_DIR="$work/cache"

echo "== cmake --install into a scratch prefix"
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log" 2>&1 || { cat "$work/install.log"; fail "install"; }
for f in bin/relief bin/relief-editor share/relief/shaders/stages/pom.glsl share/relief/assets/materials/default.json \
         include/relief/core/codegen/codegen.hpp include/relief/gl/renderer.hpp lib/cmake/Relief/ReliefConfig.cmake \
         lib/cmake/Relief/ReliefConfigVersion.cmake share/doc/relief/EMBEDDING.md; do
  [ -e "$work/prefix/$f" ] || fail "the install lacks $f"
done

echo "== examples/embed built against it with find_package(Relief)"
cmake -S "$src/examples/embed" -B "$work/embed" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release \
  >"$work/embed.log" 2>&1 || { cat "$work/embed.log"; fail "configuring the example"; }
cmake --build "$work/embed" -j"$(nproc)" >>"$work/embed.log" 2>&1 || { cat "$work/embed.log"; fail "building the example"; }
mkdir -p "$work/elsewhere"
cd "$work/elsewhere"
out="$("$work/embed/relief-embed-print")" || fail "relief-embed-print failed"
grep -q '^#version 450 core' <<<"$out" || fail "relief-embed-print printed no GLSL 4.50 shader"
grep -q 'relief_pom_n' <<<"$out" || fail "the printed shader has no POM stage"
echo "  relief-embed-print: $(wc -l <<<"$out") lines of GLSL"
out="$("$work/embed/relief-embed-print" "$work/prefix/share/relief/assets/materials/steps_pyramidal.json")" ||
  fail "relief-embed-print on an installed material failed"
grep -q relief_pyramidal_n <<<"$out" || fail "relief-embed-print on an installed material"
render="$("$work/embed/relief-embed-render" "$work/prefix/share/relief/assets/materials/default.json" "$work/embed.ppm")" ||
  fail "relief-embed-render failed: $render"
echo "  $render"
[ -s "$work/embed.ppm" ] || fail "relief-embed-render wrote no image"

echo "== the installed relief, from another folder"
"$work/prefix/bin/relief" export -o exported --target all >/dev/null || fail "installed relief export"
for f in glsl450/material.frag gles300/material.vert spirv/material.frag.spv hlsl/material.frag.hlsl threejs/material.js material.json textures/stones_height.png; do
  [ -s "exported/$f" ] || fail "installed relief export wrote no $f"
done
"$work/prefix/bin/relief" render --size 160x120 -o r.png >/dev/null || fail "installed relief render"
methods="$("$work/prefix/bin/relief" --stages "$work/prefix/share/relief/examples/stages" methods)" ||
  fail "installed relief methods"
grep -q 'user stage: .*interval.glsl' <<<"$methods" || fail "the installed example stage"

echo "== cpack -G DEB"
cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/deb" >"$work/cpack.log" 2>&1 || { cat "$work/cpack.log"; fail "cpack"; }
deb="$(ls "$work"/deb/relief_*.deb)"
info="$(dpkg-deb -I "$deb")"
for dep in libglfw3 libopenimageio2.4 libstdc++6 libopengl0 'libegl-mesa0 | libegl-vendor'; do
  grep -q "Depends:.*$dep" <<<"$info" || fail "the package does not depend on $dep: $(grep Depends <<<"$info")"
done
echo "  $(grep -E 'Depends' <<<"$info" | sed 's/^ *//')"
files="$(dpkg-deb -c "$deb")"
for f in ./usr/bin/relief ./usr/bin/relief-editor ./usr/share/relief/shaders/stages/pom.glsl ./usr/lib/cmake/Relief/ReliefConfig.cmake; do
  grep -q " $f\$" <<<"$files" || fail "the package lacks $f"
done
dpkg -x "$deb" "$work/root"
"$work/root/usr/bin/relief" render --size 160x120 -o from-deb.png >/dev/null || fail "relief from the unpacked package"
[ -s from-deb.png ] || fail "relief from the unpacked package wrote no image"
if command -v lintian >/dev/null; then lintian --no-tag-display-limit "$deb" || true; fi
echo "package test passed ($(du -h "$deb" | cut -f1) package)"
