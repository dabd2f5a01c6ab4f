#!/usr/bin/env python3
"""Writes the catalogue materials in assets/materials/ (the canonical form `relief` saves: run the
material round-trip test after changing this). Each shows one family where it matters."""
import json
import pathlib

OUT = pathlib.Path(__file__).resolve().parent.parent / "materials"

# (file, name, height map, stage, stage params, normal stage, colour map)
CATALOGUE = [
    ("smooth_parallax", "Smooth hills: Kaneko parallax (1 fetch) is enough here", "smooth", "parallax",
     {"depth": 0.05, "reference_plane": 0.5}, "normal_map", None),
    ("smooth_offset_limited", "Smooth hills: offset-limited parallax stays put at grazing angles", "smooth",
     "parallax_offset_limited", {"depth": 0.05, "reference_plane": 0.5}, "normal_map", None),
    ("stones_iterative", "Cobblestones: iterative parallax (slope, 4 iterations)", "stones", "parallax_iterative",
     {"depth": 0.06, "iterations": 4}, "normal_map", "stones_albedo"),
    ("spikes_linear", "Thin spikes: linear search with 8 to 16 steps misses them", "spikes", "linear",
     {"depth": 0.08, "min_steps": 8, "max_steps": 16}, "normal_from_height", None),
    ("spikes_relief", "Thin spikes: relief mapping (linear 32 + binary 6) with soft self-shadowing", "spikes",
     "relief", {"depth": 0.08, "min_steps": 16, "max_steps": 48, "refine_steps": 6, "self_shadow": "soft"},
     "normal_from_height", None),
    ("steps_binary", "Sharp steps: binary search alone lands on hidden layers", "steps", "binary",
     {"depth": 0.08, "refine_steps": 8}, "normal_from_height", None),
    ("steps_secant", "Sharp steps: secant search alone, same failure", "steps", "secant",
     {"depth": 0.08, "refine_steps": 5}, "normal_from_height", None),
    ("steps_pom", "Sharp steps: parallax occlusion mapping with hard self-shadowing and depth offset", "steps", "pom",
     {"depth": 0.08, "min_steps": 16, "max_steps": 64, "self_shadow": "hard", "depth_offset": True},
     "normal_from_height", None),
    ("spikes_pyramidal", "Thin spikes: pyramidal tracing over a max pyramid, exact against the bilinear surface",
     "spikes", "pyramidal", {"depth": 0.08, "self_shadow": "soft"}, "normal_from_height", None),
    ("steps_pyramidal", "Sharp steps: pyramidal tracing, exact, with hard self-shadowing", "steps", "pyramidal",
     {"depth": 0.08, "self_shadow": "hard"}, "normal_from_height", None),
    ("stones_sphere", "Cobblestones: sphere tracing through a 3D distance texture (32 slices)", "stones", "sphere",
     {"depth": 0.06, "slices": 32}, "normal_map", "stones_albedo"),
    ("noise_cone", "Fractal noise: cone step mapping with cones baked against the bilinear surface", "noise", "cone",
     {"depth": 0.06, "self_shadow": "soft"}, "normal_map", None),
    ("noise_slope", "Fractal noise: parallax with slope information", "noise", "parallax_slope", {"depth": 0.05},
     "normal_map", None),
    ("stones_vertex", "Cobblestones: vertex displacement of a dense mesh, the silhouette-correct reference", "stones",
     "vertex", {"depth": 0.06, "resolution": 256}, "normal_map", "stones_albedo"),
]


def material(name, height, stage, params, normal, colour):
    nodes, links = [], []

    def node(nid, ntype, x, y, p=None, label=None):
        n = {"id": nid, "type": ntype}
        if label:
            n["label"] = label
        n["pos"] = [float(x), float(y)]
        if p:
            n["params"] = p
        nodes.append(n)

    def link(a, ap, b, bp):
        links.append({"from": [a, ap], "to": [b, bp]})

    node(1, "texture", 40, 40, {"file": f"../textures/{height}_height.png"}, "height map")
    node(2, "height", 260, 40)
    node(3, stage, 480, 120, params)
    link(1, "tex", 2, "map")
    link(2, "field", 3, "field")
    if normal == "normal_map":
        node(4, "texture", 40, 200, {"file": f"../textures/{height}_normal.png"}, "normal map")
        node(5, "normal_map", 700, 200)
        link(4, "tex", 5, "map")
        link(3, "uv", 5, "uv")
    else:
        node(5, "normal_from_height", 700, 200, {"depth": params["depth"]})
        link(2, "field", 5, "field")
        link(3, "uv", 5, "uv")
    shade = {"specular": 0.2, "shininess": 24.0}
    if colour:
        node(6, "texture", 40, 360, {"file": f"../textures/{colour}.png"}, "colour map")
        node(7, "sample", 700, 360)
        link(6, "tex", 7, "map")
        link(3, "uv", 7, "uv")
    else:
        shade["base_color"] = [0.72, 0.66, 0.58]
    node(8, "shade", 920, 260, shade)
    node(9, "output", 1140, 260)
    if colour:
        link(7, "rgb", 8, "albedo")
    link(5, "normal", 8, "normal")
    if params.get("self_shadow"):
        link(3, "shadow", 8, "shadow")
    link(8, "color", 9, "color")
    return {"format": 2, "name": name, "nodes": nodes, "links": links}


# Parameter order must follow the registry's (the canonical form): depth, reference_plane, stage params, options.
ORDER = ["file", "wrap", "depth", "reference_plane", "iterations", "min_steps", "max_steps", "refine_steps",
         "slices", "max_iterations", "resolution",
         "tolerance", "self_shadow", "shadow_steps", "shadow_softness", "depth_offset", "silhouette_clip",
         "lod_fade", "base_color", "ambient", "specular", "shininess"]


def ordered(obj):
    if isinstance(obj, dict):
        keys = list(obj.keys())
        if all(k in ORDER for k in keys):
            keys.sort(key=ORDER.index)
        return {k: ordered(obj[k]) for k in keys}
    if isinstance(obj, list):
        return [ordered(v) for v in obj]
    return obj


for fname, name, height, stage, params, normal, colour in CATALOGUE:
    m = ordered(material(name, height, stage, params, normal, colour))
    (OUT / f"{fname}.json").write_text(json.dumps(m, indent=2) + "\n")
    print(f"wrote {OUT / fname}.json")
