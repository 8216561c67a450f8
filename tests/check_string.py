#!/usr/bin/python3
"""End-to-end checks of `vesicle string` through its command line and output folder.

usage: check_string.py VESICLE fusion|newton|ranks|restart|bad-input|unequal|protein [--mpiexec "CMD -n"]
Each check prints one line (ok/FAIL) and the run ends with 'N passed, N failed'.
"""
import argparse
import csv
import json
import math
import os
import shlex
import shutil
import subprocess
import sys
import tempfile

from checks import Checks

HERE = os.path.dirname(os.path.abspath(__file__))
INPUT = os.path.join(os.path.dirname(HERE), "input")
# input/fusion_small.opts reduced for CI: spheres R* = 10 (half the scene's), 2 eps apart, on the
# same eps = 1.5 h (21 x 45 cells over [0,14] x [0,30], the z = 0 plane), 12 images
SCENE = ["-options_file", os.path.join(INPUT, "fusion_small.opts"), "-domain", "14,30", "-cells", "21,45",
         "-shape0_center", "0,11", "-shape0_radius", "10", "-images", "12", "-progress", "0"]
# by the gradient flow (the scene's own string is Newton's, with a climbing image): the linearized
# step at dt 50 and the highest image's spline, unless a test asks for more
REDUCED = SCENE + ["-step", "linearized", "-dt", "50", "-climb", "false", "-index", "0"]


class Runs:
    """Runs vesicle string in fresh folders under one temporary directory."""

    def __init__(self, vesicle, mpi=None):
        self.vesicle, self.mpi, self.top, self.n = vesicle, mpi or [], tempfile.mkdtemp(prefix="vesicle-string-"), 0

    def folder(self):
        self.n += 1
        return os.path.join(self.top, "run%d" % self.n)

    def raw(self, args, ranks=None):
        cmd = (self.mpi + [str(ranks)] if ranks else []) + [self.vesicle, "string"] + args
        p = subprocess.run(cmd, capture_output=True, text=True)
        return p.returncode, p.stdout, p.stderr

    def string(self, args, out=None, ranks=None):
        out = out or self.folder()
        rc, _, err = self.raw(args + ["-out", out], ranks)
        if rc != 0:
            raise RuntimeError("vesicle string failed (%d): %s" % (rc, err.strip()[-500:]))
        return summary(out), mep(out), out

    def close(self):
        shutil.rmtree(self.top, ignore_errors=True)


def summary(out):
    return json.load(open(os.path.join(out, "summary.json")))


def table(out, name):
    """A CSV of the run as numbers; an empty field (no neck there) is NaN."""
    return [{k: float(v) if v != "" else math.nan for k, v in r.items()} for r in csv.DictReader(open(os.path.join(out, name)))]


def mep(out):
    return table(out, "mep.csv")


# fusion()'s barriers, E_saddle - E_start and E_saddle - E_end, measured 2026-12-21 (1128
# iterations): the same to the last bit on 1 and 2 ranks (tests/README.md, string_fusion; a
# restart at iteration 500 could not be measured: `string -restart` rebuilds the ends, a program
# bug of b63328d that string_restart catches). The bound is not that variation (0) but what
# another build's round-off could move: the stop one iteration earlier or later moves E_saddle by
# 6.5e-9 there (the string still creeps towards its fixed point, 1.0e-6 below); 5e-8 is about 8
# such iterations.
FUSION_BARRIERS = (0.19730775165088676, 0.02142467597721409)
FUSION_BARRIER_TOL = 5e-8


