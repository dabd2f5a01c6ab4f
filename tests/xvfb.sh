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
