#!/usr/bin/env python3
"""Rewrites the "config" field of model sidecars (a2c_seedNNN.json) from an absolute path to
the config's path relative to the sidecar's folder, as `symx train` now records it. Every other
byte stays the same; files already relative are left alone. The config is located by the part
of the old path from its repository folder on (e.g. /srv/checkout/configs/x.yaml -> configs/x.yaml
under the repository root given).

Usage: models/tools/relative_config_paths.py REPO_ROOT SIDECAR.json...
"""
import json
import os
import re
import sys

FIELD = re.compile(rb'\n  "config": ("(?:[^"\\]|\\.)*"),\n')


def relative_config(old, repo, folder):
    parts = old.split("/")
    # the longest tail of the old path that names a file in this repository
    for i in range(1, len(parts)):
        candidate = os.path.join(repo, *parts[i:])
        if os.path.isfile(candidate):
            return os.path.relpath(candidate, folder).replace(os.sep, "/")
    raise SystemExit(f"relative_config_paths.py: {old}: no such file under {repo}")


def main():
    if len(sys.argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    repo = os.path.abspath(sys.argv[1])
    changed = 0
    for path in sys.argv[2:]:
        data = open(path, "rb").read()
        found = FIELD.findall(data)
        if len(found) != 1:
            raise SystemExit(f"relative_config_paths.py: {path}: expected one \"config\" line, found {len(found)}")
        old = json.loads(found[0])
        if not old.startswith("/"):
            continue
        new = relative_config(old, repo, os.path.dirname(os.path.abspath(path)))
        out = data.replace(b'\n  "config": ' + found[0] + b",\n",
                           b'\n  "config": ' + json.dumps(new).encode() + b",\n", 1)
        json.loads(out)  # still JSON
        tmp = path + ".tmp"
        with open(tmp, "wb") as f:
            f.write(out)
        os.replace(tmp, path)
        changed += 1
    print(f"relative_config_paths.py: {changed} of {len(sys.argv) - 2} sidecars rewritten")
    return 0


if __name__ == "__main__":
    sys.exit(main())
