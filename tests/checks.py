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


# The relax defaults these tests were written and measured with, before the defaults became the
# linearized step with exact constraints (dt 80, -rtol 1e-4, -etol 1e-8): every new run of the
# relax checks starts from them, its own options after them (the later of two wins), so each test
# keeps its meaning and the figures of tests/README.md; relax_defaults tests the defaults themselves.
EARLIER_DEFAULTS = ["-step", "stabilized", "-constraint_method", "augmented", "-dt", "1", "-rtol", "1e-3", "-etol", "0", "-steps", "1000"]


def with_earlier_defaults(args):
    """args of a new relax run (one with -out, not a -restart, which reads its own run.opts)."""
    return EARLIER_DEFAULTS + args if "-out" in args and "-restart" not in args else args
