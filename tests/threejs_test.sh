#!/usr/bin/env bash
# The three.js target as a web developer meets it: materials exported (the embedded default, a max pyramid, a
# distance volume, a cone map), served over HTTP beside npm's `three`, loaded by tests/threejs/index.html in headless
# Chromium (WebGL2 on SwiftShader) through the module's createMaterial/prepareGeometry/attach, and the canvas
# compared with `relief render`'s image (tests/threejs/compare.py).
# Usage: threejs_test.sh RELIEF NODE_MODULES SOURCE_DIR
set -u
relief="$1"; modules="$2"; src="$3"
chromium="$(command -v chromium || true)"
[ -n "$chromium" ] || { echo "FAIL: chromium is not installed (./quickstart.sh installs it)"; exit 1; }
[ -f "$modules/three/build/three.module.js" ] || { echo "FAIL: $modules has no three (./quickstart.sh installs it with npm)"; exit 1; }
work="$(mktemp -d)"
server=""
cleanup() { [ -n "$server" ] && kill "$server" 2>/dev/null; rm -rf "$work"; }
trap cleanup EXIT
export RELIEF_CACHE_DIR="$work/cache"
cp "$src/tests/threejs/index.html" "$work/"
ln -s "$(cd "$modules" && pwd)" "$work/node_modules"
port=$((20000 + RANDOM % 20000))
/usr/bin/python3 -m http.server "$port" --bind 127.0.0.1 --directory "$work" >"$work/server.log" 2>&1 &
server=$!
for _ in $(seq 50); do /usr/bin/python3 -c "import socket; socket.create_connection(('127.0.0.1', $port), 0.2)" 2>/dev/null && break; sleep 0.1; done
fails=0; passes=0
materials=(default "$src"/assets/materials/{steps_pyramidal,stones_sphere,noise_cone}.json)
[ -n "${RELIEF_TEST_LIGHT:-}" ] && materials=(default "$src/assets/materials/steps_pyramidal.json")
for m in "${materials[@]}"; do
  if [ "$m" = default ]; then name=default; args=(); else name="$(basename "$m" .json)"; args=("$m"); fi
  "$relief" export "${args[@]}" -o "$work/pkg-$name" --target threejs >/dev/null || { echo "FAIL export-$name"; fails=$((fails+1)); continue; }
  "$relief" render "${args[@]}" -o "$work/ref-$name.png" >/dev/null || { echo "FAIL render-$name"; fails=$((fails+1)); continue; }
  timeout 180 "$chromium" --headless=new --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader --ignore-gpu-blocklist \
    --disable-background-networking --disable-component-update --disable-sync --no-first-run --disable-quic \
    --user-data-dir="$work/profile-$name" --window-size=1024,768 --virtual-time-budget=120000 \
    --dump-dom "http://127.0.0.1:$port/index.html?pkg=pkg-$name" >"$work/dom-$name.html" 2>"$work/chromium-$name.log"
  if /usr/bin/python3 "$src/tests/threejs/compare.py" "$work/dom-$name.html" "$work/ref-$name.png" "$work/three-$name.png" "threejs-$name"; then
    passes=$((passes+1))
  else
    fails=$((fails+1)); tail -5 "$work/chromium-$name.log"
  fi
  [ -n "${RELIEF_THREEJS_KEEP:-}" ] && cp "$work/three-$name.png" "$work/ref-$name.png" "$RELIEF_THREEJS_KEEP/" 2>/dev/null
done
echo "threejs: $passes passed, $fails failed"
[ "$fails" -eq 0 ]