def fusion(runs, check):
    """The reduced fusion string, converged with a climbing image: the topology, the Gaussian
    energy's change across it, the saddle there, the barriers, the constraints, and that the
    result is the L2 minimal energy path (the constrained gradient normal to it vanishes)."""
    s, m, out = runs.string(REDUCED + ["-climb"], ranks=2 if runs.mpi else None)
    n = len(m)
    check(s["status"] == "converged", "reduced fusion string: %s after %d iterations, largest residual %.2e, motion %.2e (%.0f s)"
          % (s["status"], s["iterations"], s["residual"], s["motion"], s["wall_s"]))
    comps = [int(r["components"]) for r in m]
    check(comps[0] == 2 and comps[-1] == 1 and comps == sorted(comps, reverse=True),
          "start two spheres, end one dumbbell, one topology change along the path: components %s" % comps)
    eg0, eg1 = m[0]["E_G"], m[-1]["E_G"]
    check(abs(eg0 + 1) < 0.1 and abs((eg1 - eg0) - 0.5) <= 0.05,
          "E_G from %.4f (about -1) to %.4f: a change of %.4f (need 0.5 +- 0.05)" % (eg0, eg1, eg1 - eg0))
    # the saddle lies in the topology change: where E_G is between its two plateaus
    k = s["saddle_image"]
    frac = (m[k]["E_G"] - eg0) / (eg1 - eg0)
    check(0 < k < n - 1 and 0.1 < frac < 0.9,
          "the highest image (%d, climbing) lies in the change: E_G there %.4f, %.2f of the way (need 0.1 to 0.9)" % (k, m[k]["E_G"], frac))
    check(s["climbing"] and s["E_saddle"] >= max(r["E"] for r in m) - 1e-12 and s["saddle_residual"] < 1e-5,
          "climbing image %d: E %.8f is the path's largest, its whole residual %.2e (need < 1e-5; measured 1.7e-6)" % (k, s["E_saddle"], s["saddle_residual"]))
    fwd, bwd = s["barrier_forward"] - FUSION_BARRIERS[0], s["barrier_backward"] - FUSION_BARRIERS[1]
    check(max(abs(fwd), abs(bwd)) < FUSION_BARRIER_TOL and s["barrier_forward"] > s["barrier_backward"] > 0,
          "barriers: fusion %.10f (measured %.10f: %+.1e), fission %.10f (measured %.10f: %+.1e) (need within %.0e; the fusion one the larger, > 0)"
          % (s["barrier_forward"], FUSION_BARRIERS[0], fwd, s["barrier_backward"], FUSION_BARRIERS[1], bwd, FUSION_BARRIER_TOL))
    check(s["dA_rel"] < 1e-6 and s["dV_rel"] < 1e-6, "every image keeps A and V: largest |A/A0 - 1| %.1e, |V/V0 - 1| %.1e (need < 1e-6)" % (s["dA_rel"], s["dV_rel"]))
    # the check of the result, recomputed from the final images with its own multipliers: the
    # constrained gradient normal to the path, against the gradient along it (the path runs down
    # the gradient, so that one is large); measured 2.2e-6, 2.6e-4 of it (2026-12-17)
    inner = [r for r in m[1:-1] if int(r["image"]) != k]
    ng, full = max(r["normal_gradient"] for r in inner), max(r["residual_full"] for r in inner)
    check(ng < 1e-3 * full and s["normal_gradient_max"] < 1e-5,
          "L2 minimal energy path: the constrained gradient normal to the string, at most %.2e over the interior images (need < 1e-5), is %.1e of the largest gradient along it (need < 1e-3)"
          % (ng, ng / full))
    path_figures(out, s, m, check)
    files = set(os.listdir(out))
    want = {"mep.csv", "summary.json", "log.csv", "string.h5", "string.xmf", "checkpoint.h5", "run.opts", "forces.h5", "forces.csv"}
    check(want <= files and not [f for f in files if f.endswith(".tmp")], "output folder holds %s and no temporary files" % ", ".join(sorted(want)))


# The gradient flow's string on REDUCED with -climb, converged to -tol 1e-10 -rtol 1e-10 (the
# linearized step at dt 50; 2147 iterations, 243 s; measured 2026-12-16): its climbing image's E,
# whose whole residual was 3.0e-11 and the normal gradient 4.7e-11. Newton's string must reach it:
# another iteration to the same fixed point
FLOW_SADDLE = 1.114345817910242


def newton(runs, check):
    """-step newton (the scene's own): every interior image a Newton iteration in the hyperplane
    normal to the path, the climbing image Newton on the saddle. The same L2 minimal energy path as the gradient flow
    (its normal gradient vanishes; the saddle is the flow's), reached to round-off."""
    s, m, out = runs.string(SCENE, ranks=2 if runs.mpi else None)
    check(s["step"] == "newton" and s["climbing"], "the scene's string: -step %s, climbing %s (need newton, true)" % (s["step"], s["climbing"]))
    check(s["status"] == "converged", "-step newton: %s after %d iterations, largest residual %.2e, motion %.2e (%.0f s)"
          % (s["status"], s["iterations"], s["residual"], s["motion"], s["wall_s"]))
    # the pseudo-time cap rises with the string's convergence to the scene's -string_dt_max 2000:
    # measured 77 iterations (350 with the cap fixed at 200)
    check(s["iterations"] <= 150, "-step newton: the rising cap: %d iterations (need <= 150; a fixed cap of 200 takes 350)" % s["iterations"])
    comps = [int(r["components"]) for r in m]
    check(comps[0] == 2 and comps[-1] == 1 and comps == sorted(comps, reverse=True), "-step newton: components %s" % comps)
    # measured 9.6e-14 and 5.7e-8 (the flow's string: 6.1e-6 and 7.5e-6)
    check(s["climbing"] and s["saddle_residual"] < 1e-10,
          "-step newton: the climbing image is Newton's saddle: its whole residual %.1e (need < 1e-10)" % s["saddle_residual"])
    check(s["normal_gradient_max"] < 1e-6,
          "-step newton: L2 minimal energy path: the constrained gradient normal to the string at most %.1e over the interior images (need < 1e-6)" % s["normal_gradient_max"])
    d = abs(s["E_saddle"] - FLOW_SADDLE)
    # measured 1.6e-11 at -tol 1e-7
    check(d < 1e-9, "-step newton: saddle %.12f = the gradient flow's converged %.12f to %.1e (need < 1e-9)" % (s["E_saddle"], FLOW_SADDLE, d))
    # SLEPc's eigenpairs at the climbing image: one negative (measured -1.5976e-4, 1.9427e-4; the
    # same as relax -step newton -index from it, index_saddle)
    lam = s["saddle_eigenvalues"]
    check(s["saddle_index"] == 1 and lam[0] < -1e-5 and lam[1] > 1e-5,
          "-step newton: the saddle's index %s (need 1), lowest eigenvalues %s" % (s["saddle_index"], ", ".join("%.4g" % x for x in lam)))
    saddle = os.path.join(out, "saddle.h5")
    grid = ["-geometry", "axisymmetric", "-domain", "14,30", "-cells", "21,45", "-symmetry", "z", "-kG", "-1"]
    e = json.loads(subprocess.run([runs.vesicle, "energy"] + grid + ["-init", saddle, "-json"], capture_output=True, text=True, check=True).stdout)
    check(abs(e["E"] - s["E_saddle"]) < 1e-12 and os.path.exists(os.path.join(out, "saddle.xmf")),
          "saddle.h5 holds the climbing image: vesicle energy -init reads E %.12f (summary %.12f), saddle.xmf beside it" % (e["E"], s["E_saddle"]))


