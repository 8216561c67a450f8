#!/usr/bin/python3
"""End-to-end checks of `vesicle energy` through its command line and JSON output.

usage: check_energy.py VESICLE regression|gauss-bonnet|ranks|bad-input|plane|blend|kg-field [--mpiexec "CMD -n"]
Each check prints one line (ok/FAIL) and the run ends with 'N passed, N failed'.
"""
import argparse
import json
import math
import os
import shlex
import shutil
import subprocess
import tempfile

from checks import Checks

HERE = os.path.dirname(os.path.abspath(__file__))
SHAPES_RZ = {  # the reference fields of tests/reference/energies.json, as scene keys
    "sphere": ["-shape0_type", "sphere", "-shape0_center", "0,20", "-shape0_radius", "10"],
    "torus": ["-shape0_type", "torus", "-shape0_center", "0,20", "-shape0_radius", "20,10"],
    "cylinder": ["-shape0_type", "cylinder", "-shape0_radius", "10"],
}
OCTANT = ["-geometry", "cartesian", "-domain", "20,20,20", "-shape0_type", "sphere",
          "-shape0_center", "0,0,0", "-shape0_radius", "10"]
PAPER_SPHERE_EG = -5.000525e-1  # the paper's Table, spectral on 80 x 80
KEYS = ("E_B", "E_G", "A", "V")
# energies.json holds 10 significant digits, whose rounding is up to 5e-10 relative (measured
# 2026-12-16: at most 3.9e-10): 1e-9. The torus' and the cylinder's E_G are round-off, in the
# reference (up to 2.2e-16) as here (up to 5.3e-17): 1e-15 absolute.
REF_REL, REF_ABS = 1e-9, 1e-15
# |E_G| of a shape with no Gaussian energy (torus, cylinder) in r-z: round-off of a sum that
# cancels; measured 2026-12-16 at most 5.3e-17 (c4, 40 to 160 cells), 1.4e-17 (spectral torus),
# 0 (cylinder); the reference's own values of the same sums reach 2.2e-16
ROUNDOFF_EG = 1e-15



def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def energy(vesicle, args, mpi=None):
    rc, out, err = run((mpi or []) + [vesicle, "energy", "-json"] + args)
    if rc != 0:
        raise RuntimeError("vesicle failed (%d): %s" % (rc, err.strip()))
    return json.loads(out)  # exactly one object, or this raises


def close(a, b, rel, absol):
    return abs(a - b) <= max(rel * abs(b), absol)


def regression(vesicle, check):
    ref = json.load(open(os.path.join(HERE, "reference", "energies.json")))
    for e in ref["axisymmetric"]:
        n = e["cells"]
        args = ["-domain", "40,40", "-cells", "%d,%d" % tuple(n), "-fd", e["scheme"]] + SHAPES_RZ[e["shape"]]
        got = energy(vesicle, args)
        worst = max(abs(got[k] - e[k]) / max(abs(e[k]), 1e-4) for k in KEYS)
        ok = all(close(got[k], e[k], REF_REL, REF_ABS) for k in KEYS)
        check(ok, "reference r-z %-8s %-8s %3dx%-3d E_B %.10f E_G %+.10f (max rel. diff %.1e, need 1e-9 or 1e-15 abs.)"
              % (e["shape"], e["scheme"], n[0], n[1], got["E_B"], got["E_G"], worst))
        if e["scheme"] == "spectral" and n == [80, 80]:
            if e["shape"] == "sphere":
                check(abs(got["E_G"] - PAPER_SPHERE_EG) <= 5e-8,
                      "paper's Table: spectral sphere E_G %.7e (paper -5.000525e-1)" % got["E_G"])
            else:
                check(abs(got["E_G"]) < ROUNDOFF_EG, "paper's Table: spectral %s |E_G| = %.1e < 1e-15 (round-off)" % (e["shape"], abs(got["E_G"])))
    for e in ref["cartesian"]:
        n = e["cells"]
        base = OCTANT + ["-cells", "%d,%d,%d" % tuple(n), "-fd", e["scheme"]]
        for sym, factor in ((["-symmetry", "x,y,z"], 8), ([], 1)):
            got = energy(vesicle, base + sym)
            worst = max(abs(got[k] - factor * e[k]) / abs(factor * e[k]) for k in KEYS)
            ok = all(close(got[k], factor * e[k], REF_REL, REF_ABS) for k in KEYS)
            check(ok, "reference 3D octant sphere %-8s %d^3 %s E_B %.10f E_G %+.10f (max rel. diff %.1e, need 1e-9)"
                  % (e["scheme"], n[0], "whole sphere (x8)" if sym else "octant alone    ", got["E_B"], got["E_G"], worst))


