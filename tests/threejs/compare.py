#!/usr/bin/python3
"""Reads the page's output from Chromium's --dump-dom, decodes its PNG and compares it with `relief render`'s:
mean absolute difference under 1/255 away from the mesh's edges (pixels whose 3x3 neighbourhood holds the background
and the mesh in the reference). Usage: compare.py DOM.html REFERENCE.png OUT.png LABEL"""
import base64
import html
import json
import re
import struct
import sys
import zlib


def read_png(data):
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and ctype in (2, 6), f"8-bit RGB(A) expected, got depth {depth} type {ctype}"
            c = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw, stride = zlib.decompress(idat), w * c
    rows, prev = [], bytearray(stride)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - c] if i >= c else 0
            b, d = prev[i], prev[i - c] if i >= c else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - d
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - d)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else d)) & 255
        rows.append(line)
        prev = line
    return w, h, c, rows


dom, ref_path, out_path, label = sys.argv[1:5]
text = open(dom).read()
m = re.search(r'<pre id="out">(.*?)</pre>', text, re.S)
if not m:
    sys.exit(f"{label}: the page wrote nothing (Chromium's output: {text[:300]!r})")
result = json.loads(html.unescape(m.group(1)))
if not result.get("ok"):
    sys.exit(f"{label}: the page failed: {result.get('error')}")
png = base64.b64decode(result["png"].split(",", 1)[1])
open(out_path, "wb").write(png)
w, h, c, rows = read_png(png)
rw, rh, rc, ref = read_png(open(ref_path, "rb").read())
if (w, h) != (rw, rh):
    sys.exit(f"{label}: the page rendered {w}x{h}, the reference is {rw}x{rh}")
bg = tuple(ref[0][0:3])  # a corner: the background
inside = [[tuple(ref[y][x * rc:x * rc + 3]) != bg for x in range(w)] for y in range(h)]
total = counted = edge = over = 0
worst = 0
for y in range(h):
    for x in range(w):
        here = inside[y][x]
        if any(inside[min(max(y + dy, 0), h - 1)][min(max(x + dx, 0), w - 1)] != here for dy in (-1, 0, 1) for dx in (-1, 0, 1)):
            edge += 1
            continue
        d = sum(abs(rows[y][x * c + k] - ref[y][x * rc + k]) for k in range(3)) / 3
        total += d
        worst = max(worst, d)
        over += d > 8
        counted += 1
mean = total / max(counted, 1)
ok = mean < 1.0 and result.get("webgl2")
print(f"{label}: three.js on {result.get('renderer')} (WebGL2: {result.get('webgl2')}): mean |difference| {mean:.3f}/255 over "
      f"{counted} pixels ({edge} edge pixels left out), max {worst:.1f}/255, {over} over 8/255: {'matches' if ok else 'DIFFERS'}")
sys.exit(0 if ok else 1)
