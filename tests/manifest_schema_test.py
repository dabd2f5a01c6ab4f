#!/usr/bin/python3
"""The export manifest's schema is strict: a manifest `relief export` wrote validates, and each loosened copy of it (a
format that does not exist, a uniform whose value does not match its type, an attribute at another location, a scene
uniform without its reference key, a caster without its own section, ...) is rejected, at the field it loosened.
Usage: manifest_schema_test.py SCHEMA MANIFEST (a manifest with a displacement and a three-channel image)."""
import copy
import json
import sys

import jsonschema

schema = json.load(open(sys.argv[1]))
manifest = json.load(open(sys.argv[2]))
validator = jsonschema.Draft202012Validator(schema)


def errors(m):
    return sorted(validator.iter_errors(m), key=lambda e: list(e.path))


def first(items, pred, what):
    for x in items:
        if pred(x):
            return x
    sys.exit(f"manifest_schema_test: {sys.argv[2]} has no {what}")


cases = []  # (what, mutate(m), the field the error must name)


def case(what, field):
    def add(fn):
        cases.append((what, fn, field))
        return fn
    return add


@case("a format that does not exist (RGB9)", "gl_internal_format")
def _(m):
    first(m["samplers"], lambda s: "bits" in s["format"], "image sampler")["format"]["gl_internal_format"] = "RGB9"


@case("a 16-bit format for an 8-bit image", "gl_internal_format")
def _(m):
    s = first(m["samplers"], lambda s: s["format"].get("bits") == 8, "8-bit image")
    s["format"]["gl_internal_format"] = {1: "R16", 2: "RG16", 3: "RGB16", 4: "RGBA16"}[s["format"]["channels"]]


@case("a 16-bit GLES format (ES 3.0 has none)", "gles_internal_format")
def _(m):
    first(m["samplers"], lambda s: "bits" in s["format"], "image sampler")["format"]["gles_internal_format"] = "R16"


@case("a three-channel image without its pad value", "format")
def _(m):
    del first(m["samplers"], lambda s: s["format"]["channels"] == 3, "three-channel sampler")["format"]["pad_alpha"]


@case("a float uniform with a string value", "value")
def _(m):
    first(m["uniforms"], lambda u: u["type"] == "float", "float uniform")["value"] = "0.05"


@case("an int uniform with a fractional value", "value")
def _(m):
    u = next((u for u in m["uniforms"] if u["type"] == "int"), None)
    if u is None:  # no int uniform in this material: make one
        u = copy.deepcopy(m["uniforms"][0])
        u.update({"name": "u_n99_steps", "type": "int", "default": 8})
        m["uniforms"].append(u)
    u["value"] = 7.9


@case("a vec2 uniform with three numbers", "value")
def _(m):
    first(m["uniforms"], lambda u: u["type"] == "vec2", "vec2 uniform")["value"] = [1, 1, 1]


@case("an attribute at another location", "location")
def _(m):
    first(m["attributes"], lambda a: a["name"] == "a_uv", "a_uv attribute")["location"] = 7


@case("two attributes swapping locations", "location")
def _(m):
    a = first(m["attributes"], lambda a: a["name"] == "a_position", "a_position")
    b = first(m["attributes"], lambda a: a["name"] == "a_normal", "a_normal")
    a["location"], b["location"] = b["location"], a["location"]


@case("a scene uniform without the reference key of its value", "scene_uniforms")
def _(m):
    del m["scene_uniforms"][0]["reference"]


@case("a scene uniform pointing at another value", "reference")
def _(m):
    first(m["scene_uniforms"], lambda u: u["name"] == "u_view_proj", "u_view_proj")["reference"] = "model"


@case("a displacement without its shadow caster section", "displacement")
def _(m):
    del m["displacement"]["shadow_caster"]


@case("the caster's prose uniforms of version 2.0", "displacement")
def _(m):
    m["displacement"]["shadow_caster_uniforms"] = ["u_model", "u_view_proj (the light's)"]


@case("a caster sampler on a unit GL does not have", "gl_unit")
def _(m):
    m["displacement"]["shadow_caster"]["samplers"][0]["gl_unit"] = 99


@case("a shadow map of an unknown depth format", "depth_format")
def _(m):
    m["displacement"]["shadow_caster"]["reference"]["depth_format"] = "DEPTH16"


@case("a GL target without what its reference needs", "reference_needs")
def _(m):
    del first([t for t in m["targets"].values() if "language" in t and "glsl" in t.get("vertex", "")],
              lambda t: True, "GLSL target")["reference_needs"]


@case("a caster uniform pointing at another value", "reference")
def _(m):
    first(m["displacement"]["shadow_caster"]["uniforms"], lambda u: u["name"] == "u_view_proj", "u_view_proj")["reference"] = \
        "reference.camera.view_proj"


@case("a filter with an extra key", "filter")
def _(m):
    m["samplers"][0]["filter"]["anisotropy"] = 16


# Loosened in no way: what the export writes for other files must stay valid (an OpenEXR of half floats has
# bits 16 and goes up as R32F, like every EXR).
accepted = []


def half_exr(m):
    s = first(m["samplers"], lambda s: "bits" in s["format"], "image sampler")
    s["format"].update({"file": "openexr", "bits": 16, "channels": 1, "gl_internal_format": "R32F",
                        "gles_internal_format": "R32F", "swizzle": "rrr1"})
    s["format"].pop("pad_alpha", None)


accepted.append(("a half-float OpenEXR image", half_exr))

base = errors(manifest)
if base:
    for e in base:
        print(f"FAIL the manifest as written: {'/'.join(map(str, e.path))}: {e.message[:200]}")
    sys.exit(1)
fails = 0
for what, mutate, field in cases:
    m = copy.deepcopy(manifest)
    mutate(m)
    es = errors(m)
    # The error must be about the loosened field: its path or its message names it.
    named = [e for e in es if field in [str(p) for p in e.absolute_path] or field in e.message]
    if not es:
        print(f"FAIL accepted: {what}")
        fails += 1
    elif not named:
        print(f"FAIL rejected, but not at {field}: {what}: {es[0].message[:160]}")
        fails += 1
    else:
        print(f"rejects {what}: {'/'.join(map(str, named[0].absolute_path))}")
for what, mutate in accepted:
    m = copy.deepcopy(manifest)
    mutate(m)
    es = errors(m)
    if es:
        print(f"FAIL rejected a valid manifest: {what}: {'/'.join(map(str, es[0].absolute_path))}: {es[0].message[:160]}")
        fails += 1
    else:
        print(f"accepts {what}")
print(f"manifest schema: {len(cases) - fails} of {len(cases)} loosened manifests rejected")
sys.exit(1 if fails else 0)
