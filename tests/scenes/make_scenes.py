#!/usr/bin/env python3
"""Writes glTF 2.0 test scenes with plain Python (no Relief code, no glTF library): the loader's tests read files
another writer made. Usage: make_scenes.py OUTDIR [--triangles N]

Good scenes (y up, as glTF):
  room.gltf       external buffer room.bin: a floor seen from eye height, two walls, a sphere (uv seam, poles), a
                  mirrored-uv panel (a mirror seam through shared vertices), a box scaled non-uniformly; nested node
                  transforms (matrix and TRS); three perspective cameras ("eye", "overview" with an aspect ratio,
                  "grazing"); no tangents and no normals on the box (flat normals)
  room_embedded.gltf  the same with the buffer as a data: URI
  room.glb        the same as one binary file
  tangents.gltf   the room's meshes with tangents written (the sphere's analytic frame), one strip primitive and the
                  panel placed again by a mirroring node (scale -1 along x)
  blobs.glb       two lumpy tori with irregular triangulations and warped uvs, one with u mirrored over half its ring
  big.glb         a grid of about N triangles (default 100000), for the load-time check
Bad scenes (each names what is wrong in its file name):
  bad_missing_buffer.gltf, bad_lines.gltf, bad_no_uv.gltf, bad_huge_count.gltf, bad_nan_position.gltf,
  bad_index_range.gltf, bad_cycle.gltf, bad_not_gltf.gltf, bad_short_buffer.gltf
"""
import base64
import json
import math
import os
import struct
import sys


def norm(v):
    l = math.sqrt(sum(c * c for c in v))
    return [c / l for c in v] if l > 0 else v


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