def orders(errs):
    return [math.log2(errs[i] / errs[i + 1]) for i in range(len(errs) - 1)]


def gauss_bonnet(vesicle, check):
    """E_G -> -1/2 per genus-0 component and 0 for tori as h -> 0 (c4, corrected quadrature)."""
    rz = [("sphere", -0.5, ["-domain", "40,40"], (40, 40), SHAPES_RZ["sphere"]),
          ("capsule", -0.5, ["-domain", "30,80"], (30, 80),
           ["-shape0_type", "capsule", "-shape0_center", "0,40", "-shape0_radius", "10", "-shape0_length", "20"]),
          ("two spheres", -1.0, ["-domain", "30,80"], (30, 80),
           ["-shape0_type", "sphere", "-shape0_center", "0,25", "-shape0_radius", "10",
            "-shape1_type", "sphere", "-shape1_center", "0,55", "-shape1_radius", "10"])]
    for name, exact, dom, L, shape in rz:
        errs = []
        for h in (1.0, 0.5, 0.25):
            cells = "%d,%d" % (round(L[0] / h), round(L[1] / h))
            errs.append(abs(energy(vesicle, dom + ["-cells", cells, "-quadrature", "corrected"] + shape)["E_G"] - exact))
        p = orders(errs)
        check(min(p) >= 3.8 and errs[-1] < 1e-4,
              "Gauss-Bonnet r-z %-11s E_G -> %+.1f: errors %.2e %.2e %.2e at h = 1, 1/2, 1/4, orders %.2f %.2f (need >= 3.8, last < 1e-4)"
              % (name, exact, errs[0], errs[1], errs[2], p[0], p[1]))
    worst = 0.0
    for n in (40, 80, 160):
        worst = max(worst, abs(energy(vesicle, ["-domain", "40,40", "-cells", "%d,%d" % (n, n)] + SHAPES_RZ["torus"])["E_G"]))
    check(worst < ROUNDOFF_EG, "Gauss-Bonnet r-z torus: |E_G| <= %.1e on 40, 80, 160 cells (need < 1e-15, round-off)" % worst)
    cart = [("octant sphere", -0.5, ["-domain", "20,20,20"], (20, 20, 20),
             ["-shape0_type", "sphere", "-shape0_center", "0,0,0", "-shape0_radius", "10"]),
            ("torus (1/8)", 0.0, ["-domain", "36,36,16"], (36, 36, 16),
             ["-shape0_type", "torus", "-shape0_center", "0,0,0", "-shape0_radius", "20,8"])]
    for name, exact, dom, L, shape in cart:
        errs = []
        for h in (1.0, 0.5, 0.25):
            cells = ",".join(str(round(x / h)) for x in L)
            errs.append(abs(energy(vesicle, ["-geometry", "cartesian", "-symmetry", "x,y,z", "-cells", cells] + dom + shape)["E_G"] - exact))
        p = orders(errs)
        check(min(p) >= 3.8 and errs[-1] < 1e-4,
              "Gauss-Bonnet 3D  %-13s E_G -> %+.1f: errors %.2e %.2e %.2e at h = 1, 1/2, 1/4, orders %.2f %.2f (need >= 3.8, last < 1e-4)"
              % (name, exact, errs[0], errs[1], errs[2], p[0], p[1]))


