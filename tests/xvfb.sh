# Sourced by the editor tests: a display of our own, the first free number in FIRST..LAST (separate ranges let
# the tests run side by side). Sets DISPLAY and xvfb_pid (the caller stops it); logs to $work/xvfb.log.
start_xvfb() {
  local first="$1" last="$2" n
  command -v Xvfb >/dev/null || { echo "FAIL: Xvfb is not installed (apt-get install xvfb)" >&2; return 1; }
  for n in $(seq "$first" "$last"); do
    [ -e "/tmp/.X$n-lock" ] || [ -e "/tmp/.X11-unix/X$n" ] && continue
    Xvfb ":$n" -screen 0 1600x900x24 -nolisten tcp >"$work/xvfb.log" 2>&1 &
    xvfb_pid=$!
    for _ in $(seq 100); do [ -e "/tmp/.X11-unix/X$n" ] && break; sleep 0.05; done
    if kill -0 "$xvfb_pid" 2>/dev/null && [ -e "/tmp/.X11-unix/X$n" ]; then export DISPLAY=":$n"; return 0; fi
    xvfb_pid=""
  done
  echo "FAIL: could not start Xvfb" >&2
  return 1
}

# For the editor tests driven like a user: $work, a folder removed at the end (kept with
# RELIEF_KEEP_EDITOR_TEST=1) with $editor_pid and the display stopped, and fail MESSAGE, which shows the end
# of $work/editor.log.
editor_test_work() {
  work="$(mktemp -d)"
  xvfb_pid=""; editor_pid=""
  trap editor_test_cleanup EXIT
  fail() { echo "FAIL: $*" >&2; [ -f "$work/editor.log" ] && tail -20 "$work/editor.log" >&2; exit 1; }
}
editor_test_cleanup() {
  [ -n "$editor_pid" ] && kill -9 "$editor_pid" 2>/dev/null
  [ -n "$xvfb_pid" ] && kill "$xvfb_pid" 2>/dev/null
  if [ -n "${RELIEF_KEEP_EDITOR_TEST:-}" ]; then echo "kept $work"; else rm -rf "$work"; fi
}

# Real input for the editor tests (xdotool): step NAME [SECONDS] waits and checks the editor still runs; key K...
# presses and releases each key; click X Y; type_path PATH into a path box (after the box has opened: the 1 s and
# 0.5 s waits are what a loaded CI machine needs); shot NAME takes the preview's screenshot (its button, docs/EDITOR.md
# geometry at 1600x900) into $work/NAME.png; differs A B fails when two shots are the same.
step() { sleep "${2:-0.8}"; kill -0 "$editor_pid" 2>/dev/null || fail "the editor ended after: $1"; echo "  ok: $1"; }
key() { for k in "$@"; do xdotool keydown "$k"; sleep 0.3; xdotool keyup "$k"; sleep 0.1; done; }
click() { xdotool mousemove "$1" "$2"; sleep 0.2; xdotool mousedown 1; sleep 0.2; xdotool mouseup 1; }
type_path() { sleep 1.0; key ctrl+a; xdotool type --delay 5 "$1"; sleep 0.5; key Return; }
shot() {
  click 1311 85; type_path "$work/$1.png"
  for _ in $(seq 50); do [ -s "$work/$1.png" ] && grep -q "screenshot $work/$1.png" "$work/editor.log" && break; sleep 0.2; done
  grep -q "screenshot $work/$1.png" "$work/editor.log" || fail "screenshot $1 was not written"
}
differs() { cmp -s "$work/$1.png" "$work/$2.png" && fail "$2 looks the same as $1"; echo "  ok: $2 differs from $1"; }
