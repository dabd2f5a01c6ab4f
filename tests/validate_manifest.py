#!/usr/bin/python3
"""Validates export manifests against docs/export-manifest.schema.json (Debian's python3-jsonschema) and checks that
every file a manifest names exists in its package. Usage: validate_manifest.py SCHEMA MANIFEST..."""
import json
import os
import sys

import jsonschema

schema = json.load(open(sys.argv[1]))
jsonschema.Draft202012Validator.check_schema(schema)
validator = jsonschema.Draft202012Validator(schema)
bad = 0
for path in sys.argv[2:]:
    manifest = json.load(open(path))
    errors = sorted(validator.iter_errors(manifest), key=lambda e: list(e.path))
    for e in errors:
        print(f"{path}: {'/'.join(str(p) for p in e.path) or '(top)'}: {e.message[:300]}")
    root = os.path.dirname(path)
    named = [s["file"] for s in manifest.get("samplers", [])] + ([manifest["schema"]] if "schema" in manifest else [])
    for t in manifest.get("targets", {}).values():
        named += [v for k, v in t.items() if isinstance(v, str) and (k in ("vertex", "fragment", "module") or "shadow_" in k
                                                                       or k.endswith("_source") or k == "displacement_include")]
    missing = [f for f in named if not os.path.isfile(os.path.join(root, f))]
    # Nothing but the record of where the material came from ("source") may point outside the package.
    def absolute(v, key=""):
        if isinstance(v, dict):
            return [p for k, x in v.items() if k != "source" for p in absolute(x, k)]
        if isinstance(v, list):
            return [p for x in v for p in absolute(x, key)]
        return [f"{key}: {v}"] if isinstance(v, str) and (v.startswith("/") or "../" in v) else []
    for a in absolute(manifest):
        print(f"{path}: {a} points outside the package")
        missing.append(a)
    for f in missing:
        print(f"{path}: names {f}, which the package lacks")
    bad += bool(errors or missing)
    if not errors and not missing:
        print(f"{path}: valid ({len(named)} files present)")
sys.exit(1 if bad else 0)