def ranks(vesicle, check, mpi):
    """One rank and two ranks (split along each direction) give the same energies."""
    cases = [("r-z sphere 40x40 " + fd, ["-domain", "40,40", "-cells", "40,40", "-fd", fd] + SHAPES_RZ["sphere"], 2)
             for fd in ("c4", "e2")]
    cases += [("r-z torus 40x40 c4", ["-domain", "40,40", "-cells", "40,40"] + SHAPES_RZ["torus"], 2),
              ("r-z sphere corrected m=0.1", ["-domain", "40,40", "-cells", "40,40", "-quadrature", "corrected", "-m", "0.1"] + SHAPES_RZ["sphere"], 2),
              ("3D octant sphere 20^3 c4", OCTANT + ["-cells", "20,20,20", "-symmetry", "x,y,z"], 3),
              ("3D octant sphere 20^3 e2", OCTANT + ["-cells", "20,20,20", "-fd", "e2"], 3),
              ("r-z sphere k_G ball patch", ["-domain", "40,40", "-cells", "40,40", "-kG_patch0_type", "ball", "-kG_patch0_center", "0,28",
                                             "-kG_patch0_dkG", "0.7", "-kG_patch0_radius", "4"] + SHAPES_RZ["sphere"], 2),
              ("3D octant k_G cylinder patch", OCTANT + ["-cells", "20,20,20", "-symmetry", "x,y,z", "-kG_patch0_type", "cylinder",
                                                        "-kG_patch0_center", "0,0,0", "-kG_patch0_axis", "x", "-kG_patch0_dkG", "0.7"], 3)]
    for name, args, dim in cases:
        one = energy(vesicle, args)
        for d in "xyz"[:dim]:
            two = energy(vesicle, args + ["-da_processors_" + d, "2"], mpi + ["2"])
            diff = max(abs(two[k] - one[k]) / max(abs(one[k]), 1e-2) for k in KEYS)
            ok = two["ranks"] == 2 and all(close(two[k], one[k], 1e-12, 1e-14) for k in KEYS)
            check(ok, "ranks %-28s split along %s: 2 ranks = 1 rank, max rel. diff %.1e (need 1e-12, 1e-14 abs.)" % (name, d, diff))
    rc, out, err = run(mpi + ["2", vesicle, "energy", "-cells", "3,3"] + SHAPES_RZ["sphere"])
    check(rc != 0 and "too small for 2 ranks" in err and not out, "ranks: a 3x3 grid on 2 ranks is refused: %s" % first_error(err))
    rc, out, err = run(mpi + ["2", vesicle, "energy", "-fd", "spectral"] + SHAPES_RZ["sphere"])
    check(rc != 0 and "-fd: spectral runs on one rank" in err and not out, "ranks: spectral on 2 ranks is refused: %s" % first_error(err))


def plane(vesicle, check):
    """A flat membrane (-shape0_type plane: the half-space below z = 8) across the r-z box [0,16] x
    [0,36] and the 3D box [0,10]^2 x [0,20]: its area is the box's cross-section to fourth order on
    three grids, E_B falls to 0, E_G is 0, and V is the half-space's within the tanh tail's cut at
    the mirror z = 0 (measured 2026-12-24: A -7.2e-4, -4.1e-5, -2.5e-6 at h = 2/3, 1/3, 1/6, orders
    4.15, 4.04; E_B 1.6e-7 at the finest; V 1.08e-6)."""
    for name, base, cells, cross, zp in (
            ("r-z", ["-domain", "16,36", "-shape0_type", "plane", "-shape0_center", "0,8"], ["24,54", "48,108", "96,216"], math.pi * 256, 8),
            ("3D", ["-geometry", "cartesian", "-domain", "10,10,20", "-shape0_type", "plane", "-shape0_center", "5,5,8"], ["15,15,30", "30,30,60", "60,60,120"], 100.0, 8)):
        runs = [energy(vesicle, base + ["-cells", c]) for c in cells]
        errs = [abs(r["A"] / cross - 1) for r in runs]
        orders = [math.log2(errs[k] / errs[k + 1]) for k in range(2)]
        dv = abs(runs[-1]["V"] / (cross * zp) - 1)
        check(min(orders) >= 3.8 and runs[-1]["E_B"] < 1e-5 and all(r["E_G"] == 0 for r in runs) and dv < 2e-6,
              "plane %-4s A against the cross-section %.2e %.2e %.2e, orders %.2f %.2f (need >= 3.8), E_B %.1e at the finest (need < 1e-5), "
              "E_G %g (need 0), V against the half-space %.1e (need < 2e-6)" % (name, errs[0], errs[1], errs[2], orders[0], orders[1], runs[-1]["E_B"], runs[-1]["E_G"], dv))


