#!/usr/bin/python3
"""End-to-end checks of `vesicle relax -index K`: the index (negative eigenvalues of the
constrained Hessian, by SLEPc) at a minimum and at the saddle of the reduced fusion scene, the
eigenpairs against finite differences of the constrained gradient (`vesicle forces`), Newton
returning to the saddle from either side of its unstable mode, the rank count, and bad input.

usage: check_index.py VESICLE minimum|eigenpair|saddle|bad-input [--mpiexec "CMD -n"]
Each check prints one line (ok/FAIL) and the run ends with 'N passed, N failed'.
"""
import argparse
import json
import math
import os
import shlex
import subprocess

import h5py
import numpy as np

from checks import Checks
from check_relax import INPUT, Runs, own_lines
from check_newton import capsule

QUIET = ["-every", "0", "-progress", "0"]
NEWTON = ["-step", "newton"] + QUIET
# pure Newton (no pseudo-time shift) from a state next to a saddle: a shifted step would fall off it
PURE = NEWTON + ["-dt", "1e10"]
SPHERE = ["-domain", "24,24", "-cells", "48,48", "-symmetry", "z", "-shape0_type", "sphere", "-shape0_center", "0,0",
          "-shape0_radius", "10", "-m", "-0.05", "-kG", "0"]
# the reduced fusion scene (input/fusion_demo.opts): its grid for relax
FUSION_GRID = ["-geometry", "axisymmetric", "-domain", "14,30", "-cells", "21,45", "-symmetry", "z", "-kG", "-1"]


def weights(f):
    """ModelInner's weights of an r-z field file (midpoint rule, 2 pi r, the z-plane's factor 2)."""
    a = f["phi"].attrs
    nz, nr = f["phi"].shape
    hr, hz = a["domain0"] / a["cells0"], a["domain1"] / a["cells1"]
    r = (np.arange(nr) + 0.5) * hr
    return 2 * 2 * math.pi * np.outer(np.ones(nz), r) * hr * hz


def write_field(template, phi, path):
    """A field file -init accepts: the template's /phi with its grid attributes, new values."""
    with h5py.File(template) as f, h5py.File(path, "w") as g:
        f.copy("phi", g)
        g["phi"][...] = phi


def minimum(runs, check):
    """The relaxed capsule of check_newton.py is a minimum: index 0, its lowest eigenvalue positive,
    the eigenvector's Rayleigh quotient (recomputed) its eigenvalue, the modes readable and unit."""
    s, out = runs.relax(capsule(10) + NEWTON + ["-rtol", "1e-10", "-index", "3"])
    lam, rq = s["eigenvalues"], s["rayleigh_quotients"]
    # measured 2026-12-17 (the box 8 eps beyond the relaxed tip): 1.475e-4, 9.282e-4, 2.343e-3; RQ
    # within 4e-9; residuals 1e-8 (2.447e-3 in the box 1 eps shorter)
    gap = max(abs(q / l - 1) for q, l in zip(rq, lam))
    check(s["status"] == "converged" and s["index"] == 0 and len(lam) == 3 and lam[0] > 1e-5 and lam == sorted(lam) and gap < 1e-6
          and max(s["eigen_residuals"]) < 1e-7,
          "index, capsule R = 10: index %d, eigenvalues %s (need 0, the lowest > 1e-5, ascending), Rayleigh quotients within %.1e "
          "(need < 1e-6), residuals up to %.1e (need < 1e-7); %s %d iterations, %.2f s (the relax %.2f s)"
          % (s["index"], ", ".join("%.4g" % l for l in lam), gap, max(s["eigen_residuals"]), s["index_method"], s["index_its"],
             s["index_s"], s["wall_s"] - s["index_s"]))
    with h5py.File(os.path.join(out, "modes.h5")) as m, h5py.File(os.path.join(out, "final.h5")) as f:
        w = weights(f)
        names = sorted(m.keys())
        norms = [float((w * m[k][...] ** 2).sum()) for k in names]
        stored = [float(m[k].attrs["eigenvalue"]) for k in names]
    xmf = open(os.path.join(out, "modes.xmf")).read()
    check(names == ["mode_000", "mode_001", "mode_002"] and max(abs(n - 1) for n in norms) < 1e-10 and stored == lam
          and all(k in xmf for k in names),
          "index, modes.h5: datasets %s, quadrature norms %s (need 1), their eigenvalue attributes %s, modes.xmf names them"
          % (names, ", ".join("%.12f" % n for n in norms), "match" if stored == lam else "differ"))
    # An eigensolver cut short keeps the relax's result: SLEPc 3.18's Davidson stops at -eps_max_it
    # 50 with an error of its own, which the run takes as "not converged" (measured 2026-12-17:
    # summary written, index null, no modes.h5; before, a PETSc trace, then a crash, no summary).
    s, out = runs.relax(capsule(10) + NEWTON + ["-rtol", "1e-10", "-index", "3", "-eps_max_it", "50"])
    check(s["status"] == "converged" and s["index_complete"] is False and (s["index"] is None) == (len(s["eigenvalues"]) == 0)
          and os.path.exists(os.path.join(out, "modes.h5")) == (len(s["eigenvalues"]) > 0),
          "index, the eigensolver cut at 50 iterations: relax %s, summary written, index %s, index_complete %s, %d eigenvalues, modes.h5 %s "
          "(need converged, incomplete, null with no pairs, modes.h5 only with pairs)"
          % (s["status"], s["index"], s["index_complete"], len(s["eigenvalues"]), "written" if os.path.exists(os.path.join(out, "modes.h5")) else "absent"))