class Writer:
    def __init__(self):
        self.bin = bytearray()
        self.views, self.accessors, self.meshes = [], [], []

    def _view(self, data, target=None):
        while len(self.bin) % 4:
            self.bin.append(0)
        v = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if target:
            v["target"] = target
        self.bin += data
        self.views.append(v)
        return len(self.views) - 1

    def accessor(self, values, comps, kind="f", count=None, view=True, extra=None):
        typ = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4"}[comps]
        if kind == "f":
            data = struct.pack("<%df" % len(values), *values)
            ctype = 5126
        else:
            data = struct.pack("<%dI" % len(values), *values)
            ctype = 5125
        a = {"componentType": ctype, "count": count if count is not None else len(values) // comps, "type": typ}
        if view:
            a["bufferView"] = self._view(data, 34963 if kind == "i" else 34962)
        if kind == "f" and comps == 3 and values:
            a["min"] = [min(values[i::3]) for i in range(3)]
            a["max"] = [max(values[i::3]) for i in range(3)]
        if extra:
            a.update(extra)
        self.accessors.append(a)
        return len(self.accessors) - 1

    def mesh(self, name, prims):
        self.meshes.append({"name": name, "primitives": prims})
        return len(self.meshes) - 1

    def primitive(self, pos, uv, idx, nrm=None, tan=None, mode=None):
        attrs = {"POSITION": self.accessor(pos, 3)}
        if nrm is not None:
            attrs["NORMAL"] = self.accessor(nrm, 3)
        if uv is not None:
            attrs["TEXCOORD_0"] = self.accessor(uv, 2)
        if tan is not None:
            attrs["TANGENT"] = self.accessor(tan, 4)
        p = {"attributes": attrs, "indices": self.accessor(idx, 1, "i")}
        if mode is not None:
            p["mode"] = mode
        return p


def grid(nu, nv, place, uvmap, flip=False):
    """A grid of (nu x nv) cells; place(s, t) -> (position, normal), uvmap(s, t) -> uv with s, t in [0, 1]."""
    pos, nrm, uv, idx = [], [], [], []
    for j in range(nv + 1):
        for i in range(nu + 1):
            s, t = i / nu, j / nv
            p, n = place(s, t)
            pos += p
            nrm += n
            uv += uvmap(s, t)
    for j in range(nv):
        for i in range(nu):
            a = j * (nu + 1) + i
            b, c, d = a + 1, a + nu + 1, a + nu + 2
            # counter-clockwise seen from the normal's side when d(place)/ds x d(place)/dt points along it
            idx += [a, d, b, a, c, d] if flip else [a, b, d, a, d, c]
    return pos, nrm, uv, idx


def floor_mesh():
    # y = 0, normal +y; s along +x, t along -z: u = 4 s, v (glTF, down the image) = 4 (1 - t).
    return grid(8, 8, lambda s, t: ([(s - 0.5) * 10, 0.0, (0.5 - t) * 10], [0, 1, 0]),
                lambda s, t: [4 * s, 4 * (1 - t)])


def wall_mesh():
    # A wall in z = 0 facing +z, 10 wide and 3 high; s along +x, t up.
    return grid(8, 3, lambda s, t: ([(s - 0.5) * 10, t * 3, 0.0], [0, 0, 1]), lambda s, t: [3 * s, 1 - t])


def mirrored_panel():
    # A 2 x 2 panel facing +z whose u runs 0 -> 1 -> 0 across it: its right half is mirrored (MikkTSpace w = -1 on one
    # side of the shared middle column, whose vertices are shared by both halves).
    return grid(4, 2, lambda s, t: ([(s - 0.5) * 2, t * 2, 0.0], [0, 0, 1]), lambda s, t: [1 - abs(2 * s - 1), 1 - t])


def sphere_mesh(seg=32, rings=16):
    # u around +y (toward +x on the +z side: the image reads upright from outside), v (glTF) from the north pole down:
    # the seam at u = 0 / 1 has its vertices twice, and each pole a row of vertices at one point.
    def place(s, t):
        th, ph = t * math.pi, s * 2 * math.pi
        n = [math.sin(th) * math.sin(ph), math.cos(th), math.sin(th) * math.cos(ph)]
        return n, n
    return grid(seg, rings, place, lambda s, t: [s, t], flip=True)


def sphere_tangents(pos):
    tan = []
    for i in range(0, len(pos), 3):
        x, y, z = pos[i:i + 3]
        t = norm([z, 0.0, -x]) if abs(x) + abs(z) > 1e-6 else [1.0, 0.0, 0.0]
        tan += t + [1.0]
    return tan


def blob_mesh(seg=48, sides=24, mirror=False):
    """A lumpy torus (smooth normals from its own surface) with an irregular triangulation (each cell split along a
    pseudo-random diagonal) and a warped uv; with `mirror`, u is mirrored over half the ring, so a mirror seam runs
    through shared vertices on a curved surface."""
    def surf(s, t):
        a, b = s * 2 * math.pi, t * 2 * math.pi
        r = 0.4 * (1 + 0.15 * math.sin(3 * a + 2 * b) + 0.08 * math.cos(5 * b - a))
        R = 1.0 + 0.1 * math.sin(2 * a)
        return [(R + r * math.cos(b)) * math.cos(a), r * math.sin(b), (R + r * math.cos(b)) * math.sin(a)]
    pos, nrm, uv, idx = [], [], [], []
    for j in range(sides + 1):
        for i in range(seg + 1):
            s, t = i / seg, j / sides
            p = surf(s, t)
            e = 1e-4
            ds = sub(surf(s + e, t), surf(s - e, t))
            dt = sub(surf(s, t + e), surf(s, t - e))
            n = norm(cross(dt, ds))
            pos += p
            nrm += n
            u = 3 * s + 0.05 * math.sin(2 * math.pi * t)
            if mirror:
                u = 1.5 - abs(3 * s - 1.5)
            uv += [u, t * (1 + 0.2 * s)]
    for j in range(sides):
        for i in range(seg):
            a = j * (seg + 1) + i
            b, c, d = a + 1, a + seg + 1, a + seg + 2
            if (i * 7 + j * 13) % 3 == 0:
                idx += [a, c, b, b, c, d]
            else:
                idx += [a, c, d, a, d, b]
    return pos, nrm, uv, idx


def box_flat():
    # Unindexed-style box without normals: 6 faces of 2 triangles, each face its own vertices; uv 0..1 per face.
    pos, uv, idx = [], [], []
    faces = [([0, 0, 1], [1, 0, 0], [0, 1, 0]), ([0, 0, -1], [-1, 0, 0], [0, 1, 0]), ([1, 0, 0], [0, 0, -1], [0, 1, 0]),
             ([-1, 0, 0], [0, 0, 1], [0, 1, 0]), ([0, 1, 0], [1, 0, 0], [0, 0, -1]), ([0, -1, 0], [1, 0, 0], [0, 0, 1])]
    for n, u, v in faces:
        base = len(pos) // 3
        for s, t in [(0, 0), (1, 0), (1, 1), (0, 1)]:
            pos += [0.5 * (n[k] + u[k] * (2 * s - 1) + v[k] * (2 * t - 1)) for k in range(3)]
            uv += [s, 1 - t]
        idx += [base, base + 1, base + 2, base, base + 2, base + 3]
    return pos, uv, idx


def look_at_matrix(eye, target):
    f = norm(sub(target, eye))
    z = [-c for c in f]
    x = norm(cross([0, 1, 0], z))
    y = cross(z, x)
    return x + [0] + y + [0] + z + [0] + list(eye) + [1]  # column-major


def quat_from_matrix(m):
    # m column-major 4x4; rotation part r[row][col]
    r = [[m[c * 4 + rr] for c in range(3)] for rr in range(3)]
    tr = r[0][0] + r[1][1] + r[2][2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        w, x, y, z = 0.25 * s, (r[2][1] - r[1][2]) / s, (r[0][2] - r[2][0]) / s, (r[1][0] - r[0][1]) / s
    elif r[0][0] > r[1][1] and r[0][0] > r[2][2]:
        s = math.sqrt(1.0 + r[0][0] - r[1][1] - r[2][2]) * 2
        w, x, y, z = (r[2][1] - r[1][2]) / s, 0.25 * s, (r[0][1] + r[1][0]) / s, (r[0][2] + r[2][0]) / s
    elif r[1][1] > r[2][2]:
        s = math.sqrt(1.0 + r[1][1] - r[0][0] - r[2][2]) * 2
        w, x, y, z = (r[0][2] - r[2][0]) / s, (r[0][1] + r[1][0]) / s, 0.25 * s, (r[1][2] + r[2][1]) / s
    else:
        s = math.sqrt(1.0 + r[2][2] - r[0][0] - r[1][1]) * 2
        w, x, y, z = (r[1][0] - r[0][1]) / s, (r[0][2] + r[2][0]) / s, (r[1][2] + r[2][1]) / s, 0.25 * s
    return [x, y, z, w]


def room(with_tangents=False):
    w = Writer()
    fp, fn, fu, fi = floor_mesh()
    floor = w.mesh("floor", [w.primitive(fp, fu, fi, fn)])
    wp, wn, wu, wi = wall_mesh()
    wall = w.mesh("wall", [w.primitive(wp, wu, wi, wn)])
    mp, mn, mu, mi = mirrored_panel()
    panel = w.mesh("mirrored_panel", [w.primitive(mp, mu, mi, mn)])
    sp, sn, su, si = sphere_mesh()
    sphere = w.mesh("sphere", [w.primitive(sp, su, si, sn, sphere_tangents(sp) if with_tangents else None)])
    bp, bu, bi = box_flat()
    box = w.mesh("box", [w.primitive(bp, bu, bi)])
    nodes = [
        {"name": "room", "children": [1, 2, 3, 4, 7, 8, 9]},
        {"name": "floor", "mesh": floor},
        {"name": "back_wall", "mesh": wall, "translation": [0, 0, -5]},
        # the left wall: the same mesh turned to face +x (a second draw of one mesh)
        {"name": "left_wall", "mesh": wall, "translation": [-5, 0, 0], "rotation": quat_from_matrix(
            [0, 0, -1, 0, 0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1])},
        {"name": "props", "translation": [0.5, 0, -1.5], "rotation": [0, math.sin(0.3), 0, math.cos(0.3)],
         "children": [5, 6]},
        {"name": "ball", "mesh": sphere, "translation": [0, 1.0, 0], "scale": [0.9, 0.9, 0.9]},
        {"name": "crate", "mesh": box, "matrix": [1.2, 0, 0, 0, 0, 0.6, 0, 0, 0, 0, 1.0, 0, -2.2, 0.3, 0.8, 1]},
        {"name": "panel", "mesh": panel, "translation": [2.5, 0.2, -4.9]},
        {"name": "eye", "camera": 0, "matrix": look_at_matrix([0.3, 1.7, 4.0], [0.0, 0.8, -2.0])},
        {"name": "overview", "camera": 1, "translation": [4.0, 6.0, 6.0],
         "rotation": quat_from_matrix(look_at_matrix([4.0, 6.0, 6.0], [0.0, 0.0, -1.0]))},
    ]
    nodes.append({"name": "grazing", "camera": 2, "matrix": look_at_matrix([-1.0, 0.35, 4.5], [0.5, 0.1, -3.0])})
    nodes[0]["children"].append(10)
    cameras = [
        {"name": "eye", "type": "perspective", "perspective": {"yfov": 0.9, "znear": 0.05, "zfar": 100}},
        {"name": "overview", "type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "aspectRatio": 16 / 9}},
        {"name": "grazing", "type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.05, "zfar": 50}},
    ]
    doc = {"asset": {"version": "2.0", "generator": "Relief tests/scenes/make_scenes.py"}, "scene": 0,
           "scenes": [{"nodes": [0]}], "nodes": nodes, "meshes": w.meshes, "cameras": cameras,
           "accessors": w.accessors, "bufferViews": w.views}
    return doc, w.bin


def write_gltf(path, doc, data, embed=False):
    doc = json.loads(json.dumps(doc))
    if embed:
        doc["buffers"] = [{"byteLength": len(data),
                           "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(data)).decode()}]
    else:
        binname = os.path.splitext(os.path.basename(path))[0] + ".bin"
        doc["buffers"] = [{"byteLength": len(data), "uri": binname}]
        with open(os.path.join(os.path.dirname(path), binname), "wb") as f:
            f.write(data)
    with open(path, "w") as f:
        json.dump(doc, f, indent=1)


def write_glb(path, doc, data):
    doc = json.loads(json.dumps(doc))
    doc["buffers"] = [{"byteLength": len(data)}]
    js = json.dumps(doc).encode()
    js += b" " * ((4 - len(js) % 4) % 4)
    data = bytes(data) + b"\0" * ((4 - len(data) % 4) % 4)
    total = 12 + 8 + len(js) + 8 + len(data)
    with open(path, "wb") as f:
        f.write(struct.pack("<III", 0x46546C67, 2, total))
        f.write(struct.pack("<II", len(js), 0x4E4F534A) + js)
        f.write(struct.pack("<II", len(data), 0x004E4942) + data)


def big(n):
    side = max(1, int(math.sqrt(n / 2)))
    w = Writer()
    p, nn, u, i = grid(side, side, lambda s, t: ([(s - 0.5) * 10, 0.0, (0.5 - t) * 10], [0, 1, 0]), lambda s, t: [4 * s, 4 * (1 - t)])
    m = w.mesh("big_grid", [w.primitive(p, u, i, nn)])
    doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"name": "grid", "mesh": m}],
           "meshes": w.meshes, "accessors": w.accessors, "bufferViews": w.views}
    return doc, w.bin


def small(mutate):
    """One floor mesh with `mutate(doc, writer_bin)` applied: the bad scenes."""
    w = Writer()
    fp, fn, fu, fi = floor_mesh()
    m = w.mesh("floor", [w.primitive(fp, fu, fi, fn)])
    doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"name": "floor", "mesh": m}],
           "meshes": w.meshes, "accessors": w.accessors, "bufferViews": w.views}
    data = bytearray(w.bin)
    mutate(doc, data)
    return doc, data