def path_figures(out, s, m, check):
    """What is read off the reduced string: the necks, the protein-force curve, the forces."""
    k, n = s["saddle_image"], len(m)
    necks = [not math.isnan(r["neck_r"]) for r in m]
    check(necks == [int(r["components"]) == 1 for r in m] and necks[k],
          "necks: none on the images of two spheres, one on every image of one vesicle, the saddle (image %d) included: %s" % (k, "".join("n" if x else "-" for x in necks)))
    rn = [m[i]["neck_r"] for i in range(k, n)]
    check(all(b > a for a, b in zip(rn, rn[1:])), "the neck widens monotonically from the saddle to the dumbbell: r_n %s" % ", ".join("%.3f" % x for x in rn))
    end = m[-1]
    rel = abs(end["E_G_neck"] / end["E_G_neck_sharp"] - 1)
    check(end["E_G_neck"] > 0 and rel < 0.1, "the relaxed dumbbell's neck: phase-field Gaussian energy %.5f, sharp (contour) %.5f: %.1f %% apart (need < 10 %%; measured 5.7 %%)"
          % (end["E_G_neck"], end["E_G_neck_sharp"], 100 * rel))
    # mep.csv's neck and force columns carry 10 significant digits
    check(abs(s["E_G_neck_max"] / max(r["E_G_neck"] for r in m if not math.isnan(r["E_G_neck"])) - 1) < 1e-9, "summary E_G_neck_max %.5f is mep.csv's largest" % s["E_G_neck_max"])
    pc = table(out, "forces.csv")
    check(int(pc[0]["image"]) == k and pc[0]["dE_kT"] == 0 and abs(pc[-1]["dE_kT"] - s["barrier_backward_kT"]) < 1e-9 * s["barrier_backward_kT"],
          "forces.csv: Delta E = 0 at the saddle's neck (image %d), %.6f k_BT = barrier_backward at r_max" % (k, pc[-1]["dE_kT"]))
    r0, rmax = pc[0]["neck_r_nm"], pc[-1]["neck_r_nm"]
    fp = s["barrier_backward_kT"] / (rmax - r0) * 4.1164
    check(abs(s["delta_r_nm"] - (rmax - r0)) < 1e-9 and abs(s["f_p_pN"] / fp - 1) < 1e-9 and abs(r0 / s["eps_nm"] - m[k]["neck_r"]) < 1e-9,
          "delta r = %.4f nm, f_p = barrier_backward / delta r = %.3f pN (k_BT = 4.1164 pN nm)" % (s["delta_r_nm"], s["f_p_pN"]))
    # the slope is the derivative of Delta E(r_n) along the branch: against a cubic through the
    # curve's points, at the interior points (central differences are second order in the spacing)
    import numpy as np
    r, dE = np.array([p["neck_r_nm"] for p in pc]), np.array([p["dE_kT"] for p in pc])
    fit = np.polyder(np.polyfit(r, dE, 3)) * 4.1164
    slope = np.array([p["slope_pN"] for p in pc])
    dev = np.max(np.abs(slope[1:-1] - np.polyval(fit, r[1:-1]))) / np.max(np.abs(slope))
    check(dev < 0.25, "slope d Delta E / d r_n against a cubic fit's derivative: within %.2f of the largest slope %.2f pN (need < 0.25)" % (dev, np.max(np.abs(slope))))
    import h5py
    with h5py.File(os.path.join(out, "forces.h5"), "r") as f, h5py.File(os.path.join(out, "string.h5"), "r") as g:
        fmax = [float(np.max(np.linalg.norm(f["force_%03d" % i][...], axis=-1))) for i in range(n)]
        phi_ok = f["force_%03d" % k].shape[-1] == 3
        # the normal part is f . n, n = grad phi / |grad phi|: against numpy's second-order gradient
        # of the image's phi, on the membrane (|phi| < 0.9) of the image after the saddle
        j = min(k + 1, n - 1)
        phi, fv, fn = g["image_%03d" % j][...], f["force_%03d" % j][...], f["force_normal_%03d" % j][...]
        h = (float(g["image_%03d" % j].attrs["domain0"]) / phi.shape[1], float(g["image_%03d" % j].attrs["domain1"]) / phi.shape[0])
        pz, pr = np.gradient(phi, h[1], h[0])
        band = np.abs(phi) < 0.9
        dot = (fv[..., 0] * pr + fv[..., 1] * pz) / np.maximum(np.hypot(pr, pz), 1e-300)
        ndev = np.linalg.norm((dot - fn)[band]) / np.linalg.norm(fn[band])
    check(ndev < 1e-2, "force_normal is f . grad phi / |grad phi|: on image %d's membrane within %.1e of it with numpy's gradient (need < 1e-2; measured 6.7e-4)" % (j, ndev))
    check(phi_ok and max(abs(a / r["force_max"] - 1) for a, r in zip(fmax, m)) <= 1e-9,
          "forces.h5: every image's force field (3 components), its largest |f| mep.csv's force_max")
    check(m[k]["force_max"] < 1e-2 * max(fmax), "the saddle is held by almost no force: max |f| %.2e there, %.1e of the path's largest %.2e" % (m[k]["force_max"], m[k]["force_max"] / max(fmax), max(fmax)))
    plot = subprocess.run([sys.executable, os.path.join(os.path.dirname(HERE), "tools", "plot_string.py"), out], capture_output=True, text=True)
    figs = sorted(os.listdir(os.path.join(out, "figures"))) if os.path.isdir(os.path.join(out, "figures")) else []
    sizes = [os.path.getsize(os.path.join(out, "figures", f)) for f in figs]
    check(plot.returncode == 0 and len(figs) == 5 and min(sizes) > 10000, "tools/plot_string.py writes %s (%s bytes)%s" % (figs, sizes, "" if plot.returncode == 0 else ": " + plot.stderr[-300:]))


