#!/usr/bin/python3
"""End-to-end checks of solid walls and adhesion (`-wall`, `-substrate<N>_*`, `-adhesion`): a
vesicle by a solid wall does not fuse with its mirror image (a mirror wall lets it), an adhered
vesicle is a stable steady state that 2 ranks reproduce and tends to the sharp one as lambda falls,
and bad input is refused.

usage: check_walls.py VESICLE contrast|adhered|contact|ranks|string|bad-input [--mpiexec "CMD -n"]
Each check prints one line (ok/FAIL) and the run ends with 'N passed, N failed'.
"""
import argparse
import json
import math
import os
import pathlib
import shlex
import subprocess
import sys

import h5py
import numpy as np

from checks import Checks
from check_energy import first_error
from check_relax import INPUT, Runs, own_lines

NEWTON = ["-step", "newton", "-every", "0", "-progress", "0"]
# A sphere of radius 8 whose membrane is 2 eps from the wall z = 0, k_G = 0 (the image's pull)
NEAR_WALL = ["-domain", "16,30", "-cells", "32,60", "-shape0_type", "sphere", "-shape0_center", "0,10", "-shape0_radius", "8", "-kG", "0"]
# the adhesive well's centre from a solid face: -wall_gap 1 plus WALL_OFFSET 5 (model/walls.h)
WELL_CENTRE = 6.0
BLEND_PAIR = ["-wall", "r1", "-shape0_radius", "5", "-shape0_center", "0,9", "-shape1_type", "sphere", "-shape1_center", "0,21",
              "-shape1_radius", "5"]
TOOLS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools")


def axis_extent(out):
    """The membrane's zero crossings on the axis (the lowest and highest), from final.h5."""
    with h5py.File(os.path.join(out, "final.h5")) as f:
        phi, L = f["phi"][:, 0], float(f["phi"].attrs["domain1"])
    z = (np.arange(len(phi)) + 0.5) * L / len(phi)
    k = np.nonzero(np.diff(np.sign(phi)))[0]
    cross = [z[i] - phi[i] * (z[i + 1] - z[i]) / (phi[i + 1] - phi[i]) for i in k]
    return min(cross), max(cross), L
# A capsule (v = 0.95 by the phase field's A and V) standing 3 eps over a sticky plate:
# w = W R^2 / k = 4.6 with R = sqrt(A / 4 pi), the contact curvature's radius 3.2 eps. At W = 0.005
# Newton's path from the drawn capsule is erratic (residual up to 3.5) and 2 ranks ended elsewhere
# (E 4.26 against -1.03, tools/report/2026-12-24-walls.md, with the well 3 eps beyond the gap); at
# 0.002 both take 34 iterations
PLATE_RZ = ["-domain", "20,34", "-cells", "40,68", "-wall", "z0", "-shape0_type", "capsule", "-shape0_center", "0,16",
            "-shape0_radius", "7", "-shape0_length", "12", "-adhesion", "0.002"]
PLATE_3D = ["-geometry", "cartesian", "-domain", "30,16,16", "-cells", "60,32,32", "-symmetry", "y,z", "-wall", "x0",
            "-shape0_type", "capsule", "-shape0_axis", "x", "-shape0_center", "16,0,0", "-shape0_radius", "7",
            "-shape0_length", "12", "-adhesion", "0.002"]


