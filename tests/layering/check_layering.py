#!/usr/bin/env python3
"""Fails when a source file includes from a higher layer (docs/ARCHITECTURE.md), when a project header is
spelled other than from the repository root, or when one source file is compiled into two targets.

    check_layering.py SOURCE_DIR [COMPILE_COMMANDS_JSON]

Layers, lowest first. A folder may include its own files and those of the folders it lists, nothing else;
tests/ may include anything.
"""
import json
import os
import re
import sys

ALLOWED = {
    "util": [],
    "skeleton": ["util"],
    "engine/scene": ["util", "skeleton"],
    "engine/pipeline": ["util", "skeleton", "engine/scene", "shaders"],
    "shaders": ["util"],
    "engine/vk": ["util", "skeleton", "engine/scene", "shaders", "engine/pipeline"],
    "reference": ["util", "skeleton", "engine/scene"],
    "icache": ["util", "skeleton", "engine/scene", "reference"],
    "tools/walkthrough": ["util", "skeleton", "engine/scene", "engine/pipeline", "shaders", "engine/vk",
                          "reference"],
    "tools/skelgi": ["util", "skeleton", "engine/scene", "engine/pipeline", "shaders", "engine/vk", "reference",
                     "icache", "tools/walkthrough"],
    "tools/bench": ["util", "skeleton", "engine/scene", "engine/pipeline", "reference"],
}
SOURCE_EXT = (".h", ".hpp", ".cpp", ".frag", ".vert", ".comp", ".geom", ".glsl")
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def layer_of(path):
    """The ALLOWED key that owns a repository-relative path (longest prefix), or None."""
    best = None
    for layer in ALLOWED:
        if path == layer or path.startswith(layer + "/"):
            if best is None or len(layer) > len(best):
                best = layer
    return best


def main():
    root = os.path.abspath(sys.argv[1])
    problems = []
    files = 0
    for layer in ALLOWED:
        for dirpath, dirs, names in os.walk(os.path.join(root, layer)):
            # hidden folders hold no project source: tools/bench/.venv (tools/setup.sh --bench) is a
            # Python venv whose packages carry C headers of their own
            dirs[:] = [d for d in dirs if not d.startswith(".")]
            for name in sorted(names):
                if not name.endswith(SOURCE_EXT):
                    continue
                path = os.path.relpath(os.path.join(dirpath, name), root)
                if layer_of(path) != layer:
                    continue  # a deeper layer's file, checked under that layer
                files += 1
                with open(os.path.join(root, path), encoding="utf-8", errors="replace") as f:
                    text = f.read()
                for inc in INCLUDE.findall(text):
                    glsl = layer == "shaders"
                    if "/" not in inc and not glsl:
                        problems.append(f"{path}: #include \"{inc}\": spell project headers from the repository "
                                        f"root (\"{os.path.dirname(path)}/{inc}\")")
                        continue
                    target = inc if "/" in inc else "shaders/" + inc
                    if not os.path.exists(os.path.join(root, target)):
                        problems.append(f"{path}: #include \"{inc}\": no such file under the repository root")
                        continue
                    owner = layer_of(target)
                    if owner != layer and owner not in ALLOWED[layer]:
                        problems.append(f"{path}: #include \"{inc}\": {layer}/ may not include from "
                                        f"{owner or os.path.dirname(target)}/ (allowed: "
                                        f"{', '.join(ALLOWED[layer]) or 'nothing'})")
    if len(sys.argv) > 2:
        with open(sys.argv[2]) as f:
            commands = json.load(f)
        owners = {}
        for c in commands:
            src = os.path.relpath(os.path.realpath(c["file"]), os.path.realpath(root))
            out = c.get("output") or re.search(r"-o (\S+)", c["command"]).group(1)
            target = re.search(r"CMakeFiles/([^/]+)\.dir/", out)
            owners.setdefault(src, set()).add(target.group(1) if target else out)
        for src, targets in sorted(owners.items()):
            if len(targets) > 1:
                problems.append(f"{src}: compiled into {len(targets)} targets ({', '.join(sorted(targets))}): "
                                f"link one library instead")
    for p in problems:
        print(p)
    print(f"check_layering: {files} files, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