def blend(vesicle, check):
    """-shapes_blend K: the saved field of a sphere (R 10 at z 20) and the plane z = 8 is the tanh of
    the smooth union of their exact distances at every cell centre (to round-off), and the neck it
    draws on the axis joins them once K exceeds twice the gap (2 eps): the mid-gap value
    tanh((K/4 - 1)/sqrt 2) changes sign at K = 4, read between the cell centres 2/3 eps apart
    (K = 3.5 and 4.5 on either side)."""
    import h5py
    import numpy as np
    tmp = tempfile.mkdtemp(prefix="vesicle-blend-")
    scene = ["-domain", "16,36", "-cells", "24,54", "-shape0_type", "sphere", "-shape0_center", "0,20", "-shape0_radius", "10",
             "-shape1_type", "plane", "-shape1_center", "0,8"]
    r, z = np.meshgrid((np.arange(24) + 0.5) * 16 / 24, (np.arange(54) + 0.5) * 36 / 54)
    a, b = 10 - np.hypot(r, z - 20), 8 - z
    try:
        for K in (0.0, 3.5, 4.5, 12.0):
            path = os.path.join(tmp, "k%g.h5" % K)
            rc, _, err = run([vesicle, "energy"] + scene + ["-shapes_blend", repr(K), "-save", path])
            if rc:
                check(False, "-shapes_blend %g: exit %d %s" % (K, rc, err.strip()[:100]))
                continue
            with h5py.File(path, "r") as f:
                phi = f["phi"][...]
            t = np.maximum(K - np.abs(a - b), 0)
            want = np.tanh((np.maximum(a, b) + (t * t / (4 * K) if K else 0)) / np.sqrt(2))
            # on the axis at mid-gap (z = 9, between cell centres 8.67 and 9.33): the neck's sign
            mid = np.interp(9.0, z[:, 0], phi[:, 0])
            check(np.max(np.abs(phi - want)) <= 1e-14 and (mid > 0) == (K > 4),
                  "-shapes_blend %-4g the field against the smooth union of the exact distances %.1e (need 1e-14); mid-gap on the axis %+.3f (need > 0 only for K > 4)"
                  % (K, np.max(np.abs(phi - want)), mid))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


# E_G of a diffuse tanh profile with k_G / k a field, in 8 pi k (eps = 1): the level-set averages
# of the sharp integral (1/8 pi) int k K dA that the phase field converges to, computed
# independently with spectral r-z grids (tools/report/2026-12-24-kG-field.md, section 3; the
# session's refs.py, 10 digits, agreeing to 1e-9 on three grids). The sphere has R = 10.
KG_REFS = [
    ("sphere, k_G step -1 + 0.5 tanh((z - 3)/2)", -0.5751878064, SHAPES_RZ["sphere"],
     ["-kG", "-1.5", "-kG_patch0_type", "slab", "-kG_patch0_center", "0,123", "-kG_patch0_radius", "100",
      "-kG_patch0_width", "2", "-kG_patch0_dkG", "1"]),
    ("sphere, polar cap pi/3 of -0.5 in -1, w 2", -0.4375792555, SHAPES_RZ["sphere"],
     ["-kG", "-1", "-kG_patch0_type", "slab", "-kG_patch0_center", "0,125", "-kG_patch0_radius", "100",
      "-kG_patch0_width", "2", "-kG_patch0_dkG", "0.5"]),
    ("torus 10,5, -0.5 outside r = 10, -1 in, w 1", 0.2455336157,
     ["-shape0_type", "torus", "-shape0_center", "0,20", "-shape0_radius", "10,5"],
     ["-kG", "-0.5", "-kG_patch0_type", "cylinder", "-kG_patch0_radius", "10", "-kG_patch0_width", "1", "-kG_patch0_dkG", "-0.5"]),
]