def main():
    out = sys.argv[1]
    n = 100000
    if "--triangles" in sys.argv:
        n = int(sys.argv[sys.argv.index("--triangles") + 1])
    os.makedirs(out, exist_ok=True)
    doc, data = room()
    write_gltf(os.path.join(out, "room.gltf"), doc, data)
    write_gltf(os.path.join(out, "room_embedded.gltf"), doc, data, embed=True)
    write_glb(os.path.join(out, "room.glb"), doc, data)
    doc, data = room(with_tangents=True)
    # the floor again as a triangle strip (one row of cells)
    w = Writer()
    w.bin, w.views, w.accessors = bytearray(data), doc["bufferViews"], doc["accessors"]
    strip_pos = [0, 0, -1, 0, 0, 0, 1, 0, -1, 1, 0, 0, 2, 0, -1, 2, 0, 0]  # wound to face +y
    strip = w.primitive(strip_pos, [0, 0, 0, 1, 0.5, 0, 0.5, 1, 1, 0, 1, 1], [0, 1, 2, 3, 4, 5],
                        [0, 1, 0] * 6, None, mode=5)
    doc["meshes"][0]["primitives"].append(strip)
    # the mirrored panel placed a second time through a mirroring node (scale -1 along x)
    doc["nodes"].append({"name": "panel_mirrored", "mesh": 2, "translation": [-2.5, 0.2, -4.9], "scale": [-1, 1, 1]})
    doc["nodes"][0]["children"].append(len(doc["nodes"]) - 1)
    write_gltf(os.path.join(out, "tangents.gltf"), doc, w.bin)
    w = Writer()
    meshes = []
    for name, mirror in (("blob", False), ("blob_mirrored", True)):
        p, nn, u, i = blob_mesh(mirror=mirror)
        meshes.append(w.mesh(name, [w.primitive(p, u, i, nn)]))
    doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1]}],
           "nodes": [{"name": "blob", "mesh": meshes[0]}, {"name": "blob_mirrored", "mesh": meshes[1], "translation": [3, 0, 0]}],
           "meshes": w.meshes, "accessors": w.accessors, "bufferViews": w.views}
    write_glb(os.path.join(out, "blobs.glb"), doc, w.bin)
    doc, data = big(n)
    write_glb(os.path.join(out, "big.glb"), doc, data)

    def missing_buffer(doc, data):
        doc["buffers"] = [{"byteLength": len(data), "uri": "nowhere.bin"}]

    def lines(doc, data):
        doc["meshes"][0]["primitives"][0]["mode"] = 1

    def no_uv(doc, data):
        del doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"]

    def huge(doc, data):
        doc["accessors"][0]["count"] = 3000000000

    def nan(doc, data):
        struct.pack_into("<f", data, doc["bufferViews"][doc["accessors"][0]["bufferView"]]["byteOffset"] + 4 * 7, float("nan"))

    def index_range(doc, data):
        iv = doc["bufferViews"][doc["accessors"][3]["bufferView"]]
        struct.pack_into("<I", data, iv["byteOffset"] + 4 * 5, 4000)

    def cycle(doc, data):
        doc["nodes"].append({"name": "loop", "children": [0]})
        doc["nodes"][0]["children"] = [1]

    def short(doc, data):
        del data[len(data) // 2:]

    bad = {"missing_buffer": missing_buffer, "lines": lines, "no_uv": no_uv, "huge_count": huge, "nan_position": nan,
           "index_range": index_range, "cycle": cycle, "short_buffer": short}
    for name, fn in bad.items():
        doc, data = small(fn)
        if name == "missing_buffer":
            with open(os.path.join(out, "bad_missing_buffer.gltf"), "w") as f:
                json.dump(doc, f)
            continue
        if name == "short_buffer":
            # the buffer says its full length; the data is half of it
            d = json.loads(json.dumps(doc))
            full = sum(v["byteLength"] for v in d["bufferViews"]) + 64
            d["buffers"] = [{"byteLength": full,
                             "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(data)).decode()}]
            with open(os.path.join(out, "bad_short_buffer.gltf"), "w") as f:
                json.dump(d, f)
            continue
        write_gltf(os.path.join(out, "bad_%s.gltf" % name), doc, data, embed=True)
    with open(os.path.join(out, "bad_not_gltf.gltf"), "w") as f:
        f.write("{ this is not json")


if __name__ == "__main__":
    main()