def forces_gradient(runs, grid, field_file):
    """The constrained gradient dEbar/dphi of a field, with its least-squares multipliers (vesicle forces)."""
    out = runs.folder()
    p = subprocess.run([runs.vesicle, "forces"] + grid + ["-init", field_file, "-out", out], capture_output=True, text=True)
    if p.returncode:
        raise RuntimeError("vesicle forces failed: " + p.stderr[-400:])
    with h5py.File(os.path.join(out, "forces.h5")) as f:
        return f["residual"][...]


def eigenpair(runs, check):
    """At a relaxed sphere, each eigenpair against the code's own constrained gradient (vesicle
    forces: the residual with least-squares multipliers, not the eigensolver's operator): its
    central difference along the mode is H v projected on the tangent space (the gradient stays
    orthogonal to dA/dphi and dV/dphi), so it must give back lambda v, and <v, H v> = lambda."""
    s, out = runs.relax(SPHERE + NEWTON + ["-rtol", "1e-10", "-index", "2"])
    final = os.path.join(out, "final.h5")
    with h5py.File(final) as f, h5py.File(os.path.join(out, "modes.h5")) as m:
        phi, w = f["phi"][...], weights(f)
        modes = [(m[k][...], float(m[k].attrs["eigenvalue"])) for k in sorted(m.keys())]
    grid = SPHERE[:6] + ["-m", "-0.05", "-kG", "0"]
    h = 1e-4  # the difference's truncation (h^2) and round-off (1e-16 |R| / h) both below 1e-10
    for i, (v, lam) in enumerate(modes):
        g = []
        for sign in (1, -1):
            p = os.path.join(runs.top, "perturbed_%d_%d.h5" % (i, sign > 0))
            write_field(final, phi + sign * h * v, p)
            g.append(forces_gradient(runs, grid, p))
        hv = (g[0] - g[1]) / (2 * h)
        rq = float((w * v * hv).sum())
        res = math.sqrt(float((w * (hv - lam * v) ** 2).sum())) / abs(lam)
        orth = abs(float((w * v).sum()))
        # measured 2026-12-16: lowest pair: RQ 2e-9 from lambda, residual 6e-5 of lambda
        check(abs(rq / lam - 1) < 1e-6 and res < 1e-3 and orth < 1e-10,
              "index, sphere, mode %d (lambda %.6g): the difference of the constrained gradient gives <v, H v> %.6g (rel. %.1e, need < 1e-6), "
              "||H v - lambda v|| %.1e of lambda (need < 1e-3), <v, 1> %.1e (need < 1e-10: tangent to the volume)"
              % (i, lam, rq, rq / lam - 1, res, orth))


def saddle_file(runs):
    """The climbing image of a short string of the demo's fusion scene (Newton's string): the
    string's saddle.h5."""
    out = runs.folder()
    cmd = [runs.vesicle, "string", "-options_file", os.path.join(INPUT, "fusion_demo.opts"),
                                                       "-images", "8", "-climb_rtol", "1e-1", "-steps", STRING_STEPS, "-string_ends_newton",
                                                       "-progress", "0", "-out", out]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode:
        raise RuntimeError("vesicle string failed: " + p.stderr[-400:])
    return os.path.join(out, "saddle.h5")


# iterations of the 8-image string: enough for the climbing image to be in Newton's basin of the saddle
STRING_STEPS = "300"


