#!/usr/bin/python3
"""The documents against the program's key table.

usage: check_docs.py VESICLE ROOT

  - input/README.md's key reference: tools/keys.py check (every key's generated lines as
    `vesicle --help-keys` prints them, every key explained, none the program lacks);
  - README.md: every key its tables and examples name (`-key ...` in backquotes) is a key of
    `vesicle --help` or PETSc's;
  - `vesicle --help`: every line at most 100 characters;
  - `vesicle --help KEY`: prints the key's entry, and an unknown key is one line and exit 2.
Each check prints one line (ok/FAIL); the run ends with 'N passed, N failed'.
"""
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import Checks  # noqa: E402

# PETSc's own keys a README may name, and mpiexec's -n
PETSC = {"-n", "-log_view", "-ksp_monitor", "-snes_monitor", "-snes_converged_reason", "-ksp_rtol", "-ksp_max_it",
         "-da_processors_x", "-da_processors_y", "-da_processors_z", "-options_file_yaml", "-eps_monitor", "-help"}


def main(vesicle, root):
    check = Checks()
    keys = subprocess.run(["/usr/bin/python3", os.path.join(root, "tools", "keys.py"), "check", vesicle,
                           os.path.join(root, "input", "README.md")], capture_output=True, text=True)
    check(keys.returncode == 0, "input/README.md's key reference matches the key table: %s"
          % (keys.stdout.strip().splitlines()[-1] if keys.stdout.strip() else keys.stderr.strip()))
    if keys.returncode:
        print(keys.stdout)
    help_text = subprocess.run([vesicle, "--help"], capture_output=True, text=True, check=True).stdout
    known = set(re.findall(r"^  (-\S+)", help_text, re.M))
    patterns = [re.compile("^" + re.escape(k).replace("<N>", "[0-9]+") + "$") for k in known if "<N>" in k]
    long = [l for l in help_text.splitlines() if len(l) > 100]
    check(not long, "--help: %d lines, every one at most 100 characters%s" % (len(help_text.splitlines()), ": " + long[0] if long else ""))
    readme = open(os.path.join(root, "README.md")).read()
    # the program's keys in code spans, not other tools' flags (ctest -L) nor placeholders
    spans = [c for c in re.findall(r"`([^`]*)`", readme) if not c.startswith(("ctest", "mpiexec -n", "cmake"))]
    named = {k for c in spans for k in re.findall(r"(?<![\w-])(-[a-zA-Z][a-zA-Z0-9_<>]*)", c) if k not in ("-key",) and not k.endswith("_")}
    unknown = sorted(k for k in named if k not in known and k not in PETSC and not any(p.match(k) for p in patterns))
    check(not unknown, "README.md names %d keys, every one a key of --help or PETSc's%s" % (len(named), ": not " + ", ".join(unknown) if unknown else ""))
    one = subprocess.run([vesicle, "--help", "dt"], capture_output=True, text=True)
    check(one.returncode == 0 and one.stdout.startswith("### `-dt REAL`") and len(one.stdout.splitlines()) > 3,
          "--help dt prints the key's entry (%d lines)" % len(one.stdout.splitlines()))
    bad = subprocess.run([vesicle, "--help", "no_such_key"], capture_output=True, text=True)
    lines = [l for l in bad.stderr.splitlines() if l.strip()]
    check(bad.returncode == 2 and len(lines) == 1 and "no_such_key" in lines[0], "--help of an unknown key: one line, exit 2 (%d, %s)" % (bad.returncode, lines))
    check.finish()


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
