#!/usr/bin/python3
"""The README's key table against `vesicle --help`: the same keys, the same defaults, the same choices.

usage: check_docs.py VESICLE README.md

--help lists each key on a line that starts with two spaces and the key (`  -dt REAL ...`), and its
default on the next line (`default: 1  unit: tau`). The README's key table is the one markdown
table whose body rows all start with a backquoted `-key ...` entry; a row may name several keys
(`-A0`, `-V0`, ...). Checks, one line each:
  - every key of --help is in the README table (or in EXCEPTIONS below, with its reason);
  - every key of the README table is in --help, and no key is in two rows;
  - a default the README states, as `(default X)` or `default: X` in a row's other cells, equals
    --help's default (X runs to the closing parenthesis or the first `;`). In a row naming several
    keys, a default belongs to the row's key backquoted last before it in the same cell;
  - choices the README writes as `-key a|b|c` are --help's choices (as sets).
Each check prints one line (ok/FAIL) with what it compared; the run ends with 'N passed, N failed'.
"""
import argparse
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import Checks  # noqa: E402

# Keys of --help that the README table may leave out, each with its reason. Empty: every key is in
# the table.
EXCEPTIONS = {}

HELP_KEY = re.compile(r"^  (-\S+)(.*)$")
HELP_DEFAULT = re.compile(r"^\s+default:\s*(.*)$")
CODE = re.compile(r"`([^`]*)`")


def norm(text):
    """A value as both documents write it: no backquotes or markdown escapes, single spaces, no
    spaces around '|'."""
    text = text.replace("\\|", "|").replace("`", "")
    text = re.sub(r"\s+", " ", text).strip()
    return re.sub(r"\s*\|\s*", "|", text)


def same_value(a, b):
    if norm(a) == norm(b):
        return True
    try:
        return float(norm(a)) == float(norm(b))
    except ValueError:
        return False


def choices(arg):
    """The set of choices of an argument written a|b|c (single words, no spaces), else None."""
    arg = norm(arg)
    if "|" in arg and re.fullmatch(r"[A-Za-z0-9_,]+(\|[A-Za-z0-9_,]+)+", arg):
        return set(arg.split("|"))
    return None


