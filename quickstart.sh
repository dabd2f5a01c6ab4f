#!/usr/bin/env bash
# Relief's quick start. On a fresh Debian 12 machine, as root (or with sudo):
#   ./quickstart.sh        install what is missing, build, render the default material and export its shaders,
#                          then open relief-editor on it when a display is present
#   ./quickstart.sh test   install what is missing, build, run the whole test suite through ctest; then build it
#                          again with clang, AddressSanitizer and UndefinedBehaviorSanitizer and run it there,
#                          with each fuzzer for RELIEF_FUZZ_SECONDS (default 60). RELIEF_SKIP_SANITIZE=1 skips that.
# Both are idempotent: a second run installs nothing and rebuilds only what changed.
set -euo pipefail
cd "$(dirname "$0")"
mode="${1:-main}"
case "$mode" in main|test) ;; *) echo "usage: $0 [test]" >&2; exit 2 ;; esac

packages=(build-essential cmake pkg-config
  libglfw3-dev libglm-dev libopenimageio-dev glslang-dev glslang-tools libimgui-dev nlohmann-json3-dev
  libegl-dev libgl-dev libgtest-dev xvfb xdotool libegl-mesa0 libgl1-mesa-dri gnuplot-nox fonts-dejavu-core
  clang libclang-rt-14-dev
  spirv-tools spirv-cross libspirv-cross-c-shared-dev python3-jsonschema chromium
  libvulkan-dev mesa-vulkan-drivers libtinygltf-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "quickstart: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# three.js for the export's three.js target test (tests/threejs_test.sh), from npm into .node/ (ignored by git).
if [ ! -f .node/node_modules/three/build/three.module.js ]; then
  if ! command -v npm >/dev/null; then
    sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends npm >/dev/null
  fi
  echo "quickstart: installing three@0.187.0 from npm into .node/"
  mkdir -p .node
  npm install --prefix .node --no-audit --no-fund --silent three@0.187.0 >/dev/null
fi
# The scene test's references (tests/scene_test.sh): the reference MikkTSpace (WebAssembly) and Khronos's glTF validator.
if [ ! -f .node/node_modules/mikktspace/package.json ] || [ ! -f .node/node_modules/gltf-validator/package.json ]; then
  echo "quickstart: installing mikktspace@1.1.1 and gltf-validator@2.0.0-dev.3.10 from npm into .node/"
  mkdir -p .node
  npm install --prefix .node --no-audit --no-fund --silent mikktspace@1.1.1 gltf-validator@2.0.0-dev.3.10 >/dev/null
fi

jobs="$(nproc 2>/dev/null || echo 2)"
[ -f build/CMakeCache.txt ] || cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
if ! cmake --build build -j"$jobs" >build/build.log 2>&1; then
  cat build/build.log >&2
  echo "quickstart: build failed (log above, also in build/build.log)" >&2
  exit 1
fi

if [ "$mode" = test ]; then
  ctest --test-dir build --output-on-failure -j"$jobs"
  [ -n "${RELIEF_SKIP_SANITIZE:-}" ] && exit 0
  # The same suite under the sanitizers (clang), plus the fuzzers for a bounded time each (docs/ROBUSTNESS.md).
  # Leak checking is off for the suite (Mesa keeps allocations until exit) and on for the fuzzers. The benchmark
  # and the real-input editor test (timed by its X events) run in the main suite only; so does the package test.
  [ -f build-san/CMakeCache.txt ] || CC=clang CXX=clang++ cmake -S . -B build-san -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DRELIEF_SANITIZE=ON -DRELIEF_FUZZ=ON -DRELIEF_BUILD_ASSET_GENERATOR=OFF \
    -DRELIEF_FUZZ_SECONDS="${RELIEF_FUZZ_SECONDS:-60}" >/dev/null
  if ! cmake --build build-san -j"$jobs" >build-san/build.log 2>&1; then
    cat build-san/build.log >&2
    echo "quickstart: the sanitizer build failed (log above, also in build-san/build.log)" >&2
    exit 1
  fi
  echo "quickstart: the suite again under AddressSanitizer and UndefinedBehaviorSanitizer, and the fuzzers"
  ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1 RELIEF_TEST_LIGHT=1 exec ctest --test-dir build-san --output-on-failure \
    -j"$jobs" -E '^(bench_quick|editor_input|editor_scene)$'
fi

mkdir -p out
./build/runtime/relief render -o out/default.png
./build/runtime/relief export -o out/default-shaders --target all | sed 's/^/  /'
echo "quickstart: the render is out/default.png; the export package (shaders, textures, manifest) is out/default-shaders/"
# With a display, open the editor on the default material (RELIEF_NO_EDITOR=1 skips it).
if [ -n "${DISPLAY:-}" ] && [ -z "${RELIEF_NO_EDITOR:-}" ]; then
  echo "quickstart: opening relief-editor on the default material"
  exec ./build/editor/relief-editor
fi
