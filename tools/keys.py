#!/usr/bin/python3
"""The key reference of input/README.md ("## Keys") against the program's key table.

Each key's entry is a heading and one line of facts, both printed by `vesicle --help-keys` from the
table in src/commands/keys.c (the one place a key's name, default, unit and help are written),
followed by the key's explanation, written by hand. `vesicle --help KEY` prints the entry.

usage: tools/keys.py update VESICLE [README]   rewrite the generated lines, keep each explanation
       tools/keys.py check VESICLE [README]    the generated lines as the program prints them, every
                                               key explained, no entry for a key the program lacks
A new key gets the explanation TODO, which check refuses.
"""
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
HEAD = re.compile(r"^### `-([^ `]+)")
MARK = "<!-- each entry's first two lines are vesicle --help-keys' (tools/keys.py update); the rest is written by hand -->"


def generated(vesicle):
    """{key: (heading, facts)} in the table's order."""
    out = subprocess.run([vesicle, "--help-keys"], capture_output=True, text=True, check=True).stdout.splitlines()
    entries = {}
    for i in range(0, len(out), 2):
        entries[HEAD.match(out[i]).group(1)] = (out[i], out[i + 1])
    return entries


def split(text):
    """(before the Keys section, {key: (heading, facts, explanation)}, after it)."""
    start = text.index("\n## Keys\n") + 1
    end = text.find("\n## ", start + 1)
    end = len(text) if end < 0 else end + 1
    section = text[start:end].splitlines()
    entries, key = {}, None
    for line in section[1:]:
        m = HEAD.match(line)
        if m:
            key = m.group(1)
            entries[key] = [line, None, []]
        elif key and entries[key][1] is None:
            entries[key][1] = line
        elif key:
            entries[key][2].append(line)
    return text[:start], {k: (h, f, "\n".join(x).strip()) for k, (h, f, x) in entries.items()}, text[end:]


def update(vesicle, readme):
    text = readme.read_text()
    before, old, after = split(text)
    parts = ["## Keys\n", MARK + "\n"]
    for key, (head, facts) in generated(vesicle).items():
        explanation = old[key][2] if key in old and old[key][2] else "TODO"
        parts.append(f"\n{head}\n{facts}\n\n{explanation}\n")
    readme.write_text(before + "".join(parts) + ("\n" + after if after else ""))
    print(f"keys: {readme} updated ({len(parts) - 2} keys)")


def check(vesicle, readme):
    _, old, _ = split(readme.read_text())
    new = generated(vesicle)
    bad = []
    for key, (head, facts) in new.items():
        if key not in old:
            bad.append(f"-{key}: no entry in {readme.name} (tools/keys.py update)")
        elif old[key][:2] != (head, facts):
            bad.append(f"-{key}: the entry's first lines differ from vesicle --help-keys:\n    {old[key][0]}\n    {old[key][1]}\n  the program:\n    {head}\n    {facts}")
        elif not old[key][2] or old[key][2] == "TODO":
            bad.append(f"-{key}: no explanation")
    bad += [f"-{key}: an entry for a key the program does not have" for key in old if key not in new]
    if list(old) != [k for k in new if k in old]:
        bad.append("the entries are not in the table's order (tools/keys.py update)")
    for line in bad:
        print("FAIL", line)
    print(f"keys: {len(new)} keys, {len(bad)} problems")
    return 1 if bad else 0


if __name__ == "__main__":
    if len(sys.argv) < 3 or sys.argv[1] not in ("update", "check"):
        sys.exit(__doc__)
    path = Path(sys.argv[3]) if len(sys.argv) > 3 else ROOT / "input" / "README.md"
    sys.exit(update(sys.argv[2], path) if sys.argv[1] == "update" else check(sys.argv[2], path))
