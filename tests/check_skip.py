#!/usr/bin/python3
"""What a scene does not need, and that leaving it out changes nothing: a term with zero modulus
(against a modulus so small its contribution is below round-off, and against the term switched on),
a symmetry plane against the full domain (identical to round-off), the axisymmetric grid against 3D
(agreement within the discretization error, which falls at the scheme's order). Bulk lines:
test_differences skip.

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

from checks import EARLIER_DEFAULTS, Checks

KEYS = ("E_B", "E_G", "A", "V")
SPHERE = ["-shape0_type", "sphere", "-shape0_radius", "10", "-m", "0.05"]
# an octant with three symmetry planes, and the whole box it mirrors (centre at the box centre)
OCTANT = ["-geometry", "cartesian", "-domain", "16,16,16", "-cells", "32,32,32", "-symmetry", "x,y,z",
          "-shape0_center", "0,0,0"]
WHOLE = ["-geometry", "cartesian", "-domain", "32,32,32", "-cells", "64,64,64", "-shape0_center", "16,16,16"]
# the user's relax (the linearized step with projection at dt 80), 10 steps; mirror() names the
# stabilized step for its round-off comparison
RELAX = ["-steps", "10", "-every", "0", "-progress", "0", "-solver_tol", "1e-12"]


def run(vesicle, command, args, out=None):
    args = args + (["-out", out] if out else ["-json"])
    cmd = [vesicle, command] + args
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
    # the stabilized step (the earlier defaults, named): a comparison to round-off needs a step
    # whose solve is exact, the direct FFT solve on one rank; the user's linearized step iterates
    # FGMRES to 1e-3, which leaves the two boxes 3.7e-9 apart after 10 steps (measured 2026-12-21)
    stab = EARLIER_DEFAULTS + ["-dt", "0.8"]
    o = run(vesicle, "relax", stab + SPHERE + OCTANT + RELAX, os.path.join(top, "octant"))
    w = run(vesicle, "relax", stab + SPHERE + WHOLE + RELAX, os.path.join(top, "whole"))
    # measured 3.5e-13: the solve is the direct FFT one on one rank (-solver auto), so -solver_tol
    # plays no part; the gap is round-off of two grids' sums and transforms over 10 steps
    check(rel(o, w) < 5e-12, "symmetry: 10 relax steps on the octant = on the whole box: max rel. difference %.1e "
          "(need < 5e-12: round-off of different boxes and FFT plans); %.2f s against %.2f s (%.1fx)"
          % (rel(o, w), o["wall_s"], w["wall_s"], w["wall_s"] / max(o["wall_s"], 1e-9)))


def zero_modulus(vesicle, check, top):
    """k_G = 0: mu_G is not added to the chemical potential, and E_G is still evaluated.

    What the skip saves: one vector update per evaluation (src/model/functional_derivative.c adds
    k_G mu_G with one VecAXPY; the Gaussian integrand is computed whatever k_G, because E_G with
    unit modulus is the topology diagnostic `euler`). That is below the timing noise, so it is not
    timed: the model times are printed, not checked. What can go wrong instead, and is checked:
    (1) the skip changes the flow where the term vanishes: k_G = 1e-300 adds the term with a
        contribution below round-off, so the two runs must agree bit for bit up to the round-off
        of separate processes;
    (2) the Gaussian integral is skipped with the term: with k_G = 0 the summary must report
        E_G = 0 and E = E_B exactly, and euler = 4 x the unit-modulus integral, the same number
        the 1e-300 run's E_G / 1e-300 gives (the same field, by (1)), about 2 for a sphere;
    (3) the term does nothing when it is on (a skip taken for any k_G, or a mu_G lost on the way):
        at finite eps mu_G is non-zero on this sphere, so a k_G = -1 run must leave a different
        field, with a lower Gaussian energy and a lower k_G = -1 energy than the k_G = 0 field
        evaluated with k_G = -1 (a flow along the whole gradient against one that ignores the
        Gaussian part). Measured 2026-12-16: E_G -0.50695 against -0.49406, E -0.25151 against
        -0.24495 (the k_G = 0 flow lowers E_B and lets |E_G| fall; the k_G = -1 flow trades 6.3e-3
        of E_B for 1.3e-2 of E_G), by the stabilized step at dt 0.8; 2026-12-21 by the user's
        linearized step at dt 80: E_G -0.51585 against -0.48638 (-2.95e-2), E -0.25282 against
        -0.23838 (-1.44e-2), E_B +1.50e-2, euler 1.945540."""
    args = SPHERE + OCTANT + RELAX + ["-constrain", "volume"]
    zero = run(vesicle, "relax", args + ["-kG", "0"], os.path.join(top, "kG0"))
    tiny = run(vesicle, "relax", args + ["-kG", "1e-300"], os.path.join(top, "kGtiny"))
    on = run(vesicle, "relax", args + ["-kG", "-1"], os.path.join(top, "kG-1"))
    d = max(abs(zero[k] - tiny[k]) / abs(tiny[k]) for k in ("E", "E_B", "A", "V"))
    # measured 0 (bit for bit, also in 10 repeated pairs); 2e-14: the runs are separate processes
    # whose FFTW_MEASURE plans are timed anew and can differ, which moves the round-off (identical
    # runs measured up to 2.3e-15 apart: check_stress.py's noise restart); the term at k_G = -1
    # moves the same figures by 2.5e-2
    check(d < 2e-14, "skip: k_G = 0 (mu_G not added) = k_G = 1e-300 after 10 steps: max rel. difference of E, E_B, A, V %.1e "
          "(need < 2e-14: round-off of separate FFTW plans); model time %.3f s against %.3f s (one VecAXPY per step: not timed)"
          % (d, zero["model_s"], tiny["model_s"]))
    unit = tiny["E_G"] / 1e-300  # the unit-modulus Gaussian integral of the 1e-300 run's field
    du = abs(zero["euler"] / (4 * unit) - 1)
    # E_G = k_G x the integral: exactly 0; the quotient by 1e-300 and back rounds twice (2.2e-16)
    check(zero["E_G"] == 0 and zero["E"] == zero["E_B"] and du < 1e-15 and abs(zero["euler"] - 2) < 0.3,
          "skip: k_G = 0 still evaluates the Gaussian integral: E_G %g, E - E_B %g (need 0, 0), euler %.6f = 4 E_G(1e-300) / 1e-300 "
          "to %.1e (need < 1e-15), a sphere (need 2 +- 0.3)" % (zero["E_G"], zero["E"] - zero["E_B"], zero["euler"], du))
    # the k_G = 0 field's energies under k_G = -1: E_G = -euler / 4 (euler = 4 x the unit integral)
    eg0, e0 = -zero["euler"] / 4, zero["E_B"] - zero["euler"] / 4
    dG, dE, dB = on["E_G"] - eg0, on["E"] - e0, on["E_B"] - zero["E_B"]
    # without mu_G both differences would be 0 to round-off, as in the first check; a sign error
    # in mu_G would make them positive; -1e-3 is a fourteenth of the smaller measured (-1.44e-2
    # by the linearized step at dt 80; -6.6e-3 by the stabilized step at dt 0.8) and leaves the
    # step's details room to change
    check(dG < -1e-3 and dE < -1e-3,
          "skip: k_G = -1 adds mu_G: after 10 steps E_G %.5f against %.5f for the k_G = 0 field (%+.2e), E %.5f against %.5f (%+.2e) "
          "(need both < -1e-3, a flow along the whole gradient ends lower), at the cost of E_B %+.2e"
          % (on["E_G"], eg0, dG, on["E"], e0, dE, dB))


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