def contrast(runs, check):
    """Newton from a sphere 2 eps off the wall z = 0: with the mirror wall (the default) it fuses with
    its image (measured 2026-12-24: 16 iterations, E 0.809, euler 1.01, a cap on the wall); with
    both z walls solid it stays a sphere between them, pushed off z = 0 until the exclusion's push
    falls below Newton's tolerance, its membrane beyond the (W = 0) adhesive well's centre 6 eps
    from each wall. Both z walls: a sphere pushed off one solid wall
    and nothing holding it drifts to the other face, which as a mirror it fuses with; or its
    centroid is held (-constrain ...,centroid)."""
    s, _ = runs.relax(NEAR_WALL + NEWTON)
    check(s["status"] == "converged" and abs(s["euler"] - 1) < 0.05 and s["E"] < 0.85,
          "contrast: mirror wall z = 0: %s after %d iterations, E = %.6f, euler %.4f (need converged, fused with its image: euler "
          "within 0.05 of 1, E < 0.85)" % (s["status"], s["steps"], s["E"], s["euler"]))
    s, out = runs.relax(NEAR_WALL + NEWTON + ["-wall", "z0,z1"])
    lo, hi, L = axis_extent(out)
    check(s["status"] == "converged" and abs(s["euler"] - 2) < 0.01 and abs(s["E"] - 1) < 1e-3 and lo > WELL_CENTRE and hi < L - WELL_CENTRE and 0 <= s["E_W"] < 1e-6,
          "contrast: solid walls z = 0, z = 30: %s after %d iterations, E = %.6f, euler %.4f, the membrane on the axis from z = %.2f to %.2f, "
          "A_contact %.2f of A %.1f, E_W %.1e (need converged, a sphere: euler within 0.01 of 2, E within 1e-3 of 1; not stuck: the "
          "membrane beyond both wells' centres, %.0f eps from each wall, 0 <= E_W < 1e-6)" % (s["status"], s["steps"], s["E"], s["euler"], lo, hi, s["A_contact"], s["A"], s["E_W"], WELL_CENTRE))
    # z0 alone solid: Newton pushed the sphere off it to the mirror z = 30 and a fusion with its image
    # (measured 2026-12-24); the centroid held where it was drawn keeps it a sphere, pressed against
    # the wall's exclusion (E_W > 0 with W = 0) by the pull that holds it (towards the wall: -z)
    s, _ = runs.relax(NEAR_WALL + NEWTON + ["-wall", "z0", "-constrain", "area,volume,centroid"])
    c, f = s.get("centroid", [None, None]), s.get("centroid_force", [None, None])
    check(s["status"] == "converged" and abs(s["euler"] - 2) < 0.01 and c[0] is None and abs(c[1] - 10) < 0.05 and f[1] < 0 and s["E_W"] > 0,
          "contrast: solid wall z = 0 alone, the centroid held: %s after %d iterations, E = %.6f, euler %.4f, centroid z %.6f, "
          "holding force %.4g (8 pi k / eps), E_W %.3g (need converged, a sphere: euler within 0.01 of 2; held along z only, near "
          "the drawn 10; the force towards the wall, E_W > 0)" % (s["status"], s["steps"], s["E"], s["euler"], c[1], f[1], s["E_W"]))


def adhered(runs, check):
    """A capsule on a sticky plate (r-z) relaxes by Newton to an adhered, stable state (measured
    2026-12-24, the well 5 eps beyond the gap: 34 iterations, E 0.0301215, E_W -0.699529, A_contact
    349.85 eps^2 of 1151.56, index 0, euler 2.1095: the phase-field E_G of a contact line 3 eps in
    radius is not the sharp one), and the gap's penalty takes little of the adhesion: E_W + W
    A_contact is 0.02 % of W A_contact. `vesicle forces` on it: f = 0 with the walls in Ebar
    (3.3e-15), force_wall in forces.h5, and the walls' net force -0.00105 along z (8 pi k / eps),
    toward the plate: not 0, since the grid's mirror at z = 0 is not translation-invariant and
    takes the rest."""
    s, out = runs.relax(PLATE_RZ + NEWTON + ["-index", "3"])
    W = float(PLATE_RZ[PLATE_RZ.index("-adhesion") + 1])
    penalty = (s["E_W"] + W * s["A_contact"]) / (W * s["A_contact"])
    check(s["status"] == "converged" and s["index"] == 0 and s["components"] == 1 and 0.25 < s["A_contact"] / s["A"] < 0.4
          and s["E_W"] < -0.6 and abs(s["euler"] - 2) < 0.2 and 0 < penalty < 0.05,
          "adhered: r-z capsule on a sticky plate: %s after %d iterations, E = %.6f, E_W = %.6f, A_contact %.2f of A %.2f, index %s, "
          "euler %.4f, the gap's share (E_W + W A_c) / W A_c %.4f (need converged, index 0, one component, a quarter to 0.4 of A in "
          "contact, E_W < -0.6, the topology of a sphere: euler within 0.2 of 2, share in (0, 0.05))"
          % (s["status"], s["steps"], s["E"], s["E_W"], s["A_contact"], s["A"], s["index"], s["euler"], penalty))
    fo = runs.folder()
    p = subprocess.run([runs.vesicle, "forces", "-run", out, "-out", fo], capture_output=True, text=True)
    rc, err = p.returncode, p.stderr
    f, shape = {}, None
    if rc == 0:
        f = json.load(open(os.path.join(fo, "summary.json")))
        with h5py.File(os.path.join(fo, "forces.h5")) as h:
            shape = h["force_wall"].shape if "force_wall" in h else None
    check(rc == 0 and shape is not None and f["force_max"] < 1e-10 and abs(f["E_W"] / s["E_W"] - 1) < 1e-12 and f["wall_force"][0] == 0 and f["wall_force"][1] < 0,
          "adhered: forces -run: max |f| %.1e with the walls in E (need < 1e-10: a steady state), E_W %.10f as relax's, force_wall %s in "
          "forces.h5, the walls' net force %s (need 0 along r, < 0: the well and the mirror's pull toward the plate) %s"
          % (f.get("force_max", float("nan")), f.get("E_W", float("nan")), shape, f.get("wall_force"), first_error(err) if rc else ""))
    rows = open(os.path.join(out, "log.csv")).readline().strip().split(",")
    check(rows[-2:] == ["E_W", "A_contact"], "adhered: log.csv has the walls' columns: %s" % ",".join(rows[-3:]))


