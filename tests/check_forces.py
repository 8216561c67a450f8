#!/usr/bin/python3
"""Checks of `vesicle forces` (the force field f = -(dEbar/dphi) grad phi and the neck) through its
command line and output folder.

usage: check_forces.py VESICLE virtual-work|steady|neck|bad-input
virtual-work: the work of f on a displacement of the isolines is the change of Ebar: for a dilated
sphere and a translated one (the pair across a plane), int f . dx dV against the central difference
of `vesicle energy` of the displaced shapes (r-z and 3D). steady: f vanishes at a relaxed state to
its residual. neck: the neck read off shapes whose answer is known. Needs h5py and numpy.
Each check prints one line (ok/FAIL) and the run ends with 'N passed, N failed'.
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

from checks import Checks

try:
    import h5py
    import numpy as np
except ImportError:  # the tools' packages (tools/setup.sh installs them)
    print("check_forces.py needs python3-h5py and python3-numpy: run tools/setup.sh")
    sys.exit(1)


class Runs:
    def __init__(self, vesicle):
        self.vesicle, self.top, self.n = vesicle, tempfile.mkdtemp(prefix="vesicle-forces-"), 0

    def folder(self):
        self.n += 1
        return os.path.join(self.top, "run%d" % self.n)

    def raw(self, cmd, args):
        p = subprocess.run([self.vesicle, cmd] + args, capture_output=True, text=True)
        return p.returncode, p.stdout, p.stderr

    def forces(self, args):
        out = self.folder()
        rc, _, err = self.raw("forces", args + ["-out", out])
        if rc:
            raise RuntimeError("vesicle forces failed (%d): %s" % (rc, err.strip()[-400:]))
        return json.load(open(os.path.join(out, "summary.json"))), out

    def energy(self, args):
        rc, out, err = self.raw("energy", args + ["-json"])
        if rc:
            raise RuntimeError("vesicle energy failed (%d): %s" % (rc, err.strip()[-400:]))
        return json.loads(out)

    def close(self):
        shutil.rmtree(self.top, ignore_errors=True)


def grid(h5, name="phi"):
    """Cell centres and the whole-vesicle quadrature weight of the field file's grid."""
    a = h5[name].attrs
    axi = a["geometry"].decode() if isinstance(a["geometry"], bytes) else str(a["geometry"])
    n = [int(a["cells%d" % d]) for d in range(3) if "cells%d" % d in a]
    L = [float(a["domain%d" % d]) for d in range(len(n))]
    h = [L[d] / n[d] for d in range(len(n))]
    x = [(np.arange(n[d]) + 0.5) * h[d] for d in range(len(n))]
    if len(n) == 2:  # datasets are (z, r)
        z, r = np.meshgrid(x[1], x[0], indexing="ij")
        return axi, (r, z), 2 * math.pi * r * h[0] * h[1]
    zz, yy, xx = np.meshgrid(x[2], x[1], x[0], indexing="ij")
    return axi, (xx, yy, zz), np.full(xx.shape, h[0] * h[1] * h[2])


def work(out, dx, sym):
    """int f . dx dV over the whole vesicle (sym: the symmetry factor)."""
    with h5py.File(os.path.join(out, "forces.h5"), "r") as f:
        _, x, w = grid(f)
        force = f["force"][...]
    d = dx(*x)
    return sym * float(np.sum(w * sum(force[..., k] * d[k] for k in range(len(d)))))


def ebar(e, s):
    """E + gamma A + dp V with the forces' multipliers (the constants A0, V0 drop out of a difference)."""
    return e["E"] + (s["gamma"] or 0) * e["A"] + (s["dp"] or 0) * e["V"]


RZ_GRID = ["-geometry", "axisymmetric", "-domain", "16,24", "-symmetry", "z"]
RZ = RZ_GRID + ["-cells", "32,48", "-shape0_type", "sphere"]


def radial(*x):
    rho = np.sqrt(sum(c * c for c in x))
    return tuple(c / rho for c in x)