# the ends relaxed a little only (they are relaxed on their own groups, which this checks too)
SHORT = REDUCED + ["-images", "8", "-init_merge_steps", "800", "-steps", "40", "-string_ends_rtol", "1e-2"]


def max_rel(a, b, keys=("E", "E_B", "E_G", "A", "V")):
    return max(abs(x[k] - y[k]) / max(abs(y[k]), 1e-300) for x, y in zip(a, b) for k in keys)


# input/fusion_unequal.opts reduced for CI: spheres R* = 10 and 7 (half the scene's 20 and 14), 2
# eps apart, the walls 8 eps off, the same eps = 1.5 h (27 x 78 cells over [0,18] x [0,52]), 16
# images; no symmetry plane, the centroid held (the scene's own keys)
UNEQUAL = ["-options_file", os.path.join(INPUT, "fusion_unequal.opts"), "-domain", "18,52", "-cells", "27,78", "-shape0_center", "0,18",
           "-shape0_radius", "10", "-shape1_center", "0,37", "-shape1_radius", "7", "-images", "16", "-progress", "0"]
# its barriers, measured 2026-12-24 on 2 ranks (579 iterations, 131 s and 49 s for the first path
# and the ends): the climbing image converged to a residual of 1.6e-13, so a build's round-off
# moves them far less than the bound
UNEQUAL_BARRIERS = (0.15587356787586693, 0.03839296073684095)
# the pear's fission barrier by the path traced from that saddle (-path trace -trace_from), 2 ranks,
# measured 2026-12-25 (7.8 s; its points converged to the trace's -trace_rtol)
UNEQUAL_TRACED_BACKWARD = 0.08516362366555208