def help_keys(vesicle):
    """{key: (argument text, default text or None)} from `VESICLE --help`, in its order."""
    p = subprocess.run([vesicle, "--help"], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit("check_docs: `%s --help` failed (exit %d): %s" % (vesicle, p.returncode, p.stderr.strip()))
    keys, last = {}, None
    for line in p.stdout.splitlines():
        m = HELP_KEY.match(line)
        if m:
            # the argument is the text before the description, which starts after a run of spaces
            arg = re.split(r"\s{2,}", m.group(2).strip(), maxsplit=1)[0] if m.group(2).strip() else ""
            last = m.group(1)
            keys[last] = (arg, None)
            continue
        m = HELP_DEFAULT.match(line)
        if m and last:
            value = re.split(r"\s{2,}unit:", m.group(1), maxsplit=1)[0]
            keys[last] = (keys[last][0], value.strip())
            last = None
    return keys


def cells(line):
    """The cells of a markdown table row, split at '|' that is not escaped as '\\|'."""
    parts = re.split(r"(?<!\\)\|", line.strip())
    return [c.strip() for c in parts[1:-1]]


def tables(text):
    """Every markdown table as (first line number, header cells, [(line number, cells)])."""
    found, block = [], []
    for n, line in enumerate(text.splitlines(), 1):
        if line.lstrip().startswith("|"):
            block.append((n, line))
            continue
        if len(block) >= 2:
            found.append(block)
        block = []
    if len(block) >= 2:
        found.append(block)
    out = []
    for block in found:
        rows = [(n, cells(l)) for n, l in block[2:]]  # block[1] is the |---| line
        out.append((block[0][0], cells(block[0][1]), rows))
    return out


def span_key(span):
    """`-key argument ...` -> ('-key', 'argument ...'), or None for a span that names no key."""
    m = re.match(r"^(-[A-Za-z][^\s]*)\s*(.*)$", span.strip())
    return (m.group(1), m.group(2)) if m else None


def default_statements(cell):
    """(position, value) of every `(default X)` and `default: X` in a cell."""
    found = []
    for m in re.finditer(r"\(default(?::)?\s+|(?<!\()\bdefault:\s+", cell):
        start, i, depth = m.end(), m.end(), 0
        while i < len(cell):
            c = cell[i]
            if c == "(":
                depth += 1
            elif c == ")":
                if depth == 0:
                    break
                depth -= 1
            elif c == ";" and depth == 0:
                break
            i += 1
        value = cell[start:i].strip()
        if value:
            found.append((m.start(), value))
    return found


def readme_table(path, check):
    """{key: {'row': line number, 'arg': argument, 'default': value or None}} of the key table."""
    text = open(path, encoding="utf-8").read()
    candidates = [t for t in tables(text)
                  if t[2] and all(r and CODE.match(r[0]) and span_key(CODE.match(r[0]).group(1)) for _, r in t[2])]
    check(len(candidates) == 1, "%s: one key table (a table whose every row starts with a backquoted -key): %d found%s"
          % (path, len(candidates), " at line %d" % candidates[0][0] if len(candidates) == 1 else ""))
    if len(candidates) != 1:
        return {}
    keys = {}
    for n, row in candidates[0][2]:
        names = []
        for span in CODE.findall(row[0]):
            k = span_key(span)
            if not k:
                continue
            if k[0] in keys or k[0] in names:
                check(False, "README line %d: %s is already in the table (line %d)" % (n, k[0], keys.get(k[0], {"row": n})["row"]))
                continue
            names.append(k[0])
            keys[k[0]] = {"row": n, "arg": k[1], "default": None}
        for cell in row[1:]:
            mentions = [(m.start(), span_key(m.group(1))) for m in CODE.finditer(cell)]
            mentions = [(p, k[0]) for p, k in mentions if k and k[0] in names]
            for pos, value in default_statements(cell):
                before = [k for p, k in mentions if p < pos]
                owner = before[-1] if before else (names[0] if len(names) == 1 else None)
                if owner is None:
                    check(False, "README line %d: default %r belongs to no key (the row names %s; backquote the key before it)"
                          % (n, value, ", ".join(names)))
                elif keys[owner]["default"] is not None:
                    check(False, "README line %d: %s states two defaults (%r, %r)" % (n, owner, keys[owner]["default"], value))
                else:
                    keys[owner]["default"] = value
    return keys


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("vesicle")
    ap.add_argument("readme")
    a = ap.parse_args()
    check = Checks()
    helped = help_keys(a.vesicle)
    check(len(helped) > 0, "`%s --help` lists %d keys" % (a.vesicle, len(helped)))
    table = readme_table(a.readme, check)
    if table:
        for key in helped:
            if key in table:
                check(True, "--help key %-22s is in the README table (line %d)" % (key, table[key]["row"]))
            elif key in EXCEPTIONS:
                check(True, "--help key %-22s is not in the README table, by exception: %s" % (key, EXCEPTIONS[key]))
            else:
                check(False, "--help key %-22s is missing from the README table" % key)
        stray = [k for k in table if k not in helped]
        check(not stray, "every README table key (%d) is a --help key%s" % (len(table), ": not %s" % ", ".join(stray) if stray else ""))
        stale = [k for k in EXCEPTIONS if k not in helped or k in table]
        check(not stale, "the exception list (%d keys) names only --help keys the table leaves out%s"
              % (len(EXCEPTIONS), ": not %s" % ", ".join(stale) if stale else ""))
        silent = []
        for key, (arg, default) in helped.items():
            if key not in table:
                continue
            row = table[key]
            if row["default"] is not None:
                ok = default is not None and same_value(row["default"], default)
                check(ok, "default of %-22s README %r = --help %r (line %d)" % (key, norm(row["default"]), default, row["row"]))
            else:
                silent.append(key)
            mine, theirs = choices(row["arg"]), choices(arg)
            if mine is not None:
                check(mine == theirs, "choices of %-22s README %s = --help %s" % (key, "|".join(sorted(mine)),
                                                                             "|".join(sorted(theirs)) if theirs else repr(arg)))
        if silent:
            print("     the README states no default for: %s" % ", ".join(silent))
    check.finish()


if __name__ == "__main__":
    main()