def saddle(runs, check):
    """Pure Newton from the climbing image lands on the saddle: index 1; started from the saddle
    plus or minus a small multiple of its unstable mode, it returns to it (a saddle is Newton's
    fixed point as much as a minimum is), each again of index 1; and on 2 ranks (ranks)."""
    climbing = saddle_file(runs)
    s, out = runs.relax(FUSION_GRID + PURE + ["-init", climbing, "-rtol", "1e-10", "-index", "3"])
    ranks(runs, check, climbing, s)
    lam = s["eigenvalues"]
    # measured 2026-12-16: E 1.1143458179, eigenvalues -1.598e-4, 1.943e-4, 8.287e-4
    check(s["status"] == "converged" and s["index"] == 1 and lam[0] < -1e-5 and lam[1] > 1e-5 and s["components"] == 1,
          "index, fusion saddle (R* = 10): Newton %s after %d iterations at E = %.10f, index %d, eigenvalues %s (need 1: one below -1e-5, "
          "the next above 1e-5); %s %d iterations, %.2f s"
          % (s["status"], s["steps"], s["E"], s["index"], ", ".join("%.4g" % l for l in lam), s["index_method"], s["index_its"], s["index_s"]))
    final = os.path.join(out, "final.h5")
    with h5py.File(final) as f, h5py.File(os.path.join(out, "modes.h5")) as m:
        phi, v = f["phi"][...], m["mode_000"][...]
    # 0.5 in the quadrature norm, max |dphi| 0.018: measured 2026-12-16, Newton returns from 0.05,
    # 0.2 and 0.5 on both sides (5 to 7 iterations) and falls to the dumbbell from +1.0; the
    # targets are the saddle's (a mode tangent to A and V still moves them at second order)
    a, targets = 0.5, ["-A0", repr(s["A0"]), "-V0", repr(s["V0"])]
    for sign in (1, -1):
        p = os.path.join(runs.top, "side_%d.h5" % (sign > 0))
        write_field(final, phi + sign * a * v, p)
        t, tout = runs.relax(FUSION_GRID + PURE + targets + ["-init", p, "-rtol", "1e-10", "-index", "1"])
        with h5py.File(os.path.join(tout, "final.h5")) as f:
            dist = math.sqrt(float((weights(f) * (f["phi"][...] - phi) ** 2).sum()))
        check(t["status"] == "converged" and t["index"] == 1 and abs(t["E"] / s["E"] - 1) < 1e-10 and dist < 1e-6,
              "index, saddle %s %.3g x the unstable mode (max |dphi| %.3f): Newton %s after %d iterations, E %.1e from the saddle's, L2 distance %.1e (need within 1e-10 "
              "and 1e-6), index %d, unstable eigenvalue %.6g" % ("+" if sign > 0 else "-", a, a * abs(v).max(), t["status"], t["steps"], t["E"] / s["E"] - 1, dist, t["index"],
                                                                  t["eigenvalues"][0]))


def ranks(runs, check, climbing, one):
    """The saddle's index and eigenvalues on 2 ranks (PCG-PFMG in the preconditioner, the fields
    split) are those on one, to the eigensolver's tolerance."""
    two, _ = runs.relax(FUSION_GRID + PURE + ["-init", climbing, "-rtol", "1e-10", "-index", "3"], ranks=2)
    gap = max(abs(a / b - 1) for a, b in zip(one["eigenvalues"], two["eigenvalues"]))
    # measured 2026-12-16: 1e-9 (the Davidson residual 1e-8 against eigenvalues 1e-4)
    check(one["index"] == two["index"] == 1 and gap < 1e-6 and two["solver"] == "pfmg",
          "index, fusion saddle on 1 and 2 ranks: index %d and %d, eigenvalues %s and %s, largest rel. difference %.1e (need 1, 1, < 1e-6)"
          % (one["index"], two["index"], one["eigenvalues"], two["eigenvalues"], gap))


def bad_input(runs, check):
    """-index K with K < 0, K too large or not a number: one line naming the key, exit 2, nothing written."""
    base = SPHERE + NEWTON + ["-steps", "2"]
    for what, k in (("negative", "-2"), ("above the cap", "33"), ("not a number", "two")):
        out = runs.folder()
        rc, _, err = runs.raw(base + ["-index", k, "-out", out])
        got = own_lines(err)
        check(rc == 2 and len(got) == 1 and got[0].startswith("vesicle: error: -index:") and not os.path.exists(out),
              "index bad input, %s (-index %s): exit %d, %s" % (what, k, rc, got[0] if got else "(no message)"))
    tiny = ["-domain", "4,4", "-cells", "4,4", "-symmetry", "z", "-shape0_type", "sphere", "-shape0_center", "0,0", "-shape0_radius", "2"]
    out = runs.folder()
    rc, _, err = runs.raw(tiny + NEWTON + ["-steps", "1", "-index", "12", "-out", out])
    got = own_lines(err)
    check(rc == 2 and len(got) == 1 and "-index:" in got[0] and "1 to 9" in got[0] and not os.path.exists(out),
          "index bad input, more pairs than the tangent space (16 cells, 2 constraints, 5 spare): exit %d, %s" % (rc, got[0] if got else "(no message)"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("vesicle")
    ap.add_argument("what", choices=["minimum", "eigenpair", "saddle", "bad-input"])
    ap.add_argument("--mpiexec", default="mpiexec --allow-run-as-root --oversubscribe -n")
    a = ap.parse_args()
    check, runs = Checks(), Runs(a.vesicle, shlex.split(a.mpiexec))
    try:
        {"minimum": minimum, "eigenpair": eigenpair, "saddle": saddle, "bad-input": bad_input}[a.what](runs, check)
    finally:
        runs.close()
    check.finish()


if __name__ == "__main__":
    main()