def unequal(runs, check):
    """The fusion of unequal spheres with no symmetry plane converges once the centroid is held:
    every image's centroid is the first's, the climbing image is an index-1 saddle, the path the L2
    minimal energy path. Its energy has an intermediate minimum (the fused pear) between the
    climbing image's saddle and the end (the budded dumbbell the merge left), recorded in
    tools/report/2026-12-24-walls.md; the path traced down from the saddle, the centroid held,
    ends on the pear. Both fused ends reach the box's mirror face z = 0 (the same record)."""
    s, m, out = runs.string(UNEQUAL, ranks=2 if runs.mpi else None)
    check(s["status"] == "converged" and s["saddle_index"] == 1 and s["climbing"],
          "unequal pair, the centroid held: %s after %d iterations (%.0f s), climbing image %d, index %s (need converged, index 1)"
          % (s["status"], s["iterations"], s["wall_s"], s["saddle_image"], s["saddle_index"]))
    check(s["dG_rel"] < 1e-9 and s["dA_rel"] < 1e-6 and s["dV_rel"] < 1e-6 and s["centroid"][0] is None,
          "every image holds the centroid z = %.6f: largest |G|/V0^(4/3) %.1e (need < 1e-9), |A/A0 - 1| %.1e, |V/V0 - 1| %.1e (need < 1e-6)"
          % (s["centroid"][1], s["dG_rel"], s["dA_rel"], s["dV_rel"]))
    comps = [int(r["components"]) for r in m]
    check(comps[0] == 2 and comps[-1] == 1 and comps == sorted(comps, reverse=True) and s["E_saddle"] >= max(r["E"] for r in m) - 1e-12,
          "two spheres to one vesicle, once: components %s; the climbing image's E %.8f the path's largest" % (comps, s["E_saddle"]))
    fwd, bwd = s["barrier_forward"] - UNEQUAL_BARRIERS[0], s["barrier_backward"] - UNEQUAL_BARRIERS[1]
    check(max(abs(fwd), abs(bwd)) < 1e-7 and s["normal_gradient_max"] < 1e-5,
          "barriers %.10f (measured %.10f: %+.1e), %.10f (measured %.10f: %+.1e) (need within 1e-7); normal gradient %.1e (need < 1e-5)"
          % (s["barrier_forward"], UNEQUAL_BARRIERS[0], fwd, s["barrier_backward"], UNEQUAL_BARRIERS[1], bwd, s["normal_gradient_max"]))
    # The path traced down from that saddle, the centroid held (-trace_from): the same saddle and
    # start, and a fused end below the string's. In this box both fused ends reach the mirror face
    # z = 0 (tools/report/2026-12-24-walls.md): the check is of the trace, not of the pair's physics
    traced = UNEQUAL + ["-path", "trace", "-trace_from", os.path.join(out, "saddle.h5")]
    t, tm, _ = runs.string(traced, ranks=2 if runs.mpi else None)
    check(t["status"] == "converged" and t["saddle_index"] == 1 and abs(t["E_saddle"] - s["E_saddle"]) < 1e-8
          and abs(t["E_start"] - s["E_start"]) < 1e-8 and t["dG_rel"] < 1e-9 and t["centroid"][1] == s["centroid"][1],
          "traced from its saddle: %s, index %s, E_saddle %.10f (the string's %+.1e), E_start %+.1e off (need 1e-8), |G|/V0^(4/3) %.1e "
          "(need < 1e-9) at the string's centroid z %.6f" % (t["status"], t["saddle_index"], t["E_saddle"], t["E_saddle"] - s["E_saddle"],
                                                            t["E_start"] - s["E_start"], t["dG_rel"], t["centroid"][1]))
    bwd = t["barrier_backward"] - UNEQUAL_TRACED_BACKWARD
    check(tm[-1]["components"] == 1 and t["E_end"] < s["E_end"] - 0.04 and abs(bwd) < 1e-6,
          "the traced end: E %.8f, one component (%d), below the string's end %.8f by more than 0.04; its fission barrier "
          "%.8f (measured %.8f: %+.1e, need within 1e-6)" % (t["E_end"], tm[-1]["components"], s["E_end"], t["barrier_backward"],
                                                              UNEQUAL_TRACED_BACKWARD, bwd))
    # stopped after 30 points a branch (both kept with their multipliers, the centroid's among
    # them), then restarted: the same path
    cut = runs.folder()
    rc, _, err = runs.raw(traced + ["-trace_points", "30", "-out", cut], ranks=2 if runs.mpi else None)
    rc2, _, err2 = runs.raw(["-restart", cut, "-trace_points", "1000"], ranks=2 if runs.mpi else None)
    r = summary(cut) if rc2 == 0 else {}
    same = rc != 0 and "-trace_points 30 reached" in err and rc2 == 0 and all(r.get(k) == t[k] for k in ("E_start", "E_end", "barrier_forward", "barrier_backward", "centroid_force"))
    check(same, "stopped at 30 points a branch (exit %d) and restarted (exit %d): E_end %s, barriers %s, %s, the centroid's force %s "
          "(need the uninterrupted trace's to every digit: %s, %s, %s, %s) %s" % (
              rc, rc2, r.get("E_end"), r.get("barrier_forward"), r.get("barrier_backward"), r.get("centroid_force"), t["E_end"],
              t["barrier_forward"], t["barrier_backward"], t.get("centroid_force"), next((l for l in err2.splitlines() if "error" in l), "") if rc2 else ""))