def contact(runs, check):
    """The adhered vesicle against the sharp one (v = 0.9, w = 6, R = 10 and 20, Newton from the
    sharp shape): E_pf - E_sharp is the contact line's layer (tools/contact_layer.py), which falls
    like lambda^(1/2), plus a rest of order lambda. Measured 2026-12-25: dE -0.498605, -0.333623
    (ratio 1.49, order 0.58), the layer -0.394156, -0.278710, the rest -0.104449, -0.054913
    (ratio 1.90, order 0.93); the meridian's peak curvature 0.815, 0.843 of sqrt(2 W / k)."""
    sys.path.insert(0, TOOLS)
    import sharp_adhesion
    got = []
    for R in (10, 20):
        A, V, W = 4 * math.pi * R**2, 0.9 * 4 * math.pi * R**3 / 3, 6 / (8 * math.pi * R**2)
        Lr, Lz = math.ceil(1.3 * R + 10), math.ceil(WELL_CENTRE + 1.3 * R + 10)
        start = os.path.join(runs.top, "sharp%d.h5" % R)
        sharp_adhesion.write_field(sharp_adhesion.continue_to(0.9, 6), start, (Lr, Lz, 2 * Lr, 2 * Lz), R, WELL_CENTRE)
        s, out = runs.relax(NEWTON + ["-domain", "%d,%d" % (Lr, Lz), "-cells", "%d,%d" % (2 * Lr, 2 * Lz), "-wall", "z0",
                                      "-adhesion", repr(W), "-A0", repr(A), "-V0", repr(V), "-init", start])
        got.append(sharp_adhesion.compare(pathlib.Path(out), quiet=True)[0])
    a, b = got
    order = lambda key: math.log2(a[key] / b[key]) if a[key] * b[key] > 0 else float("nan")
    check(all(g["status"] == "converged" for g in got) and 0.4 < order("dE") < 0.7 and 0.85 < order("dE_rest") < 1.2,
          "contact: E_pf - E_sharp %.6f, %.6f at R 10, 20 (order %.2f, need within (0.4, 0.7): the layer's lambda^(1/2)); less "
          "the layer's %.6f, %.6f: %.6f, %.6f (order %.2f, need within (0.85, 1.2): what is left is of order lambda; a well 5 %% "
          "weaker than W gives 1.71, 2 %% stronger 0.83)"
          % (a["dE"], b["dE"], order("dE"), a["dE_layer"], b["dE_layer"], a["dE_rest"], b["dE_rest"], order("dE_rest")))
    check(0.75 < a["peak_ratio"] < b["peak_ratio"] < 1,
          "contact: the meridian's peak curvature over sqrt(2 W / k): %.4f, %.4f (need rising, within (0.75, 1))"
          % (a["peak_ratio"], b["peak_ratio"]))