def virtual_work(runs, check):
    """dEbar = int f . dx dV for the dilation dx = x / |x| of a sphere's isolines (the paper's
    derivation of f), against the central difference of the energies of the dilated shapes: their
    difference is the compact scheme's, so it falls at fourth order (three grids in r-z without
    constraints, two with A and V held and in 3D)."""
    d = 1e-3
    cases = [
        ("r-z sphere R 8, no constraints", RZ_GRID + ["-shape0_type", "sphere", "-shape0_center", "0,0", "-constrain", "none"], ["32,48", "64,96", "128,192"], 8, 2, 2e-5),
        ("r-z sphere R 8, A and V held", RZ_GRID + ["-shape0_type", "sphere", "-shape0_center", "0,0"], ["32,48", "64,96"], 8, 2, 3e-4),
        ("3D octant sphere R 5", ["-geometry", "cartesian", "-domain", "10,10,10", "-symmetry", "x,y,z", "-shape0_type", "sphere", "-shape0_center", "0,0,0", "-constrain", "none"],
         ["20,20,20", "40,40,40"], 5, 8, 2e-4),
    ]
    for name, base, grids, R, sym, tol in cases:
        diffs = []
        for cells in grids:
            g = base + ["-cells", cells]
            s, out = runs.forces(g + ["-shape0_radius", "%.17g" % R])
            ep, em = runs.energy(g + ["-shape0_radius", "%.17g" % (R + d)]), runs.energy(g + ["-shape0_radius", "%.17g" % (R - d)])
            fd = (ebar(ep, s) - ebar(em, s)) / (2 * d)
            w = work(out, radial, sym)
            diffs.append(abs(w - fd))
            print("     %s, %s cells: int f . dx dV = %.8e, dEbar/dR by energies %.8e" % (name, cells, w, fd))
        if "held" in name:  # positive tension: the sphere would shrink, what holds it pushes out
            check(s["gamma"] > 0 and w > 0, "%s: tension gamma = %.3e > 0, and f holds it from outside: int f . x/|x| dV = %.4e > 0" % (name, s["gamma"], w))
        orders = [math.log2(diffs[k] / diffs[k + 1]) for k in range(len(diffs) - 1)]
        check(min(orders) > 3.5 and diffs[-1] < tol, "%s: virtual work - dEbar/dR = %s on %s cells: orders %s (need > 3.5; measured 4.0 to 4.4), finest %.1e (need < %.0e)"
              % (name, ", ".join("%.2e" % x for x in diffs), " / ".join(grids), ", ".join("%.2f" % o for o in orders), diffs[-1], tol))


def steady(runs, check):
    """A relaxed sphere: f vanishes to the relaxation's residual."""
    base = RZ + ["-shape0_center", "0,0", "-shape0_radius", "8"]
    s0, _ = runs.forces(base)
    out = runs.folder()
    rc, _, err = runs.raw("relax", base + ["-tol", "1e-12", "-rtol", "1e-9", "-steps", "4000", "-progress", "0", "-out", out])
    r = json.load(open(os.path.join(out, "summary.json")))
    s1, _ = runs.forces(RZ_GRID + ["-cells", "32,48", "-init", os.path.join(out, "final.h5")])
    check(rc == 0 and r["status"] == "converged", "relax of the sphere: %s in %d steps, residual %.2e" % (r["status"], r["steps"], r["residual"]))
    check(s1["residual"] <= r["residual"] * (1 + 1e-6) and s1["force_l2"] < 1e-6 * s0["force_l2"],
          "relaxed sphere: ||dEbar/dphi|| %.2e (relax's %.2e: the least-squares multipliers can only lower it), ||f|| %.2e = %.1e of the unrelaxed profile's %.2e (need < 1e-6)"
          % (s1["residual"], r["residual"], s1["force_l2"], s1["force_l2"] / s0["force_l2"], s0["force_l2"]))
    # -run reads the run folder's keys (run.opts) and its final field: the same forces as given by hand
    s2, _ = runs.forces(["-run", out])
    same = [k for k in ("residual", "force_l2") if s2[k] == s1[k]]
    check(same == ["residual", "force_l2"], "forces -run of the relaxed run = forces -init of its final.h5 with its keys: residual %.6e / %.6e, ||f|| %.6e / %.6e (need equal)"
          % (s2["residual"], s1["residual"], s2["force_l2"], s1["force_l2"]))


# the phase-field neck energy of neck()'s capsule over its sharp value, less 1 (measured 2026-12-21)
NECK_OFFSET = 0.14707