# input/fusion_protein.opts whole (42 x 90 cells, 2 ranks): its barriers measured 2026-12-24 (233
# iterations, 21 s and 44 s for the first path and the ends; on 63 x 135 cells 0.167098, 0.001905,
# tools/report/2026-12-24-kG-field.md); the demo's scene on the same grid without the patch
# (measured then, 293 iterations): forward 0.197483, its saddle's neck r_0 3.70
PROTEIN = ["-options_file", os.path.join(INPUT, "fusion_protein.opts"), "-progress", "0"]
PROTEIN_BARRIERS = (0.16710679017858232, 0.0018997861806460126)
PROTEIN_PLAIN_FORWARD = 0.197483
# input/fusion_demo.opts' barriers (the same pair on 21 x 45 cells with no patch), measured
# 2026-12-24 on 1 rank (296 iterations); a patch at the spheres' centre (radius 2, its edge 8 eps
# from the membrane) moved them by 2.4e-7 and 1.6e-7 then: its tanh tail there, exp(-16) = 1e-7
DEMO_BARRIERS = (0.1973037316610553, 0.021423184756843794)


def protein(runs, check):
    """A ball of raised k_G where the membranes meet (the fusion proteins' scene): the string
    converges through an index-1 saddle; the patch lowers the fusion barrier below the plain pair's
    and holds the saddle's neck at its edge (radius 4, width 1), where the neck leaves the cheaper
    Gaussian modulus; the fused state stays a minimum (a small backward barrier above 0). A patch
    far from the contact leaves the demo's barriers; on a patch of radius 5 the fused state is no
    minimum: the string warns that its end split again."""
    out = runs.folder()
    rc, _, err = runs.raw(PROTEIN + ["-out", out], 2 if runs.mpi else None)
    if rc != 0:
        raise RuntimeError("vesicle string failed (%d): %s" % (rc, err.strip()[-500:]))
    s, m = summary(out), mep(out)
    check(s["status"] == "converged" and s["saddle_index"] == 1 and s["climbing"] and s["kG_field"] == "patches" and "warning" not in err,
          "fusion with k_G's patch: %s after %d iterations (%.0f s), climbing image %d, index %s, kG_field %s, no warning (need converged, index 1, patches)"
          % (s["status"], s["iterations"], s["wall_s"], s["saddle_image"], s["saddle_index"], s["kG_field"]))
    comps = [int(r["components"]) for r in m]
    check(comps[0] == 2 and comps[-1] == 1 and comps == sorted(comps, reverse=True) and s["E_saddle"] >= max(r["E"] for r in m) - 1e-12,
          "two spheres to one vesicle, once: components %s; the climbing image's E %.8f the path's largest" % (comps, s["E_saddle"]))
    fwd, bwd = s["barrier_forward"] - PROTEIN_BARRIERS[0], s["barrier_backward"] - PROTEIN_BARRIERS[1]
    check(max(abs(fwd), abs(bwd)) < 1e-7 and s["normal_gradient_max"] < 1e-5,
          "barriers %.10f (measured %.10f: %+.1e), %.10f (measured %.10f: %+.1e) (need within 1e-7); normal gradient %.1e (need < 1e-5)"
          % (s["barrier_forward"], PROTEIN_BARRIERS[0], fwd, s["barrier_backward"], PROTEIN_BARRIERS[1], bwd, s["normal_gradient_max"]))
    check(s["barrier_forward"] < PROTEIN_PLAIN_FORWARD - 0.01 and s["barrier_backward"] > 0 and 4 < s["neck_r0"] < 6,
          "the patch lowers fusion's barrier to %.6f (the plain pair's %.6f) and keeps the fused minimum (backward %.6f > 0); the saddle's neck r_0 %.3f at the patch's edge (need 4 to 6; plain 3.70)"
          % (s["barrier_forward"], PROTEIN_PLAIN_FORWARD, s["barrier_backward"], s["neck_r0"]))
    far = runs.string(PROTEIN + ["-cells", "21,45", "-kG_patch0_center", "0,11", "-kG_patch0_radius", "2"], ranks=2 if runs.mpi else None)[0]
    dfar = max(abs(far["barrier_forward"] - DEMO_BARRIERS[0]), abs(far["barrier_backward"] - DEMO_BARRIERS[1]))
    check(far["status"] == "converged" and far["kG_field"] == "patches" and dfar < 1e-6,
          "a patch far from the contact (the spheres' centre, 8 eps inside the membrane): barriers %.10f, %.10f, the demo's %.10f, %.10f to %.1e (need 1e-6)"
          % (far["barrier_forward"], far["barrier_backward"], DEMO_BARRIERS[0], DEMO_BARRIERS[1], dfar))
    # a patch of radius 5: the fused state splits again as its end relaxes (the linearized flow
    # from the plain pair's fused end does so too, tools/report/2026-12-24-kG-field.md), which the
    # string says, once, before it iterates; on the demo's grid, one iteration
    out = runs.folder()
    rc, _, err = runs.raw(PROTEIN + ["-cells", "21,45", "-kG_patch0_radius", "5", "-steps", "1", "-out", out], 2 if runs.mpi else None)
    warn = [line for line in err.splitlines() if "warning: the end image changed topology" in line]
    check(rc == 0 and len(warn) == 1 and "(1 to 2 components)" in warn[0],
          "a patch of radius 5: the fused end relaxes to two spheres, and the string warns once: %s" % (warn[0] if warn else "no warning (exit %d)" % rc))