def ranks(runs, check):
    """2 ranks land where 1 rank does: in r-z Newton's steady state (the preconditioner's solves
    differ, fft against PFMG); in 3D, with the wall a side face x = 0, four steps of the linearized
    flow with PFMG on both (Newton to the 3D adhered state takes 70 iterations, about a minute on
    one rank: tools/report/2026-12-24-walls.md), which must agree to round-off."""
    one, _ = runs.relax(PLATE_RZ + NEWTON + ["-rtol", "1e-8"])
    two, _ = runs.relax(PLATE_RZ + NEWTON + ["-rtol", "1e-8", "-da_processors_y", "2"], ranks=2)
    diff = max(abs(two[k] / one[k] - 1) for k in ("E", "E_W", "A_contact"))
    check(one["status"] == two["status"] == "converged" and diff < 1e-8,
          "ranks: r-z sticky plate, 2 ranks split along z against 1: %s, %s after %d, %d iterations, E %.10f, %.10f, largest rel. "
          "difference of E, E_W, A_contact %.1e (need converged, < 1e-8)" % (one["status"], two["status"], one["steps"], two["steps"], one["E"], two["E"], diff))
    # the held centroid's bordered row, its multiplier on rank 0, on a grid split along the held z
    held = NEAR_WALL + NEWTON + ["-wall", "z0", "-constrain", "area,volume,centroid", "-rtol", "1e-8"]
    one, _ = runs.relax(held)
    two, _ = runs.relax(held + ["-da_processors_y", "2"], ranks=2)
    diff = max([abs(two[k] / one[k] - 1) for k in ("E", "E_W")] + [abs(two["centroid_force"][1] / one["centroid_force"][1] - 1)])
    check(one["status"] == two["status"] == "converged" and diff < 1e-8,
          "ranks: r-z sphere by the wall z = 0, the centroid held, 2 ranks split along z against 1: %s, %s after %d, %d iterations, "
          "holding force %.10g, %.10g; largest rel. difference of E, E_W and the force %.1e (need converged, < 1e-8)"
          % (one["status"], two["status"], one["steps"], two["steps"], one["centroid_force"][1], two["centroid_force"][1], diff))
    flow = PLATE_3D + ["-solver", "pfmg", "-steps", "4", "-every", "0", "-progress", "0"]
    one, _ = runs.relax(flow)
    two, _ = runs.relax(flow + ["-da_processors_x", "2"], ranks=2)
    diff = max(abs(two[k] / one[k] - 1) for k in ("E", "E_W", "A_contact"))
    check(one["steps"] == two["steps"] == 4 and diff < 1e-9 and one["E_W"] < 0,
          "ranks: 3D capsule by a sticky side wall x = 0, 4 linearized steps, 2 ranks split along x against 1: E %.12f, %.12f, E_W %.8f, "
          "largest rel. difference of E, E_W, A_contact %.1e (need < 1e-9)" % (one["E"], two["E"], one["E_W"], diff))


def string(runs, check):
    """A string by a solid wall writes the walls' force of every image (force_wall_NNN in forces.h5,
    in string.xmf), the same on 2 ranks as on 1: three iterations of the demo's string with the
    wall r = 14 solid, 6 images (measured 2026-12-24: 6 s each, max |force_wall| 3.7e-5, the well's
    tail 4 eps off the spheres; bit for bit on 2 ranks)."""
    scene = ["-options_file", os.path.join(INPUT, "fusion_demo.opts"), "-wall", "r1", "-steps", "3", "-images", "6", "-index", "0", "-progress", "0"]
    fields = []
    for ranks in (None, 2):
        out = runs.folder()
        cmd = (runs.mpi + [str(ranks)] if ranks else []) + [runs.vesicle, "string"] + scene + ["-out", out]
        p = subprocess.run(cmd, capture_output=True, text=True)
        ok = p.returncode == 0 and os.path.exists(os.path.join(out, "forces.h5"))
        fields.append({})
        if ok:
            with h5py.File(os.path.join(out, "forces.h5")) as h:
                fields[-1] = {k: h[k][:] for k in h.keys()}
        xmf = open(os.path.join(out, "string.xmf")).read() if ok else ""
        walls = sorted(k for k in fields[-1] if k.startswith("force_wall_"))
        check(ok and len(walls) == 6 and len(fields[-1]) == 18 and xmf.count("force_wall") == 12,
              "string by a solid wall, %s: forces.h5 has %d datasets, %d of them force_wall_NNN, string.xmf names force_wall %d times "
              "(need 18, 6, 12) %s" % ("2 ranks" if ranks else "1 rank", len(fields[-1]), len(walls), xmf.count("force_wall"), first_error(p.stderr) if p.returncode else ""))
    diff = max((abs(fields[0][k] - fields[1][k]).max() for k in fields[0]), default=float("nan")) if fields[0] and fields[1] and fields[0].keys() == fields[1].keys() else float("nan")
    peak = max(abs(fields[0][k]).max() for k in fields[0] if k.startswith("force_wall_")) if fields[0] else 0
    check(diff == 0 and peak > 0, "string by a solid wall: 2 ranks against 1, largest difference of any force %g (need 0: the string's images are "
          "the same bit for bit), max |force_wall| %.2e (need > 0)" % (diff, peak))


