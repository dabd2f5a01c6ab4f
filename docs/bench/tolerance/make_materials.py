#!/usr/bin/env python3
"""The materials docs/bench/tolerance/run28.sh times: for each bench map (and the generated 256^2 and 4096^2 maps of
the size sweep, `sizeN`, which relief-gpu-bench makes itself), pyramidal at tolerance 0.5 px and 0 and POM with 32
and 64 steps, at depth 0.05, shaded as the bench shades. Usage: make_materials.py OUT_DIR (then carry OUT_DIR as
.gpu/t28 with the raw maps of `relief bench --write-raw .gpu/maps`)."""
import json, os, sys

out = sys.argv[1]
os.makedirs(out, exist_ok=True)
kinds = {"pyr05": ("pyramidal", {"tolerance_px": 0.5}), "pyr0": ("pyramidal", {}),
         "pom32": ("pom", {"min_steps": 8, "max_steps": 32}), "pom64": ("pom", {"min_steps": 16, "max_steps": 64})}
for m in ["spikes", "steps", "noise", "smooth", "npot", "texels", "walls", "size256", "size4096"]:
    for k, (stage, params) in kinds.items():
        g = {"format": 2, "name": f"{m} {k} (timing)",
             "nodes": [{"id": 1, "type": "texture", "label": "height map", "pos": [40, 40], "params": {"file": m + ".png"}},
                       {"id": 2, "type": "height", "pos": [260, 40]},
                       {"id": 3, "type": stage, "pos": [480, 120], "params": dict({"depth": 0.05}, **params)},
                       {"id": 5, "type": "normal_from_height", "pos": [700, 200], "params": {"depth": 0.05}},
                       {"id": 8, "type": "shade", "pos": [920, 260], "params": {"base_color": [0.72, 0.66, 0.58], "specular": 0.2, "shininess": 24.0}},
                       {"id": 9, "type": "output", "pos": [1140, 260]}],
             "links": [{"from": [1, "tex"], "to": [2, "map"]}, {"from": [2, "field"], "to": [3, "field"]},
                       {"from": [2, "field"], "to": [5, "field"]}, {"from": [3, "uv"], "to": [5, "uv"]},
                       {"from": [5, "normal"], "to": [8, "normal"]}, {"from": [8, "color"], "to": [9, "color"]}]}
        with open(os.path.join(out, f"{m}_{k}.json"), "w") as f:
            json.dump(g, f, indent=1)