def ranks(runs, check):
    """Images split over 2 ranks (one image group each) give the one-rank string."""
    apart(runs, check)
    ends_newton(runs, check)
    for what, extra in (("", []), (" (-step newton -climb)", ["-step", "newton", "-climb"])):
        _, one, _ = runs.string(SHORT + extra)
        _, two, _ = runs.string(SHORT + extra, ranks=2)
        d = max_rel(two, one)
        # measured 0 (bit for bit: each image is stepped on one rank either way); FFTW_MEASURE may
        # pick another plan in another process, which moves round-off
        check(d < 1e-12, "2 ranks (images split) = 1 rank after 40 iterations%s: max rel. difference over images %.1e (need < 1e-12)" % (what, d))
    # the same code in 3D (fields are fields): an eighth of a pair R* = 8 with three symmetry planes
    cube = ["-geometry", "cartesian", "-domain", "12,12,24", "-cells", "12,12,24", "-symmetry", "x,y,z", "-shape0_type", "sphere",
            "-shape0_center", "0,0,9", "-shape0_radius", "8", "-images", "4", "-steps", "5", "-init_merge_steps", "200",
            "-string_ends", "fixed", "-progress", "0", "-ksp_step_rtol", "1e-12"]
    # the linearized step's FGMRES to 1e-12: at its default 1e-3 a round-off difference (FFTW's
    # measured plans differ between processes) can change its iteration count, which moved this
    # string by 1e-6; at 1e-12 the two agree to 2.4e-15
    _, one, _ = runs.string(cube)
    _, two, _ = runs.string(cube, ranks=2)
    d = max_rel(two, one)
    comps = [int(r["components"]) for r in two]
    check(d < 1e-12 and comps[0] == 2 and comps[-1] == 1,
          "3D string (4 images, 5 iterations): 2 ranks = 1 rank to %.1e (need < 1e-12), components %s (need 2 ... 1)" % (d, comps))


def ends_newton(runs, check):
    """-string_ends_newton: the ends relaxed by Newton-Krylov reach their steady states (the whole
    residual of each end, recomputed at the end of the run, at round-off level)."""
    # the whole merge (SHORT's thin-necked end is closer to the pinched pair, where Newton goes)
    s, m, _ = runs.string(REDUCED + ["-images", "6", "-string_ends_newton", "-steps", "1", "-string_ends_rtol", "1e-9"])
    r0, r1 = m[0]["residual_full"], m[-1]["residual_full"]
    check(r0 < 1e-8 and r1 < 1e-8 and int(m[0]["components"]) == 2 and int(m[-1]["components"]) == 1,
          "-string_ends_newton: the ends' whole residuals %.1e and %.1e (need < 1e-8), components %d and %d" % (r0, r1, m[0]["components"], m[-1]["components"]))


def apart(runs, check):
    """-init_apart: the first path starts at the scene's pair drawn apart (the string's first image,
    pinned, is exactly that field), and the states between run through the separated pairs."""
    s, m, _ = runs.string(SHORT + ["-init_apart", "3,1.5", "-string_ends", "fixed", "-steps", "1"])
    e = json.loads(subprocess.run([runs.vesicle, "energy"] + REDUCED[:-2] + ["-shape0_center", "0,12.5", "-json"], capture_output=True, text=True, check=True).stdout)
    comps = [int(r["components"]) for r in m]
    check(abs(m[0]["E"] / e["E"] - 1) < 1e-12 and comps[:3] == [2, 2, 2] and comps[-1] == 1,
          "-init_apart 3,1.5: the first image is the pair 3 eps farther apart (E %.10f, by vesicle energy %.10f), components %s" % (m[0]["E"], e["E"], comps))


def restart(runs, check):
    """A string stopped and restarted ends where an uninterrupted one ends, also by Newton (each
    image's pseudo-time step is in the checkpoint)."""
    # smaller than SHORT (6 images, a 300-step merge): the sanitizer build runs it too
    args = SHORT + ["-checkpoint_every", "10", "-images", "6", "-init_merge_steps", "300"]
    restart_equal(runs, check, args, "")
    restart_equal(runs, check, args + ["-step", "newton", "-climb"], " (-step newton -climb)")


def restart_equal(runs, check, args, what):
    _, whole, _ = runs.string(args)
    part = runs.folder()
    runs.string([a if a != "40" else "20" for a in args], out=part)
    rc, _, err = runs.raw(["-restart", part, "-steps", "40"])
    d = max_rel(mep(part), whole) if rc == 0 else float("inf")
    rows = [int(r["iteration"]) for r in csv.DictReader(open(os.path.join(part, "log.csv")))]
    # measured 1e-14 (the restarted process plans its own FFTs)
    check(rc == 0 and d < 1e-12 and rows == list(range(40)),
          "restart at iteration 20 of 40 = uninterrupted run%s: max rel. difference %.1e (need < 1e-12); log.csv iterations 0..39 once each: %s" % (what, d, rows == list(range(40))))