def bad_input(runs, check):
    """Each mistake is one line naming the key, exit 2, and no output folder."""
    sphere = ["-domain", "20,30", "-cells", "40,60", "-shape0_type", "sphere", "-shape0_center", "0,15", "-shape0_radius", "8"]
    cases = [
        ("W < 0", ["-wall", "z0", "-adhesion", "-0.1"], "-adhesion: expected W >= 0"),
        ("range 0", ["-wall", "z0", "-adhesion_range", "0"], "-adhesion_range: expected a range at least the grid spacing"),
        ("range below h", ["-wall", "z0", "-adhesion_range", "0.3"], "-adhesion_range: expected a range at least the grid spacing"),
        ("gap < 0", ["-wall", "z0", "-wall_gap", "-1"], "-wall_gap: expected a gap >= 0"),
        ("stiffness 0", ["-wall", "z0", "-wall_stiffness", "0"], "-wall_stiffness: expected a stiffness > 0"),
        ("adhesion, no wall", ["-adhesion", "0.01"], "-adhesion: the scene has no solid wall"),
        ("solid symmetry plane", ["-symmetry", "z", "-wall", "z0"], "-wall: z0 is a symmetry plane"),
        ("solid axis", ["-wall", "r0"], "-wall: r0 is the axis"),
        ("unknown face", ["-wall", "x0"], "-wall: expected a list of r1, z0, z1"),
        ("shape in the gap", ["-wall", "z0", "-shape0_center", "0,8.5"], "-shape0_center: this sphere starts inside a wall"),
        ("shape in a substrate", ["-substrate0_type", "sphere", "-substrate0_center", "0,22", "-substrate0_radius", "3"],
         "-shape0_center: this sphere starts inside a wall"),
        ("plane off the axis", ["-substrate0_type", "plane", "-substrate0_normal", "1,0"], "-substrate0_normal: an axisymmetric plane is normal to the axis"),
        ("radius of a plane", ["-substrate0_type", "plane", "-substrate0_radius", "2"], "-substrate0_radius: a plane has no radius"),
        ("key without its type", ["-substrate1_radius", "3"], "-substrate1_radius: no -substrate1_type is given"),
        # two spheres of radius 5 on the axis, 15 eps off the wall r = 20, whose blended neck
        # reaches r = 24.3 at K = 80 (sqrt((5 + K / 4)^2 - 6^2) at their midplane); at K = 40,
        # r = 13.7, it is accepted (below)
        ("blend into a wall", BLEND_PAIR + ["-shapes_blend", "80"], "-shapes_blend: the neck it draws between the shapes reaches a wall"),
    ]
    for name, args, want in cases:
        out = runs.folder()
        rc, stdout, err = runs.raw(sphere + args + ["-out", out])
        lines = own_lines(err)
        ok = rc == 2 and len(lines) == 1 and want in lines[0] and not os.path.exists(out)
        check(ok, "bad input: %-22s exit %d: %s" % (name, rc, lines[0] if len(lines) == 1 else repr(err[:300])))
    p = subprocess.run([runs.vesicle, "energy"] + sphere + BLEND_PAIR + ["-shapes_blend", "40"], capture_output=True, text=True)
    check(p.returncode == 0, "bad input: a blend clear of the wall's gap (K = 40) is accepted: exit %d %s"
          % (p.returncode, first_error(p.stderr) if p.returncode else ""))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("vesicle")
    ap.add_argument("what", choices=["contrast", "adhered", "contact", "ranks", "string", "bad-input"])
    ap.add_argument("--mpiexec", default="mpiexec -n")
    a = ap.parse_args()
    check, runs = Checks(), Runs(os.path.abspath(a.vesicle), shlex.split(a.mpiexec))
    try:
        {"contrast": contrast, "adhered": adhered, "contact": contact, "ranks": ranks, "string": string, "bad-input": bad_input}[a.what](runs, check)
    finally:
        runs.close()
    check.finish()


if __name__ == "__main__":
    main()
