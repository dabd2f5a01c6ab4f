#!/usr/bin/env bash
# The core's parts and the directions they may include each other in (docs/ARCHITECTURE.md, "The parts"). Every
# `#include "core/PART/..."` in runtime/ and editor/ is checked against the table; a new back edge fails here,
# naming the file, the line and the rule it breaks.
set -uo pipefail
src="${1:?usage: layers_test.sh SOURCE_DIR}"
cd "$src"
# part -> the core parts it may include (itself always)
declare -A allowed=(
  [util]=""
  [model]="util"
  [stages]="model util"
  [codegen]="stages model util"
  [truth]="model util"
  [geometry]="util"
  [edit]="model util"
)
parts="${!allowed[*]}"
fail=0
checked=0
for f in $(git ls-files --cached --others --exclude-standard 'runtime/*.cpp' 'runtime/*.hpp' 'editor/*.cpp' 'editor/*.hpp' 2>/dev/null || find runtime editor -name '*.[ch]pp'); do
  case "$f" in
    runtime/core/*/*) from=$(echo "$f" | cut -d/ -f3) ;;
    runtime/core/*) echo "FAIL: $f: a core file outside the parts ($parts)"; fail=1; continue ;;
    editor/*) from=editor ;;
    *) from=runtime ;;
  esac
  while IFS=: read -r line inc; do
    part=$(echo "$inc" | sed -n 's|.*#include "core/\([a-z_]*\)/.*|\1|p')
    [ -n "$part" ] || { echo "FAIL: $f:$line: $inc names no part of the core"; fail=1; continue; }
    checked=$((checked + 1))
    if [ -z "${allowed[$part]+x}" ]; then echo "FAIL: $f:$line: core/$part is not a part of the core ($parts)"; fail=1; continue; fi
    case "$from" in
      editor) ;;  # the editor may use every part
      runtime)    # the libraries and tools outside the core: everything but the editor's document and watcher
        [ "$part" = edit ] && { echo "FAIL: $f:$line: only the editor uses core/edit/ ($inc)"; fail=1; } ;;
      *)
        [ "$part" = "$from" ] && continue
        case " ${allowed[$from]} " in
          *" $part "*) ;;
          *) echo "FAIL: $f:$line: core/$from may not include core/$part (it may include: ${allowed[$from]:-nothing else})"; fail=1 ;;
        esac ;;
    esac
  done < <(grep -n '#include "core/' "$f" | sed 's/^\([0-9]*\):/\1:/')
done
[ "$checked" -gt 100 ] || { echo "FAIL: only $checked core includes found: is $src the source tree?"; exit 1; }
[ "$fail" -eq 0 ] && echo "layers: $checked includes of the core's parts follow the allowed directions"
exit "$fail"
