"""The tests' one-line checks: "ok"/"FAIL" and a measured figure per line, then the closing
"N passed, N failed" that ctest's log and CI read."""
import sys


class Checks:
    def __init__(self):
        self.passed = self.failed = 0

    def __call__(self, ok, text):
        print(("ok   " if ok else "FAIL ") + text, flush=True)
        if ok:
            self.passed += 1
        else:
            self.failed += 1

    def finish(self):
        print("%d passed, %d failed" % (self.passed, self.failed))
        sys.exit(1 if self.failed else 0)


# The relax defaults before they became the linearized step with exact constraints (dt 80, -rtol
# 1e-4, -etol 1e-8): the stabilized step, the augmented Lagrangian, dt 1, -rtol 1e-3, no -etol, 1000
# steps. No run starts from them unasked: a check runs what a user gets (`vesicle relax --help`),
# and one that tests this configuration names it, `EARLIER_DEFAULTS + args`, and says why in its
# docstring (tests/README.md, "Which configuration a check runs").
EARLIER_DEFAULTS = ["-step", "stabilized", "-constraint_method", "augmented", "-dt", "1", "-rtol", "1e-3", "-etol", "0", "-steps", "1000"]