def bad_input(runs, check):
    """Each mistake: one line naming the key, exit 2, and no output folder."""
    other = os.path.join(runs.top, "other.h5")
    subprocess.run([runs.vesicle, "energy", "-domain", "14,30", "-cells", "20,44", "-shape0_type", "sphere",
                    "-shape0_center", "0,11", "-shape0_radius", "10", "-save", other], capture_output=True, check=True)
    good = os.path.join(runs.top, "good.h5")
    subprocess.run([runs.vesicle, "energy", "-domain", "14,30", "-cells", "21,45", "-shape0_type", "sphere",
                    "-shape0_center", "0,11", "-shape0_radius", "10", "-save", good], capture_output=True, check=True)
    missing = os.path.join(runs.top, "missing.h5")
    cases = [
        ("two images", REDUCED + ["-images", "2"], "-images: a string needs at least 3 images, got 2"),
        ("a path of another grid", REDUCED + ["-init_path", good + "," + other], "-init_path: '%s' was written on another grid" % other),
        ("a missing path file", REDUCED + ["-init_path", good + "," + missing], "-init_path: cannot read '%s'" % missing),
        ("a path of one file", REDUCED + ["-init_path", good], "-init_path: expected at least 2 field files"),
        ("an empty folder", REDUCED + ["-init_path", runs.top], "-init_path: the folder '%s' holds no snap_*.h5" % runs.top),
        ("climbing threshold", REDUCED + ["-climb", "-climb_rtol", "0"], "-climb_rtol: expected a fraction of the first residual in (0, 1]"),
        ("unknown interpolation", REDUCED + ["-reparam", "spline"], "-reparam: expected linear|cubic"),
        ("Anderson", REDUCED + ["-anderson", "4"], "-anderson: not with string"),
        ("-init", ["-domain", "14,30", "-cells", "21,45", "-symmetry", "z", "-init", good], "-init: a string starts from -init_path"),
        ("-init_apart increasing", REDUCED + ["-init_apart", "2,4"], "-init_apart: expected decreasing distances"),
        ("-init_apart no pair", REDUCED + ["-symmetry", "none", "-init_apart", "2"], "-init_apart: expected a pair to draw apart"),
        ("-string_dt_max", REDUCED + ["-step", "newton", "-string_dt_max", "0"], "-string_dt_max: expected a positive largest pseudo-time step"),
        ("-index without -climb", REDUCED + ["-index", "2"], "-index: the index is the climbing image's; expected -climb"),
        ("newton, penalty", REDUCED + ["-step", "newton", "-constraint_method", "augmented"], "-constraint_method: -step newton solves for the exact multipliers"),
    ]
    for name, args, want in cases:
        out = runs.folder()
        rc, _, err = runs.raw(args + ["-out", out])
        lines = [l for l in err.splitlines() if l.strip()]
        ok = rc == 2 and len(lines) == 1 and want in lines[0] and not os.path.exists(out)
        check(ok, "bad input: %-24s exit %d: %s" % (name, rc, lines[0] if len(lines) == 1 else repr(err[:300])))
    out = runs.folder()
    rc, _, err = runs.raw(REDUCED + ["-images", "4", "-init_merge_steps", "300", "-string_ends", "fixed", "-step", "stabilized", "-dt", "40", "-out", out])
    s = summary(out) if os.path.exists(os.path.join(out, "summary.json")) else {}
    check(rc == 1 and "became NaN or Inf (dt = 40 too large?)" in err and s.get("status") == "diverged"
          and os.path.exists(os.path.join(out, "checkpoint.h5")) and not os.path.exists(os.path.join(out, "string.h5")),
          "a blow-up (stabilized dt 40) stops with one message, summary status 'diverged', the checkpoint kept, no string.h5: %s"
          % [l for l in err.splitlines() if l.startswith("vesicle: error")][:1])
    rc, _, err = runs.raw(["-restart", os.path.join(runs.top, "nothing")])
    check(rc == 2 and "not a vesicle run folder" in err, "-restart of a folder that is no run is refused: %s" % err.strip())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("vesicle")
    ap.add_argument("what", choices=["fusion", "newton", "ranks", "restart", "bad-input", "unequal", "protein"])
    ap.add_argument("--mpiexec", default="")
    a = ap.parse_args()
    runs = Runs(a.vesicle, shlex.split(a.mpiexec))
    check = Checks()
    try:
        {"fusion": fusion, "newton": newton, "ranks": ranks, "restart": restart, "bad-input": bad_input, "unequal": unequal, "protein": protein}[a.what](runs, check)
    finally:
        runs.close()
    check.finish()


if __name__ == "__main__":
    main()