def kg_field(vesicle, check):
    """k_G / k as a field: E_G against the exact references at order 4 on three grids; a linear
    k_G from a file, whose slope drops out of a sphere's E_G exactly (E_G = a/2 for every level set,
    so the ratio to k_G = -1 is 0.8 to round-off; this one sees the file read in its layout, not
    grad k_G, which E_G does not use); a patch on 2 ranks is checked in ranks."""
    dom = ["-domain", "20,40", "-quadrature", "corrected"]
    for name, ref, shape, field in KG_REFS:
        errs = [abs(energy(vesicle, dom + ["-cells", "%d,%d" % (n, 2 * n)] + shape + field)["E_G"] - ref) for n in (20, 40, 80)]
        p = orders(errs)
        check(min(p) >= 3.8 and errs[-1] < 1e-4,
              "k_G field %-44s E_G -> %+.10f: errors %.2e %.2e %.2e at h = 1, 1/2, 1/4, orders %.2f %.2f (need >= 3.8, last < 1e-4)"
              % (name, ref, errs[0], errs[1], errs[2], p[0], p[1]))
    import h5py
    import numpy
    tmp = tempfile.mkdtemp(prefix="vesicle-kg-")
    worst, said = 0.0, []
    for n in (20, 40, 80):
        grid = dom + ["-cells", "%d,%d" % (n, 2 * n)] + SHAPES_RZ["sphere"]
        path = os.path.join(tmp, "k%d.h5" % n)
        rc, _, err = run([vesicle, "energy"] + grid + ["-kG_patch0_type", "ball", "-kG_patch0_dkG", "0", "-save", path])
        if rc != 0:
            raise RuntimeError("vesicle energy -save failed (%d): %s" % (rc, err.strip()[-300:]))
        with h5py.File(path, "r+") as f:  # the saved /kG (natural order: z rows, r columns) made linear in z
            z = (numpy.arange(2 * n) + 0.5) * 40.0 / (2 * n)
            f["kG"][...] = (-0.8 + 0.05 * (z - 20))[:, None] * numpy.ones((1, n))
        lin = energy(vesicle, grid + ["-kG_file", path])
        const = energy(vesicle, grid)
        said.append((lin["kG_field"], lin["kG"]))
        worst = max(worst, abs(lin["E_G"] / const["E_G"] - 0.8))
    check(said == [("file", None)] * 3, "k_G field from a file: the energy says so, and prints no constant k_G (%s)" % said)
    check(worst < 1e-13, "k_G field from a file, linear -0.8 + 0.05 (z - z_c) on a sphere: E_G / E_G(-1) - 0.8 at most %.1e on 3 grids (need < 1e-13)" % worst)
    shutil.rmtree(tmp)
    # an edge on fewer than 3 cells is warned, once, naming the key; on 3 it runs silent
    rz = dom + SHAPES_RZ["sphere"] + ["-kG_patch1_type", "ball", "-kG_patch1_center", "0,20", "-kG_patch1_radius", "4", "-kG_patch1_dkG", "0.5"]
    said = [run([vesicle, "energy"] + rz + ["-cells", cells])[1:] for cells in ("40,80", "60,120")]
    warn = [line for line in said[0][1].splitlines() if line.startswith("warning:")]
    check(len(warn) == 1 and "-kG_patch1_width" in warn[0] and "2 cells" in warn[0] and said[1][1] == "" and said[0][0] and said[1][0],
          "k_G field: an edge of 1 eps on 2 cells warned once (%s); on 3 cells silent (%r)" % (warn[0] if warn else "no warning", said[1][1]))


def first_error(err):
    lines = [l for l in err.splitlines() if l.startswith("vesicle: error:")]
    return lines[0] if lines else repr(err[:200])


