#!/usr/bin/env python3
"""Bootstraps docs/schemas/<tag>.schema.json from the committed outputs that carry each tag.

Used once to write the schema files, which are then maintained by hand beside the code that
writes each format (a change to an output's shape changes its schema in the same commit). The
rule: JSON Schema 2020-12; a value's type is the union of the types seen; an object at the top
level or as an array item requires the keys every instance has; a nested object only types the
keys it has (several are keyed by environment or run, so their keys are data, not schema);
arrays type their items as one merged shape.
Usage: bootstrap_schemas.py [--check]   (--check: exit 1 where a file would change)
"""
import json
import os
import subprocess
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
TYPE = {dict: "object", list: "array", str: "string", bool: "boolean", int: "integer", float: "number", type(None): "null"}


def merge(values, require):
    types = sorted({TYPE[type(v)] for v in values})
    if "integer" in types and "number" in types:
        types.remove("integer")
    schema = {"type": types[0] if len(types) == 1 else types}
    objects = [v for v in values if isinstance(v, dict)]
    if objects:
        keys = sorted({k for o in objects for k in o})
        schema["properties"] = {k: merge([o[k] for o in objects if k in o], False) for k in keys} if require else \
            {k: {"type": merge([o[k] for o in objects if k in o], False)["type"]} for k in keys}
        if require:
            schema["required"] = [k for k in keys if all(k in o for o in objects)]
    arrays = [v for v in values if isinstance(v, list)]
    items = [x for a in arrays for x in a]
    if items:
        schema["items"] = merge(items, True)
    return schema


def main():
    files = subprocess.check_output(["git", "ls-files", "*.json"], cwd=ROOT, text=True).split()
    by_tag = {}
    for f in files:
        if f.startswith(("data/", "tests/", "docs/")):
            continue
        try:
            doc = json.load(open(os.path.join(ROOT, f)))
        except ValueError:
            continue
        if isinstance(doc, dict) and isinstance(doc.get("schema"), str) and doc["schema"].startswith("vapr."):
            by_tag.setdefault(doc["schema"], []).append(doc)
    changed = []
    for tag, docs in sorted(by_tag.items()):
        schema = {"$schema": "https://json-schema.org/draft/2020-12/schema", "title": tag,
                  "description": f"{tag}: bootstrapped from {len(docs)} committed output(s) by "
                                 "scripts/schemas/bootstrap_schemas.py, maintained beside the code that writes it"}
        schema.update(merge(docs, True))
        schema["properties"]["schema"] = {"const": tag}
        path = os.path.join(ROOT, "docs", "schemas", tag.replace("/", "-") + ".schema.json")
        text = json.dumps(schema, indent=1) + "\n"
        if not os.path.exists(path) or open(path).read() != text:
            changed.append(path)
            if "--check" not in sys.argv:
                with open(path + ".tmp", "w") as out:
                    out.write(text)
                os.replace(path + ".tmp", path)
    print(f"{len(by_tag)} schemas, {len(changed)} {'would change' if '--check' in sys.argv else 'written'}")
    return 1 if changed and "--check" in sys.argv else 0


sys.exit(main())
