#!/usr/bin/python3
"""The one-way rule among core's sub-folders (docs/ARCHITECTURE.md): a file in core/<folder>/ may
include only its own folder and the folders listed below for it. Also: no file sits in core/
itself, and core includes nothing outside core. usage: core_layers.py REPO; prints each breach
(file, line, include) and exits 1 if there is one."""
import os
import re
import sys

# Lower layers first; each folder may include the ones listed for it (and itself).
ALLOWED = {
    "base": set(),
    "geometry": {"base"},
    "learners": {"base", "geometry"},
    "tracking": {"base", "geometry"},
    "segmentation": {"base", "geometry", "learners"},
    "features": {"base", "geometry", "learners", "segmentation"},
    "detector": {"base", "geometry", "learners", "segmentation", "features"},
}
INCLUDE = re.compile(r'^\s*#\s*include\s+"frustum3d/([a-z0-9_]+)/(?:([a-z0-9_]+)/)?')


def breaches(repo):
    found = []
    for top in ("src/core", "include/frustum3d/core"):
        base = os.path.join(repo, top)
        for root, _, files in os.walk(base):
            for name in sorted(files):
                if not name.endswith((".cpp", ".hpp", ".h")):
                    continue
                path = os.path.join(root, name)
                rel = os.path.relpath(path, repo)
                parts = os.path.relpath(path, base).split(os.sep)
                if len(parts) != 2 or parts[0] not in ALLOWED:
                    found.append(f"{rel}: not in one of core's folders {sorted(ALLOWED)}")
                    continue
                folder = parts[0]
                with open(path, errors="replace") as source:
                    for number, line in enumerate(source, 1):
                        match = INCLUDE.match(line)
                        if not match:
                            continue
                        layer, sub = match.group(1), match.group(2)
                        if layer != "core":
                            found.append(f"{rel}:{number}: core includes {layer}/")
                        elif sub != folder and sub not in ALLOWED[folder]:
                            found.append(f"{rel}:{number}: {folder}/ may not include {sub}/ "
                                         f"(allowed: {sorted(ALLOWED[folder]) or 'none'})")
    return found


if __name__ == "__main__":
    problems = breaches(sys.argv[1] if len(sys.argv) > 1 else ".")
    for problem in problems:
        print(problem)
    print(f"{len(problems)} breaches of core's one-way folder rule")
    sys.exit(1 if problems else 0)