def neck(runs, check):
    """The neck of a modulated capsule, radius R (1 + a cos(2 pi z / w)) with the waist on the plane:
    its contour is exactly that surface, so the waist radius R (1 - a), the inflection z = w/4 where
    the Gaussian curvature changes sign and the sharp neck energy (1/2) s / sqrt(1 + s^2), s = 2 pi R
    a / w, are known; a sphere and two separate spheres have no neck."""
    R, a, w = 12.0, 0.3, 40.0
    cap = ["-geometry", "axisymmetric", "-domain", "22,68", "-cells", "44,136", "-symmetry", "z", "-shape0_type", "capsule", "-shape0_center", "0,20",
           "-shape0_radius", "%g" % R, "-shape0_length", "60", "-shape0_modulation", "%g,%g" % (a, w)]
    s, _ = runs.forces(cap)
    sl = 2 * math.pi * R * a / w
    exact = 0.5 * sl / math.sqrt(1 + sl * sl)
    check(s["neck"] and abs(s["neck_r"] - R * (1 - a)) < 0.01 and abs(s["neck_z"]) < 1e-9,
          "modulated capsule: neck radius %.5f at z = %.1e, exact %.5f (need within 0.01 eps; measured 1.7e-3)" % (s["neck_r"], s["neck_z"], R * (1 - a)))
    check(abs(s["neck_Z"] - w / 4) < 0.05, "its boundary, where the Gaussian density changes sign, at Z = %.4f: the inflection w/4 = %.4f (need within 0.05)" % (s["neck_Z"], w / 4))
    check(abs(s["E_G_neck_sharp"] / exact - 1) < 1e-3, "the sharp neck energy from the contour %.6f, exact %.6f (need within 1e-3; measured 2.5e-4)" % (s["E_G_neck_sharp"], exact))
    # the phase field's own neck energy needs the tanh profile normal to the surface; this one is
    # tanh of the radial distance (steeper where the surface tilts), which puts it a fixed 14.7 %
    # above the sharp value: measured 2026-12-21, +14.707 % here (0.28231483 against 0.24611745),
    # +14.877 % at h = eps/4 (88 x 272 cells), +14.685 % at R = 24 (the whole scene scaled by 2):
    # an offset of the profile, not a discretization error, which moves by 0.17 points over h and
    # R; the bound is 3 times that about the measured offset (the relaxed dumbbell of the reduced
    # string compares the two at a relaxed profile: tests/check_string.py)
    rel = s["E_G_neck"] / exact - 1
    check(abs(rel - NECK_OFFSET) < 0.005, "its phase-field neck energy %.6f against the sharp %.6f: %+.3f %% (need %+.1f +- 0.5 %%, the tanh-of-radius "
          "profile's measured offset)" % (s["E_G_neck"], exact, 100 * rel, 100 * NECK_OFFSET))
    sphere, _ = runs.forces(RZ + ["-shape0_center", "0,0", "-shape0_radius", "8"])
    pair, _ = runs.forces(RZ + ["-shape0_center", "0,9", "-shape0_radius", "7"])
    check(not sphere["neck"] and not pair["neck"], "a sphere has no neck (%s), nor two separate spheres (%s)" % (sphere["neck"], pair["neck"]))


def bad_input(runs, check):
    base = RZ + ["-shape0_center", "0,0", "-shape0_radius", "8"]
    cases = [("no folder", base, "-out: expected the output folder"),
             ("a bad eps_nm", base + ["-eps_nm", "-1"], "-eps_nm: expected the interface width eps in nm (> 0)"),
             ("a missing file", RZ_GRID + ["-cells", "32,48", "-init", os.path.join(runs.top, "none.h5")], "-init: cannot read")]
    for name, args, want in cases:
        out = runs.folder()
        rc, _, err = runs.raw("forces", args + (["-out", out] if name != "no folder" else []))
        lines = [l for l in err.splitlines() if l.strip()]
        check(rc == 2 and len(lines) == 1 and want in lines[0] and not os.path.exists(out), "bad input: %-16s exit %d: %s" % (name, rc, lines[0] if len(lines) == 1 else repr(err[:300])))
    out = runs.folder()
    os.makedirs(out)
    rc, _, err = runs.raw("forces", base + ["-out", out])
    check(rc == 2 and err.strip() == "vesicle: error: -out: '%s' exists; expected a new folder" % out and os.listdir(out) == [],
          "an existing -out folder is refused, left empty, and no -restart is suggested (forces has none): %s" % err.strip())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("vesicle")
    ap.add_argument("what", choices=["virtual-work", "steady", "neck", "bad-input"])
    a = ap.parse_args()
    runs = Runs(a.vesicle)
    check = Checks()
    try:
        {"virtual-work": virtual_work, "steady": steady, "neck": neck, "bad-input": bad_input}[a.what](runs, check)
    finally:
        runs.close()
    check.finish()


if __name__ == "__main__":
    main()