def bad_input(vesicle, check):
    """Each mistake: one line on stderr naming the key, non-zero exit, nothing on stdout, no file."""
    tmp = tempfile.mkdtemp(prefix="vesicle-bad-")
    good = os.path.join(tmp, "good.h5")
    sphere = ["-domain", "40,40", "-cells", "40,40"] + SHAPES_RZ["sphere"]
    rc, _, err = run([vesicle, "energy"] + sphere + ["-save", good])
    check(rc == 0 and os.path.exists(good), "bad-input setup: -save writes a field (%s)" % err.strip()[:80])
    saved = energy(vesicle, ["-domain", "40,40", "-cells", "40,40", "-init", good])
    direct = energy(vesicle, sphere)
    check(all(saved[k] == direct[k] for k in KEYS), "-init of a saved field gives the same energies bit for bit")
    text = os.path.join(tmp, "notes.txt")
    open(text, "w").write("not hdf5\n")
    cases = [
        ("unknown key", sphere + ["-cels", "40,40"], "-cels: unknown key"),
        ("misspelt shape key", sphere + ["-shape0_radus", "10"], "-shape0_radus: unknown key"),
        ("missing value", sphere + ["-cells"], "-cells: missing value"),
        ("missing value mid-line", ["-cells", "-fd", "c4"] + SHAPES_RZ["sphere"], "-cells: missing value"),
        ("non-numeric", sphere + ["-kG", "abc"], "-kG: expected a number"),
        ("non-numeric list", sphere + ["-domain", "40,x"], "-domain: expected comma-separated numbers"),
        ("negative cells", SHAPES_RZ["sphere"] + ["-cells", "-40,40"], "-cells: expected positive integers"),
        ("fractional cells", SHAPES_RZ["sphere"] + ["-cells", "40.5,40"], "-cells: expected positive integers"),
        ("negative domain", SHAPES_RZ["sphere"] + ["-domain", "40,-1"], "-domain: expected positive lengths"),
        ("cells count for r-z", SHAPES_RZ["sphere"] + ["-cells", "40,40,40"], "-cells: expected nr,nz"),
        ("domain count for 3D", ["-geometry", "cartesian", "-domain", "40,40", "-shape0_type", "sphere"], "-domain: expected Lx,Ly,Lz"),
        ("unknown choice", sphere + ["-fd", "c6"], "-fd: expected c4|e2|spectral"),
        ("negative skip threshold", sphere + ["-skip_bulk", "-1e-12"], "-skip_bulk: expected a threshold >= 0"),
        ("unknown geometry", sphere + ["-geometry", "spherical"], "-geometry: expected axisymmetric|cartesian"),
        ("negative radius", ["-shape0_type", "sphere", "-shape0_radius", "-3"], "-shape0_radius: expected positive radii"),
        ("torus radius count", ["-shape0_type", "torus", "-shape0_radius", "10"], "-shape0_radius: expected R,r"),
        ("shape key without type", sphere + ["-shape1_radius", "5"], "-shape1_radius: no -shape1_type"),
        ("a blend of one shape", sphere + ["-shapes_blend", "4"], "-shapes_blend: joins shapes, expected two or more"),
        ("a negative blend", sphere + ["-shape1_type", "plane", "-shapes_blend", "-1"], "-shapes_blend: expected a width >= 0"),
        ("modulated sphere", ["-shape0_type", "sphere", "-shape0_modulation", "0.1,10"], "-shape0_modulation: only a cylinder or a capsule"),
        ("modulation amplitude", ["-shape0_type", "capsule", "-shape0_modulation", "1.5,10"], "-shape0_modulation: expected amplitude,wavelength"),
        ("off-axis r-z centre", ["-shape0_type", "sphere", "-shape0_center", "5,20"], "-shape0_center: axisymmetric shapes are centred on the axis"),
        ("shape outside the domain", ["-shape0_type", "sphere", "-shape0_center", "0,100", "-shape0_radius", "10"], "-shape0_type: this sphere has no cell centre inside the domain"),
        ("symmetry r in r-z", sphere + ["-symmetry", "r"], "-symmetry: expected z"),
        ("symmetry axis name", ["-geometry", "cartesian", "-symmetry", "w", "-shape0_type", "sphere"], "-symmetry: expected a list of x, y, z"),
        ("no initial field", ["-cells", "40,40"], "no initial field"),
        ("grid too small", ["-cells", "1,40"] + SHAPES_RZ["sphere"], "-cells: a 1 x 40 grid is too small for 1 ranks"),
        ("unreadable -init", ["-cells", "40,40", "-init", os.path.join(tmp, "missing.h5")], "-init: cannot read"),
        ("-init not HDF5", ["-cells", "40,40", "-init", text], "is not an HDF5 file"),
        ("-init on another grid", ["-domain", "40,40", "-cells", "80,80", "-init", good], "was written on another grid"),
        ("-init of another geometry", ["-geometry", "cartesian", "-cells", "40,40,40", "-init", good], "was written on another grid"),
        ("-init with shapes", sphere + ["-init", good], "-init: the field comes either from -init or from shapes"),
        ("unreadable options file", ["-options_file", os.path.join(tmp, "none.opts")], "-options_file: cannot read"),
        ("unwritable -save", sphere + ["-save", os.path.join(tmp, "no", "dir.h5")], "-save: cannot write"),
        ("patch without strength", sphere + ["-kG_patch0_type", "ball"], "-kG_patch0_dkG: missing"),
        ("patch edge below h / 2", sphere + ["-kG_patch0_type", "ball", "-kG_patch0_dkG", "1", "-kG_patch0_width", "0.2"], "-kG_patch0_width: expected an edge at least half the grid spacing"),
        ("patch radius <= 0", sphere + ["-kG_patch0_type", "ball", "-kG_patch0_dkG", "1", "-kG_patch0_radius", "0"], "-kG_patch0_radius: expected a positive radius"),
        ("ball patch with an axis", sphere + ["-kG_patch0_type", "ball", "-kG_patch0_dkG", "1", "-kG_patch0_axis", "z"], "-kG_patch0_axis: a ball has no axis"),
        ("r-z slab along x", sphere + ["-kG_patch0_type", "slab", "-kG_patch0_dkG", "1", "-kG_patch0_axis", "x"], "-kG_patch0_axis: axisymmetric patches have the z axis"),
        ("patch cut by a mirror", sphere + ["-kG_patch0_type", "ball", "-kG_patch0_dkG", "1", "-kG_patch0_center", "0,3"], "-kG_patch0_center: the patch meets the mirror face z0 off its centre"),
        ("patch key without type", sphere + ["-kG_patch2_dkG", "1"], "-kG_patch2_dkG: no -kG_patch2_type"),
        ("k_G file and patches", sphere + ["-kG_patch0_type", "ball", "-kG_patch0_dkG", "1", "-kG_file", good], "-kG_file: the field comes either from a file or from patches"),
        ("k_G file and -kG", sphere + ["-kG", "-1", "-kG_file", good], "-kG: the file -kG_file gives k_G / k everywhere"),
        ("k_G file without /kG", sphere + ["-kG_file", good], "-kG_file: '%s' has no field /kG" % good),
    ]
    for name, args, want in cases:
        out_file = os.path.join(tmp, "out.h5")
        extra = [] if "-save" in args else ["-save", out_file]
        rc, out, err = run([vesicle, "energy"] + args + extra)
        lines = [l for l in err.splitlines() if l.strip()]
        ok = rc != 0 and len(lines) == 1 and lines[0].startswith("vesicle: error: ") and want in lines[0] \
            and not out and not os.path.exists(out_file) and not os.path.exists(out_file + ".tmp")
        check(ok, "bad input: %-26s exit %d: %s" % (name, rc, lines[0] if len(lines) == 1 else repr(err[:300])))
    # a shape near a wall that mirrors it is warned, once (a sphere 2 eps off a wall fused with
    # its mirror image in a k_G = 0 merge); on a symmetry plane, or 8 eps off, it is not
    near = ["-domain", "40,40", "-cells", "40,40", "-shape0_type", "sphere", "-shape0_center", "0,12", "-shape0_radius", "10"]
    rc, out, err = run([vesicle, "energy"] + near)
    lines = [l for l in err.splitlines() if l.strip()]
    check(rc == 0 and len(lines) == 1 and "2 eps from the wall z = 0" in lines[0] and "-symmetry" in lines[0],
          "a sphere 2 eps from a wall: warned once, exit %d: %s" % (rc, lines[0] if len(lines) == 1 else repr(err[:300])))
    quiet = [run([vesicle, "energy"] + near + ["-symmetry", "z"])[2], run([vesicle, "energy"] + sphere)[2]]
    check(all(not e.strip() for e in quiet), "the same sphere on a symmetry plane, and one 10 eps off the walls: no warning (%r)" % quiet)
    rc, out, err = run([vesicle, "energy", "--help"])
    check(rc == 0 and "-shape<N>_radius" in out and "default" in out, "--help lists the keys with defaults")
    shutil.rmtree(tmp)
    rc, out, err = run([vesicle, "fly"])
    check(rc != 0 and "unknown command" in err, "unknown command refused: %s" % err.strip())


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("vesicle")
    ap.add_argument("what", choices=["regression", "gauss-bonnet", "ranks", "bad-input", "plane", "blend", "kg-field"])
    ap.add_argument("--mpiexec", default="mpiexec --allow-run-as-root --oversubscribe -n")
    a = ap.parse_args()
    check = Checks()
    if a.what == "plane":
        plane(a.vesicle, check)
    elif a.what == "blend":
        blend(a.vesicle, check)
    elif a.what == "kg-field":
        kg_field(a.vesicle, check)
    elif a.what == "regression":
        regression(a.vesicle, check)
    elif a.what == "gauss-bonnet":
        gauss_bonnet(a.vesicle, check)
    elif a.what == "ranks":
        ranks(a.vesicle, check, shlex.split(a.mpiexec))
    else:
        bad_input(a.vesicle, check)
    check.finish()


if __name__ == "__main__":
    main()
