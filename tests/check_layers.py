#!/usr/bin/python3
"""The layers of src/ and include/ (src/README.md, Layout): data flows one way, so a file may
include its own layer's headers and those of the layers below it, never one above. Also: every
source file sits in a layer folder, and headers and sources pair by name.

usage: check_layers.py ROOT
"""
import pathlib
import re
import sys

LAYERS = ["base", "model", "solve", "step", "analysis", "path", "run", "commands"]
INCLUDE = re.compile(r'^\s*#\s*include\s+"([a-z_]+)/([a-z_0-9]+\.h)"', re.M)


def main(root):
    root = pathlib.Path(root)
    bad = []
    for top in ("src", "include"):
        for f in sorted((root / top).rglob("*")):
            if f.is_dir() or f.name == "README.md":
                continue
            rel = f.relative_to(root / top)
            if len(rel.parts) != 2 or rel.parts[0] not in LAYERS:
                bad.append(f"{top}/{rel}: not in a layer folder ({', '.join(LAYERS)})")
                continue
            mine = LAYERS.index(rel.parts[0])
            for layer, header in INCLUDE.findall(f.read_text()):
                if layer not in LAYERS:
                    bad.append(f"{top}/{rel}: includes {layer}/{header}, not a layer")
                elif LAYERS.index(layer) > mine:
                    bad.append(f"{top}/{rel}: includes {layer}/{header}, a layer above {rel.parts[0]}")
                elif not (root / "include" / layer / header).exists():
                    bad.append(f"{top}/{rel}: includes {layer}/{header}, which does not exist")
    # sources pair with headers by name (the entry point and the commands share commands.h)
    for c in sorted((root / "src").rglob("*.c")):
        layer, name = c.parent.name, c.stem
        if layer == "commands" and (name == "main" or name.startswith("command_")):
            continue
        if not (root / "include" / layer / f"{name}.h").exists():
            bad.append(f"src/{layer}/{c.name}: no include/{layer}/{name}.h")
    for line in bad:
        print(line)
    print(f"layers: {len(bad)} problems" if bad else "layers: every include goes down, every source pairs with its header")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "."))
