#!/usr/bin/python3
"""What a scene does not need, and that leaving it out changes nothing: a term with zero modulus
(against a modulus so small its contribution is below round-off), a symmetry plane against the full
domain (identical to round-off), the axisymmetric grid against 3D (agreement within the
discretization error, which falls at the scheme's order). Bulk lines: test_differences skip.

usage: check_skip.py VESICLE
Each check prints one line (ok/FAIL) with the measured figures, then 'N passed, N failed'.
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import tempfile

from checks import Checks, with_earlier_defaults

KEYS = ("E_B", "E_G", "A", "V")
SPHERE = ["-shape0_type", "sphere", "-shape0_radius", "10", "-m", "0.05"]
# an octant with three symmetry planes, and the whole box it mirrors (centre at the box centre)
OCTANT = ["-geometry", "cartesian", "-domain", "16,16,16", "-cells", "32,32,32", "-symmetry", "x,y,z",
          "-shape0_center", "0,0,0"]
WHOLE = ["-geometry", "cartesian", "-domain", "32,32,32", "-cells", "64,64,64", "-shape0_center", "16,16,16"]
RELAX = ["-steps", "10", "-every", "0", "-progress", "0", "-solver_tol", "1e-12", "-dt", "0.8"]


def run(vesicle, command, args, out=None):
    args = args + (["-out", out] if out else ["-json"])
    cmd = [vesicle, command] + (with_earlier_defaults(args) if command == "relax" else args)
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError("`%s` failed: %s" % (" ".join(cmd), p.stderr.strip()))
    if out:
        return json.load(open(os.path.join(out, "summary.json")))
    return json.loads(p.stdout)


def rel(a, b):
    return max(abs(a[k] - b[k]) / max(abs(b[k]), 1e-300) for k in KEYS)


def mirror(vesicle, check, top):
    """The octant reports the whole vesicle: it must equal the whole box, energy and 10 steps."""
    o, w = run(vesicle, "energy", SPHERE + OCTANT), run(vesicle, "energy", SPHERE + WHOLE)
    check(rel(o, w) < 1e-12, "symmetry: octant (32^3, -symmetry x,y,z) = whole box (64^3): max rel. difference "
          "of E_B, E_G, A, V %.1e (need < 1e-12); one evaluation %.3f s against %.3f s (%.1fx)"
          % (rel(o, w), o["wall_s"], w["wall_s"], w["wall_s"] / max(o["wall_s"], 1e-9)))
    o = run(vesicle, "relax", SPHERE + OCTANT + RELAX, os.path.join(top, "octant"))
    w = run(vesicle, "relax", SPHERE + WHOLE + RELAX, os.path.join(top, "whole"))
    check(rel(o, w) < 1e-10, "symmetry: 10 relax steps on the octant = on the whole box: max rel. difference %.1e "
          "(need < 1e-10; PCG to 1e-12 on different boxes); %.2f s against %.2f s (%.1fx)"
          % (rel(o, w), o["wall_s"], w["wall_s"], w["wall_s"] / max(o["wall_s"], 1e-9)))


def zero_modulus(vesicle, check, top):
    """k_G = 0 skips adding mu_G; k_G = 1e-300 does the same work with a contribution that vanishes
    in double precision, so the two runs must agree exactly (1e-10 would be the tolerance)."""
    args = SPHERE + OCTANT + RELAX + ["-constrain", "volume"]
    zero = run(vesicle, "relax", args + ["-kG", "0"], os.path.join(top, "kG0"))
    tiny = run(vesicle, "relax", args + ["-kG", "1e-300"], os.path.join(top, "kGtiny"))
    d = max(abs(zero[k] - tiny[k]) / abs(tiny[k]) for k in ("E", "E_B", "A", "V"))
    check(d < 1e-10, "skip: k_G = 0 (mu_G not added) = k_G = 1e-300 after 10 steps: max rel. difference %.1e (need < 1e-10); "
          "model time %.3f s against %.3f s" % (d, zero["model_s"], tiny["model_s"]))


def axisymmetric(vesicle, check):
    """r-z against 3D on the same h: the gap shrinks at fourth order with h (c4, corrected quadrature)."""
    gaps, times = [], []
    for n in (16, 32, 64):
        rz = run(vesicle, "energy", SPHERE + ["-geometry", "axisymmetric", "-domain", "16,16", "-cells", "%d,%d" % (n, n),
                                              "-symmetry", "z", "-shape0_center", "0,0", "-quadrature", "corrected"])
        c3 = run(vesicle, "energy", SPHERE + ["-geometry", "cartesian", "-domain", "16,16,16", "-cells", "%d,%d,%d" % (n, n, n),
                                              "-symmetry", "x,y,z", "-shape0_center", "0,0,0"])
        gaps.append(max(abs(rz[k] - c3[k]) for k in ("E_B", "E_G")))
        times.append((rz["wall_s"], c3["wall_s"]))
    orders = [math.log2(gaps[i] / gaps[i + 1]) for i in range(2)]
    check(min(orders) > 3.5, "symmetry: |r-z - 3D| of E_B, E_G on h = 1, 1/2, 1/4: %s (orders %s, need > 3.5); "
          "3D costs %s times the r-z evaluation" % (", ".join("%.1e" % g for g in gaps), ", ".join("%.2f" % o for o in orders),
                                                    ", ".join("%.0f" % (b / max(a, 1e-9)) for a, b in times)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("vesicle")
    a = ap.parse_args()
    check, top = Checks(), tempfile.mkdtemp(prefix="vesicle-symmetry-")
    try:
        zero_modulus(a.vesicle, check, top)
        mirror(a.vesicle, check, top)
        axisymmetric(a.vesicle, check)
    finally:
        shutil.rmtree(top, ignore_errors=True)
    check.finish()


if __name__ == "__main__":
    main()
