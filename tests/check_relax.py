#!/usr/bin/python3
"""End-to-end checks of `vesicle relax` through its command line and output folder.

usage: check_relax.py VESICLE physics|steady|anderson|restart|multigrid|validation|bad-input|ranks|fft|torus|defaults [--mpiexec "CMD -n"]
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

from checks import EARLIER_DEFAULTS, Checks

HERE = os.path.dirname(os.path.abspath(__file__))
INPUT = os.path.join(os.path.dirname(HERE), "input")
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "tools"))
from path_point import crossing  # noqa: E402  (the same reading of log.csv as the tool's)
PAPER_PAIR = (1.941, -1.023)  # the paper's Appendix B: E_B, E_G of the two spheres at steady state
PAPER_TORUS = (1.831, -4.813e-2)  # the paper's Appendix B: E_B, E_G of the torus at its run's final time
# E at the steady state of input/torus_paper.opts (measured 2026-12-16 with Anderson to a residual 3.6e-12)
TORUS_PAPER_STEADY_E = 1.782672751588385
# E_B where E_G reaches the paper's -0.04813 on torus_paper's path, as tests/README.md quotes it
# (measured 2026-12-16: 1.8309985734 at step 217289; a fixed 220000 steps, reproducible to round-off)
TORUS_PAPER_CROSSING_EB = 1.8309986
SPHERE = ["-domain", "24,24", "-cells", "48,48", "-symmetry", "z", "-shape0_type", "sphere",
          "-shape0_center", "0,0", "-shape0_radius", "10", "-quadrature", "corrected", "-every", "0",
          "-progress", "0"]



class Runs:
    """Runs vesicle relax in fresh folders under one temporary directory."""

    def __init__(self, vesicle, mpi=None):
        self.vesicle, self.mpi, self.top, self.n = vesicle, mpi or [], tempfile.mkdtemp(prefix="vesicle-relax-"), 0

    def folder(self):
        self.n += 1
        return os.path.join(self.top, "run%d" % self.n)

    def raw(self, args, ranks=None):
        """vesicle relax ARGS as given: the user's defaults for every key ARGS leaves out."""
        cmd = (self.mpi + [str(ranks)] if ranks else []) + [self.vesicle, "relax"] + args
        p = subprocess.run(cmd, capture_output=True, text=True)
        return p.returncode, p.stdout, p.stderr

    def relax(self, args, out=None, ranks=None):
        out = out or self.folder()
        rc, _, err = self.raw(args + ["-out", out], ranks)
        if rc != 0:
            raise RuntimeError("vesicle relax failed (%d): %s" % (rc, err.strip()[-500:]))
        return summary(out), out

    def close(self):
        shutil.rmtree(self.top, ignore_errors=True)


def summary(out):
    return json.load(open(os.path.join(out, "summary.json")))


def log(out):
    return list(csv.DictReader(open(os.path.join(out, "log.csv"))))


def physics(runs, check):
    """Each term's sign and scale on a sphere, and the constraints at steady state, by the user's
    relax (the linearized step with projection at dt 80)."""
    s0, _ = runs.relax(SPHERE + ["-m", "0", "-constrain", "none", "-steps", "0"])
    r0 = (3 * s0["V"] / (4 * math.pi)) ** (1 / 3)
    # A free sphere with m = 0 is stationary in the sharp limit only: at finite eps its volume
    # radius drifts slowly, at a constant rate (measured 2026-12-21 with the defaults: -4.7e-9 R
    # per unit time with k_G = 0, t = 4e4 to 1.6e5; +3.5e-7 with k_G = -1, the phase-field Gaussian
    # term's force swelling it), which the defaults' steady test rightly does not call converged
    # (2000 steps of dt 80: -7.6e-4 and +5.6e-2). So the check runs the time the earlier one did
    # (t = 2000, 25 steps of dt 80) and bounds the change there: measured 1.13e-5 with k_G = 0
    # (1.97e-5 at most on the way: the first steps settle the tanh profile) and 1.81e-3 with
    # k_G = -1 (it swells: need > 0); the bounds are about 5 and 2.8 times those
    for kG, lo, bound in (("0", -1e-4, 1e-4), ("-1", 0.0, 5e-3)):
        s, _ = runs.relax(SPHERE + ["-m", "0", "-kG", kG, "-constrain", "none", "-t_end", "2000"])
        r1 = (3 * s["V"] / (4 * math.pi)) ** (1 / 3)
        check(lo < r1 / r0 - 1 < bound,
              "m = 0, k_G = %s: a free sphere keeps its radius over t = %g (%d steps of dt %g): volume radius %.6f -> %.6f (%+.2e, need in (%g, %g))"
              % (kG, s["t"], s["steps"], s["dt"], r0, r1, r1 / r0 - 1, lo, bound))
    # The balance is the bending force: with k_G = -k the phase-field Gaussian term adds a force
    # at finite eps (R = 20, m = -0.025: dp = -1.227e-5 against -1.480e-5 with k_G = 0). Measured
    # 2026-12-21 with the defaults: -2.19 %, -0.58 % (mR = +0.5, R = 10, 20), -1.70 %, -0.39 %
    # (mR = -0.5; -1.84 %, -0.82 % by the earlier defaults' looser steady test)
    for m0 in (0.5, -0.5):
        devs = []
        for R in (10, 20):
            m, L = m0 / R, 24 if R == 10 else 36
            args = ["-domain", "%d,%d" % (L, L), "-cells", "%d,%d" % (2 * L, 2 * L), "-shape0_radius", str(R)]
            s, _ = runs.relax(SPHERE + args + ["-m", str(m), "-kG", "0", "-constrain", "volume", "-steps", "6000", "-tol", "1e-11"])
            pred = 2 * m * (1 - m * R) / (4 * math.pi * R * R)
            devs.append(s["dp"] / pred - 1)
            check(s["status"] == "converged" and abs(devs[-1]) < 0.05 and abs(s["dV_rel"]) < 1e-7,
                  "m R = %+.1f, R = %d, volume constrained, k_G = 0: -2m(1 - mR) + 4 pi dp R^2 = 0 gives dp = %.4e, measured %.4e (%+.2f %%, need < 5 %%); dV/V0 = %.1e (need < 1e-7)"
                  % (m0, R, pred, s["dp"], 100 * devs[-1], s["dV_rel"]))
        check(abs(devs[1]) < abs(devs[0]), "m R = %+.1f: the deviation shrinks with lambda = eps/R: %+.2f %% at R = 10, %+.2f %% at R = 20"
              % (m0, 100 * devs[0], 100 * devs[1]))
    s, _ = runs.relax(SPHERE + ["-m", "-0.05", "-kG", "0", "-constrain", "area,volume", "-steps", "5000"])
    # 1e-8: -ctol's default, which the steady-state test requires of each constraint (measured
    # 2026-12-21 with the defaults' projection 6.0e-15 and 2.0e-15; the augmented Lagrangian's,
    # before: -4.7e-9 and -7.8e-9)
    check(s["status"] == "converged" and abs(s["dA_rel"]) <= 1e-8 and abs(s["dV_rel"]) <= 1e-8,
          "area and volume constrained: dA/A0 = %.1e, dV/V0 = %.1e at steady state (need <= 1e-8, -ctol)" % (s["dA_rel"], s["dV_rel"]))
    s, out = runs.relax(SPHERE + ["-m", "-0.05", "-kG", "-1", "-constrain", "area,volume", "-constraint_method", "projection", "-steps", "200"])
    worst = max(max(abs(float(r["A"]) / s["A0"] - 1), abs(float(r["V"]) / s["V0"] - 1)) for r in log(out)[1:])
    check(worst < 1e-13, "projection: A and V on target after every step of 200: max relative error %.1e (need < 1e-13)" % worst)


def steady(runs, check):
    """The steady state does not depend on dt, on the step, on the constraint method or on the
    solver tolerance: the configurations are what this check varies, so each run names its own
    (the stabilized step and the augmented Lagrangian among them, which users no longer get
    unasked), and the user's defaults (the linearized step with projection at dt 80) are one of
    them. Every run goes to a residual 1e-8 of its first value and stops on that alone (-etol 0):
    a slow mode (along which E_h even rises a little, the R_h / grad E_h gap) takes the state 5e-8
    further in E after the earlier default test (-rtol 1e-3) is met, which the plain stabilized
    step at dt 0.8 needs 1.1e5 steps to cross (measured 2026-12-16). Anderson mixing reaches the
    same fixed point in ~1000."""
    base = SPHERE + ["-m", "-0.05", "-kG", "0", "-constrain", "area,volume", "-steps", "300000", "-tol", "1e-14", "-rtol", "1e-8", "-etol", "0"]
    stab, acc = ["-step", "stabilized"], ["-anderson", "5", "-constraint_method", "projection"]
    aug = ["-constraint_method", "augmented"]
    ref, _ = runs.relax(base + stab + ["-dt", "1.6"] + acc)
    for extra in ([], stab + aug + ["-dt", "0.8"], stab + ["-dt", "0.4"] + acc, stab + ["-dt", "1.6", "-solver_tol", "1e-11"] + acc,
                  stab + ["-dt", "1.6", "-solver", "smg"] + acc, ["-dt", "4", "-step", "linearized"] + aug,
                  ["-dt", "20", "-step", "linearized", "-constraint_method", "projection"],
                  ["-dt", "20", "-step", "linearized", "-constraint_method", "projection", "-ksp_step_rtol", "1e-10"]):
        s, _ = runs.relax(base + extra)
        d = max(abs(s[k] / ref[k] - 1) for k in ("E", "E_B", "A", "V"))
        # measured 2026-12-16: 3.1e-12 to 9.5e-12 (earlier 2.2e-12 to 1.5e-11): each run stops at
        # a residual 1e-8 of its first value, a little short of the fixed point along the slow
        # mode; 1e-10 is about 10x the largest (the defaults' run: tests/README.md, relax_steady)
        check(d < 1e-10 and s["status"] == ref["status"] == "converged" and all(math.isfinite(s[k]) for k in ("E", "A", "V")),
              "steady state with %s = with -step stabilized -dt 1.6 -anderson 5 (projection, -solver_tol 1e-4): max rel. difference of E, E_B, A, V %.1e (need < 1e-10); %d and %d steps"
              % (" ".join(extra) or "the defaults (%s, %s, dt %g)" % (s["step"], s["constraint_method"], s["dt"]), d, s["steps"], ref["steps"]))


def anderson(runs, check):
    """Anderson mixing finds the step's own fixed point R_h = 0, whatever its depth and dt, and gets
    there while the plain step is still crawling along a slow mode (measured 2026-12-16: depth 5 and 8
    take 773 and 208 steps to a residual 1e-8 of its first value; the plain step is at 1.7e-5 after
    20000 steps, its E still 3.5e-8 off after 4000). The configuration is what is tested: mixing
    of the stabilized step at the small dt where its slow mode makes it crawl (the user's
    linearized step at dt 80 has no such crawl: relax_defaults), so it is named here, and every
    run stops on the residual alone (-etol 0)."""
    base = SPHERE + ["-step", "stabilized", "-etol", "0", "-m", "-0.05", "-kG", "0", "-constrain", "area,volume", "-constraint_method", "projection",
                     "-steps", "3000", "-tol", "1e-14", "-rtol", "1e-8", "-solver_tol", "1e-11"]
    ref, _ = runs.relax(base + ["-dt", "1.6", "-anderson", "5"])
    check(ref["status"] == "converged" and ref["steps"] < 1500, "anderson: -anderson 5 -dt 1.6 reaches residual 1e-8 x the first in %d steps (need converged within 1500)" % ref["steps"])
    for extra in (["-dt", "0.8", "-anderson", "5"], ["-dt", "1.6", "-anderson", "8"]):
        s, _ = runs.relax(base + extra)
        d = max(abs(s[k] / ref[k] - 1) for k in ("E", "E_B", "A", "V"))
        check(s["status"] == "converged" and d < 1e-10, "anderson: fixed point with %s = with -anderson 5 -dt 1.6: max rel. difference of E, E_B, A, V %.1e (need < 1e-10), %d steps" % (" ".join(extra), d, s["steps"]))
    _, out = runs.relax(base + ["-dt", "1.6", "-steps", "4000"])
    rows = log(out)
    far, near = (abs(float(rows[n]["E"]) / ref["E"] - 1) for n in (400, 4000))
    check(near < far and near < 1e-7, "anderson: the plain step's E approaches the mixed fixed point: rel. distance %.1e at step 400, %.1e at step 4000 (need decreasing, < 1e-7)" % (far, near))


def restart(runs, check):
    """A run stopped and restarted ends where an uninterrupted one ends."""
    args = ["-options_file", os.path.join(INPUT, "two_spheres_rz.opts"), "-every", "20", "-checkpoint_every", "10", "-progress", "0"]
    full, _ = runs.relax(args + ["-steps", "60"])
    part_dir = runs.folder()
    runs.relax(args + ["-steps", "30"], out=part_dir)
    rc, _, err = runs.raw(["-restart", part_dir, "-steps", "60"])
    s = summary(part_dir)
    d = max(abs(s[k] / full[k] - 1) for k in ("E", "E_aug", "A", "V"))
    rows = [int(r["step"]) for r in log(part_dir)]
    # measured 0 (bit for bit); 1e-13: the restarted process times its own FFTW_MEASURE plans,
    # which can move the round-off (identical runs measured up to 2.3e-15 apart), while one step
    # more or less moves E by 4.7e-5 at step 60
    check(rc == 0 and d < 1e-13 and rows == list(range(61)),
          "restart at step 30 of 60 = uninterrupted run: max rel. difference %.1e (need < 1e-13); log.csv steps 0..60 once each: %s" % (d, rows == list(range(61))))
    # every attribute of the checkpoint comes back: the run's counters and the image's constraint
    # state, as the summary reports them (the wall time only accumulates)
    keys = ("steps", "t", "energy_increases", "projection_misses", "solver_its_per_step", "gamma", "dp", "A0", "V0", "M1", "M2")
    off = [k for k in keys if not (s[k] == full[k] or abs(s[k] - full[k]) <= 1e-13 * abs(full[k]))]
    check(rc == 0 and not off and s["wall_s"] > 0,
          "restart: %s as the uninterrupted run's (need within 1e-13; off: %s), wall %.2f s accumulated" % (", ".join(keys), ", ".join(off) or "none", s["wall_s"]))
    # the steady test's state (the first residual, the last energy and the histories its binding
    # estimate reads, all in the checkpoint) ends a restarted run where the uninterrupted one
    # converges: with the defaults, whose test reads the histories
    sph = SPHERE + ["-m", "-0.05", "-kG", "0"]
    whole, _ = runs.relax(sph)
    half_dir = runs.folder()
    runs.relax(sph + ["-steps", str(whole["steps"] // 2)], out=half_dir)
    rc2, _, _ = runs.raw(["-restart", half_dir, "-steps", "100000"])
    h = summary(half_dir)
    check(rc2 == 0 and whole["status"] == h["status"] == "converged" and h["steps"] == whole["steps"] and abs(h["E"] / whole["E"] - 1) < 1e-13,
          "restart of a converging run at step %d: %s at step %d, the uninterrupted run %s at step %d (need the same step), E rel. diff %.1e"
          % (whole["steps"] // 2, h["status"], h["steps"], whole["status"], whole["steps"], abs(h["E"] / whole["E"] - 1)))
    # a converged run restarted under the same tolerances has nothing to do: it says so and
    # rewrites nothing (the same bytes in every file)
    before = {f: open(os.path.join(half_dir, f), "rb").read() for f in sorted(os.listdir(half_dir))}
    rc3, _, err3 = runs.raw(["-restart", half_dir, "-steps", "100000"])
    after = {f: open(os.path.join(half_dir, f), "rb").read() for f in sorted(os.listdir(half_dir))}
    check(rc3 == 0 and "nothing to do" in err3 and before == after,
          "restart of a converged run: exit %d, says 'nothing to do': %s, its %d files unchanged: %s"
          % (rc3, "nothing to do" in err3, len(before), before == after))
    rc, _, err = runs.raw(["-restart", part_dir, "-steps", "80", "-dt", "0.8"])
    check(rc == 0 and summary(part_dir)["steps"] == 80, "a restart continues further with -steps 80 (%s)" % err.strip().splitlines()[-1][:100])
    files = sorted(os.listdir(part_dir))
    want = {"log.csv", "summary.json", "final.h5", "final.xmf", "checkpoint.h5", "run.opts", "snap_000020.h5", "snap_000020.xmf"}
    check(want <= set(files) and not [f for f in files if f.endswith(".tmp")],
          "output folder holds %s and no temporary files" % ", ".join(sorted(want)))


def multigrid(runs, check):
    """PCG iterations per Helmholtz solve do not grow with the grid. The configuration is what is
    tested: the stabilized step makes exactly two Helmholtz solves a step, so that the summary's
    iterations per step are twice those per solve (the linearized step's FGMRES makes as many as
    it iterates); so its steps are named here."""
    for geom, sizes in (("r-z", (40, 80, 160)), ("3D", (24, 48, 96))):
        its = []
        for n in sizes:
            if geom == "r-z":
                args = ["-domain", "40,40", "-cells", "%d,%d" % (n, n), "-shape0_type", "sphere", "-shape0_center", "0,20"]
            else:
                args = ["-geometry", "cartesian", "-domain", "20,20,20", "-cells", "%d,%d,%d" % (n, n, n), "-symmetry", "x,y,z",
                        "-shape0_type", "sphere", "-shape0_center", "0,0,0"]
            s, _ = runs.relax(EARLIER_DEFAULTS + args + ["-shape0_radius", "10", "-steps", "5", "-every", "0", "-progress", "0", "-solver", "pfmg"])
            its.append(s["solver_its_per_step"] / 2)
        check(max(its) <= 1.5 * min(its), "multigrid %s: PCG-PFMG iterations per solve %s on %s cells per direction (need max <= 1.5 min)"
              % (geom, " ".join("%.1f" % i for i in its), ", ".join(map(str, sizes))))


def quoted(check, what, s, figures):
    """This code's figures as tests/README.md quotes them: each within half a unit of its last
    quoted digit, i.e. the value rounds to the quoted figure. figures: (key, quoted text)."""
    parts, ok = [], True
    for key, text in figures:
        half = 0.5 * 10.0 ** -len(text.split(".")[1])
        gap = s[key] - float(text)
        ok = ok and abs(gap) <= half
        parts.append("%s %.7f (quoted %s: %+.1e, need within %.0e)" % (key, s[key], text, gap, half))
    check(ok, "%s: %s" % (what, ", ".join(parts)))


def validation(runs, check):
    """The paper's Appendix B scenes at CI size: topology kept or changed as the paper says, and
    the energies tests/README.md quotes for these runs (to their last digit: the converged runs
    stop within ~10 steps of the same place, which moves E_B by ~2e-6, and the fixed-length runs
    repeat to round-off, so half a unit of the quoted 4th decimal is the bound that matters).
    Each scene runs as a user runs it, its scene file's own step and the user's defaults for the
    rest (a scene file is read where -options_file stands, so later options override it), except
    the 3D pair at eps = 2h, whose monotone energy is the stabilized step's property (named), and
    the dumbbell's merge, which names the user's step to override the stabilized step of
    close_spheres_kG0.opts."""
    # the scene as a user runs it: its own step, and the defaults' steady test
    s, out = runs.relax(["-options_file", os.path.join(INPUT, "two_spheres_rz.opts"), "-every", "0", "-progress", "0"])
    dB, dG = s["E_B"] / PAPER_PAIR[0] - 1, s["E_G"] / PAPER_PAIR[1] - 1
    check(s["status"] == "converged" and s["components"] == 2 and abs(s["euler"] - 4) < 0.3 and s["energy_increases"] == 0
          and max(abs(dB), abs(dG)) < 0.005,
          "two spheres, r-z, k_G = -k, the paper's grid: %s after %d steps, components %d, euler %.3f (need converged, 2, 4 +- 0.3), "
          "E_B %.4f (paper %.3f: %+.2f %%), E_G %.4f (paper %.3f: %+.2f %%; need within 0.5 %%), energy increases %d"
          % (s["status"], s["steps"], s["components"], s["euler"], s["E_B"], PAPER_PAIR[0], 100 * dB, s["E_G"], PAPER_PAIR[1], 100 * dG,
             s["energy_increases"]))
    # measured 2026-12-16 to a residual 5e-10 of the first (dt 40 and 80 agreeing to 1e-11):
    # 1.9407902, -1.0228999; the binding steady test stops within 3e-9 of it
    quoted(check, "two spheres, r-z: this code's quoted steady state", s, (("E_B", "1.9408"), ("E_G", "-1.0229")))
    # the scene's own step (linearized, dt 40), 600 of its 2322 steps to convergence (t = 24000;
    # until 2026-12-21 600 stabilized steps of dt 0.8, t = 480: E_B 2.0161309, E_G -1.0590567)
    s, out = runs.relax(["-options_file", os.path.join(INPUT, "two_spheres_3d.opts"), "-steps", "600", "-every", "0", "-progress", "0"])
    check(s["components"] == 2 and abs(s["euler"] - 4) < 0.3,
          "two spheres, 3D, eps = h, k_G = -k: stay two: components %d, euler %.3f, E_B %.4f, E_G %.4f, %s after %d steps of dt %g"
          % (s["components"], s["euler"], s["E_B"], s["E_G"], s["status"], s["steps"], s["dt"]))
    # a fixed 600 steps, measured 2026-12-21: 1.9308787, -1.0205200 (euler 4.0821, 4 energy
    # increases: eps = h); quoted to 4 decimals, as the linearized step's FGMRES (to 1e-3) may take
    # another iteration count on another build
    quoted(check, "two spheres, 3D, eps = h, after 600 steps", s, (("E_B", "1.9309"), ("E_G", "-1.0205")))
    s, out = runs.relax(["-options_file", os.path.join(INPUT, "close_spheres_kG0.opts"), "-steps", "12000", "-every", "0", "-progress", "0"])
    check(s["components"] == 1 and abs(s["euler"] - 2) < 0.3 and s["energy_increases"] == 0,
          "close spheres, k_G = 0: merge within 12000 steps: components %d, euler %.3f (need 1, 2 +- 0.3), E_B %.4f, energy increases %d"
          % (s["components"], s["euler"], s["E_B"], s["energy_increases"]))
    # with k_G = 0, euler (4 x the unit-modulus Gaussian integral) is this run's Gaussian figure;
    # measured 2026-12-16: E_B 1.7843975, euler 2.2457060 after the fixed 12000 steps
    quoted(check, "close spheres, k_G = 0, after 12000 steps", s, (("E_B", "1.7844"), ("euler", "2.25")))
    # the dumbbell test at CI size (R = 10, v = 0.737): the pair merged with k_G = 0 and relaxed to its
    # steady state, then relaxed with k_G = -k, stays one vesicle (a thin, just-merged neck does not:
    # measured, it divides again)
    # the merge by the user's step (the scene file names the stabilized step, so the defaults are
    # named here to override it), then the user's defaults alone
    quiet = ["-every", "0", "-progress", "0"]
    lin = ["-step", "linearized", "-constraint_method", "projection", "-dt", "80"]
    merged, mout = runs.relax(["-options_file", os.path.join(INPUT, "close_spheres_kG0.opts"), "-steps", "20000"] + lin + quiet)
    s, _ = runs.relax(["-geometry", "axisymmetric", "-domain", "30,30", "-cells", "60,60", "-symmetry", "z", "-init", os.path.join(mout, "final.h5"),
                       "-kG", "-1", "-steps", "8000"] + quiet)
    check(merged["status"] == s["status"] == "converged" and merged["components"] == s["components"] == 1 and abs(s["euler"] - 2) < 0.3,
          "dumbbell (R = 10): merged with k_G = 0 (%s, %d steps, E_B %.4f), then with k_G = -k %s after %d steps: components %d, euler %.3f "
          "(need converged, 1, 2 +- 0.3), E_B %.4f, E_G %.4f" % (merged["status"], merged["steps"], merged["E_B"], s["status"], s["steps"],
                                                               s["components"], s["euler"], s["E_B"], s["E_G"]))
    # measured 2026-12-21 with the defaults (dt 80, the binding steady test): merged E_B 1.6095785
    # (3844 steps); then E_B 1.6336005, E_G -0.5496604 (4296 steps). Until then, at dt 40 with the
    # earlier -rtol 1e-3 and no -etol: 1.6095923 (3292 steps), then 1.6335093, -0.5495398 (1632
    # steps), which the binding test runs on from
    quoted(check, "dumbbell (R = 10), merged with k_G = 0", merged, (("E_B", "1.6096"),))
    quoted(check, "dumbbell (R = 10), then k_G = -k", s, (("E_B", "1.6336"), ("E_G", "-0.5497")))
    s, out = runs.relax(["-options_file", os.path.join(INPUT, "torus.opts"), "-steps", "1000", "-every", "0", "-progress", "0"])
    check(s["components"] == 1 and abs(s["euler"]) < 0.3 and s["energy_increases"] == 0,
          "torus: stays a torus: components %d, euler %.3f (need 1, 0 +- 0.3), E_B %.4f (paper 1.831), E_G %.4f, energy increases %d"
          % (s["components"], s["euler"], s["E_B"], s["E_G"], s["energy_increases"]))
    # measured 2026-12-16: E_B 1.8305256, euler 0.1501936 after the fixed 1000 steps
    quoted(check, "torus, after 1000 steps", s, (("E_B", "1.8305"), ("euler", "0.15")))
    # where the gap between R_h and grad E_h is small (eps = 2h), the 3D energy is monotone too:
    # E_aug falling at every step is the stabilized step's property (energy stability at any
    # dt below its limit), so this run names that configuration, as when it was measured
    s, out = runs.relax(["-options_file", os.path.join(INPUT, "two_spheres_3d.opts"), "-step", "stabilized", "-constraint_method", "augmented", "-dt", "0.8", "-cells", "40,40,66", "-steps", "300", "-every", "0", "-progress", "0"])
    check(s["components"] == 2 and s["energy_increases"] == 0,
          "two spheres, 3D, eps = 2h: components %d, energy increases %d in 300 steps (need 2, 0), E_B %.4f, E_G %.4f"
          % (s["components"], s["energy_increases"], s["E_B"], s["E_G"]))
    # measured 2026-12-16: 2.0245007, -1.0583971 after the fixed 300 steps
    quoted(check, "two spheres, 3D, eps = 2h, after 300 steps", s, (("E_B", "2.0245"), ("E_G", "-1.0584")))


# Steady states of scenes run with the defaults alone, measured 2026-12-16 to a residual 1e-12 of
# the first (three runs agreeing to 1e-11): a sphere with m* = -0.05 (k_G = 0) and a prolate
# capsule (L = 1.753 R, k_G = 0), both constraints, h = eps/2, half boxes.
DEFAULT_SCENES = (
    ("sphere, m* = -0.05", ["-domain", "24,24", "-cells", "48,48", "-symmetry", "z", "-shape0_type", "sphere", "-shape0_center", "0,0",
                             "-shape0_radius", "10", "-m", "-0.05", "-kG", "0"], 2.2415699743763),
    ("prolate capsule", ["-domain", "24,40", "-cells", "48,80", "-symmetry", "z", "-shape0_type", "capsule", "-shape0_center", "0,0",
                         "-shape0_radius", "10", "-shape0_length", "17.53", "-kG", "0"], 1.18681289203),
)


def defaults(runs, check):
    """A new user's run, no step options: the defaults get to the steady state, and 'converged'
    is not said far from it (the local test alone stopped these 2.5e-6 to 1.5e-8 short)."""
    for name, args, Einf in DEFAULT_SCENES:
        s, _ = runs.relax(args + ["-every", "0", "-progress", "0"])
        err = s["E"] / Einf - 1
        check(s["status"] == "converged" and abs(err) < 1e-7 and abs(s["dA_rel"]) < 1e-12 and abs(s["dV_rel"]) < 1e-12,
              "defaults, %s: %s after %d %s steps of dt %g (%.1f s), E = %.10f, %.1e from the steady state (need converged, within 1e-7: the "
              "binding test measured within 8.6e-8), dA/A0 %.1e, dV/V0 %.1e (need < 1e-12)"
              % (name, s["status"], s["steps"], s["step"], s["dt"], s["wall_s"], s["E"], err, s["dA_rel"], s["dV_rel"]))


def torus(runs, check):
    """The paper's torus values are a point on its relaxation path: with the paper's spectral
    derivatives on its grid, E_B where E_G reaches -0.04813 is the paper's 1.831 to its last digit
    (measured 2026-12-16: 1.8309986 at step 217289; the steady state is 1.8339, -0.0512)."""
    s, out = runs.relax(["-options_file", os.path.join(INPUT, "torus_paper.opts"), "-every", "0", "-progress", "0"])
    p = crossing(log(out), "E_G", PAPER_TORUS[1])
    check(p is not None and abs(p["E_B"] - PAPER_TORUS[0]) < 5e-4,
          "torus, spectral, the paper's grid: where E_G reaches %.5f (step %s), E_B = %s (paper %.3f, need within 5e-4, its last digit)"
          % (PAPER_TORUS[1], "%.0f" % p["step"] if p else "never", "%.7f" % p["E_B"] if p else "-", PAPER_TORUS[0]))
    gap = p["E_B"] - TORUS_PAPER_CROSSING_EB if p else math.nan
    check(abs(gap) <= 5e-8, "torus, spectral: that E_B %s against this code's quoted %.7f: %+.1e (need within 5e-8, its last digit)"
          % ("%.10f" % p["E_B"] if p else "-", TORUS_PAPER_CROSSING_EB, gap))
    # dA/A0, dV/V0 measured 2026-12-16: -7.9e-14, 2.0e-12 after 220000 augmented-Lagrangian steps;
    # 2e-11 is 10x the larger
    check(s["components"] == 1 and abs(s["euler"]) < 0.3 and s["energy_increases"] == 0 and abs(s["dA_rel"]) < 2e-11 and abs(s["dV_rel"]) < 2e-11,
          "torus, spectral: components %d, euler %.3f (need 1, 0 +- 0.3), energy increases %d (need 0), dA/A0 %.1e, dV/V0 %.1e (need < 2e-11)"
          % (s["components"], s["euler"], s["energy_increases"], s["dA_rel"], s["dV_rel"]))
    true = (s["E_aug"] - TORUS_PAPER_STEADY_E) / abs(s["E_aug"])
    est = s["E_to_go"]
    check(est is not None and abs(est / true - 1) < 0.5,
          "torus, spectral: after %d steps summary.json E_to_go = %s, the decrease still to come is %.2e (need the ratio in 0.5..1.5)"
          % (s["steps"], "%.2e" % est if est is not None else "null", true))


def own_lines(err):
    """The non-empty stderr lines of the program, without Open MPI's report of a non-zero exit
    (blocks framed by lines of dashes)."""
    lines, inside = [], False
    for l in err.splitlines():
        if l.startswith("-----"):
            inside = not inside
        elif not inside and l.strip():
            lines.append(l)
    return lines


def bad_input(runs, check):
    """Each mistake: one line naming the key, non-zero exit, and no output folder."""
    base = SPHERE + ["-steps", "2"]
    exists = runs.folder()
    os.mkdir(exists)
    empty = os.path.join(runs.top, "empty.h5")
    subprocess.run([runs.vesicle, "energy", "-domain", "24,24", "-cells", "48,48", "-shape0_type", "sphere",
                    "-shape0_center", "0,0", "-shape0_radius", "10", "-save", empty], capture_output=True, check=True)
    import h5py  # only here: the file with no membrane is the saved one with phi = -1 everywhere
    with h5py.File(empty, "r+") as f:
        f["phi"][...] = -1.0
    coarse = os.path.join(runs.top, "coarse.h5")
    subprocess.run([runs.vesicle, "energy", "-domain", "24,24", "-cells", "40,40", "-shape0_type", "sphere",
                    "-shape0_center", "0,0", "-shape0_radius", "10", "-save", coarse], capture_output=True, check=True)
    cases = [
        ("zero dt", base + ["-dt", "0"], "-dt: expected a positive time step"),
        ("negative mobility", base + ["-mobility", "-1"], "-mobility: expected a positive mobility"),
        ("zero penalty", base + ["-M1", "0"], "-M1: expected a positive penalty"),
        ("negative penalty", base + ["-M2", "-3"], "-M2: expected a positive penalty"),
        ("unknown constraint", base + ["-constrain", "length"], "-constrain: expected a list of area, volume, centroid"),
        ("centroid by penalty", base + ["-constrain", "area,volume,centroid", "-constraint_method", "augmented"],
         "-constrain centroid: expected -constraint_method projection"),
        ("centroid held already", base + ["-constrain", "area,centroid"], "-constrain centroid: every direction is held by a symmetry plane"),
        ("target without constraint", base + ["-constrain", "volume", "-A0", "100"], "-A0: the area is not constrained"),
        ("negative beta", base + ["-beta", "-1"], "-beta: expected a positive stabilization"),
        ("unknown solver", base + ["-solver", "gmres"], "-solver: expected auto|pfmg|smg|jacobi|fft"),
        ("-init of the wrong grid", ["-domain", "24,24", "-cells", "48,48", "-init", coarse, "-steps", "2"], "-init: '%s' was written on another grid" % coarse),
        ("-init not HDF5", ["-domain", "24,24", "-cells", "48,48", "-init", os.path.join(HERE, "reference", "README.md")], "is not an HDF5 file"),
        ("constraint with no membrane", ["-domain", "24,24", "-cells", "48,48", "-init", empty, "-constrain", "volume"], "-constrain: the initial field has no membrane"),
        ("negative noise", base + ["-noise", "-0.1"], "-noise: expected an amplitude >= 0"),
        ("non-numeric noise", base + ["-noise", "0.1,x"], "-noise: expected comma-separated numbers"),
        ("noise seed", base + ["-noise", "0.1,2.5"], "-noise: expected an integer seed >= 0"),
        ("noise count", base + ["-noise", "0.1,1,2"], "-noise: expected at most 2 comma-separated numbers"),
        ("noise on -init", ["-domain", "24,24", "-cells", "48,48", "-init", coarse, "-noise", "0.1"], "-noise: perturbs a field built from shapes"),
    ]
    for name, args, want in cases:
        out = runs.folder()
        rc, o, err = runs.raw(args + ["-out", out])
        lines = [l for l in err.splitlines() if l.strip()]
        ok = rc != 0 and len(lines) == 1 and want in lines[0] and not os.path.exists(out)
        check(ok, "bad input: %-26s exit %d: %s" % (name, rc, lines[0] if len(lines) == 1 else repr(err[:300])))
    rc, o, err = runs.raw(base + ["-out", exists])
    check(rc != 0 and "exists" in err and os.listdir(exists) == [], "an existing -out folder is refused and left alone: %s" % err.strip())
    out = runs.folder()
    rc, o, err = runs.raw(["-options_file", os.path.join(INPUT, "two_spheres_rz.opts"), "-step", "stabilized", "-constraint_method", "augmented",
                           "-dt", "6", "-progress", "0", "-out", out])
    s = summary(out) if os.path.exists(os.path.join(out, "summary.json")) else {}
    check(rc != 0 and "the field became NaN or Inf" in err and s.get("status") == "diverged" and s.get("E") is None
          and os.path.exists(os.path.join(out, "checkpoint.h5")) and not os.path.exists(os.path.join(out, "final.h5")),
          "a blow-up (dt 6) stops with its message, summary status 'diverged' (E null), the last checkpoint kept, no final.h5: %s"
          % (err.strip().splitlines()[-1][:90] if err.strip() else ""))
    rc, o, err = runs.raw(["-restart", os.path.join(runs.top, "nothing")])
    check(rc != 0 and "not a vesicle run folder" in err, "-restart of a folder that is no run is refused: %s" % err.strip())
    rc, o, err = runs.raw(["-restart", exists, "-restart", os.path.join(runs.top, "nothing")])
    lines = own_lines(err)
    check(rc != 0 and len(lines) == 1 and "-restart: given twice" in lines[0] and os.listdir(exists) == [],
          "bad input: -restart given twice exit %d: %s" % (rc, lines[0] if len(lines) == 1 else repr(err[:300])))
    out = runs.folder()
    rc, o, err = runs.raw(base + ["-solver", "fft", "-out", out], ranks=2)
    lines = own_lines(err)
    want = "vesicle: error: -solver fft: runs on one rank; use pfmg, smg or jacobi with 2 ranks"
    check(rc == 2 and lines == [want] and not os.path.exists(out), "bad input: -solver fft on 2 ranks exit %d: %s" % (rc, lines[0] if len(lines) == 1 else repr(err[:300])))


def ranks(runs, check):
    """Two ranks give the one-rank result, by the user's relax (the linearized step at dt 80): the
    same solver to round-off; the default solver (fft on one rank, pfmg on two) along the path to
    the PCG tolerance."""
    args = SPHERE + ["-m", "0.05", "-constrain", "area,volume", "-steps", "40"]
    one, _ = runs.relax(args + ["-solver", "pfmg"])
    for d in "xy":
        two, _ = runs.relax(args + ["-solver", "pfmg", "-da_processors_" + d, "2"], ranks=2)
        diff = max(abs(two[k] / one[k] - 1) for k in ("E", "E_B", "E_G", "A", "V"))
        # measured 2026-12-21 with the defaults 3.8e-15 and 3.3e-15 (the stabilized step before:
        # 6.2e-15, 8.3e-15): the same iterations, sums in another order; 1e-13 ~ 10x
        check(diff < 1e-13, "ranks: 40 steps (pfmg) on 2 ranks split along %s = 1 rank: max rel. difference %.1e (need < 1e-13)" % (d, diff))
    auto1, _ = runs.relax(args)
    auto2, _ = runs.relax(args + ["-da_processors_y", "2"], ranks=2)
    diff = max(abs(auto2[k] / auto1[k] - 1) for k in ("E", "E_B", "E_G", "A", "V"))
    # measured 2026-12-21 with the defaults 4.1e-11 (the stabilized step before: 1.9e-8, the PCG
    # tolerance along the path)
    check(auto1["solver"] == "fft" and auto2["solver"] == "pfmg" and diff < 1e-7,
          "ranks: default solver %s on 1 rank, %s on 2; after 40 steps max rel. difference %.1e (need < 1e-7: PCG to 1e-4)" % (auto1["solver"], auto2["solver"], diff))


def trajectory_gap(out_a, out_b):
    """Largest relative difference of E, E_aug, A, V over the steps both logs hold."""
    a, b = log(out_a), log(out_b)
    return max(abs(float(y[k]) / float(x[k]) - 1) for x, y in zip(a, b) for k in ("E", "E_aug", "A", "V"))


def fft(runs, check):
    """-solver fft (the direct solve) against PCG-PFMG: every step agrees to the PCG tolerance's
    reach, the steady state to round-off, since the correction form makes it solver-independent
    (measured: trajectories 1e-12, steady states 2e-15 (r-z) and 1e-14 (3D)). The step-by-step
    comparison is of the stabilized step, whose only inexact part is the Helmholtz solve (the
    linearized step's FGMRES to 1e-3 would set the gap instead): that configuration, the earlier
    defaults, is what it tests, so it is named; then the user's defaults (the linearized step at
    dt 80, the FFT pair preconditioning it) land on the same steady state."""
    octant = ["-geometry", "cartesian", "-domain", "10,10,10", "-cells", "20,20,20", "-symmetry", "x,y,z", "-shape0_type", "sphere",
              "-shape0_center", "0,0,0", "-shape0_radius", "6.5", "-every", "0", "-progress", "0"]
    flow = ["-m", "-0.05", "-kG", "0", "-constrain", "area,volume", "-steps", "20000", "-tol", "1e-13"]
    refs = {}
    for name, scene in (("r-z sphere", SPHERE), ("3D octant sphere", octant)):
        base = EARLIER_DEFAULTS + scene + flow + ["-dt", "0.8"]
        refs[name], ref_out = runs.relax(base + ["-solver", "pfmg"])
        ref = refs[name]
        s, out = runs.relax(base + ["-solver", "fft"])
        d = max(abs(s[k] / ref[k] - 1) for k in ("E", "E_B", "A", "V"))
        gap = trajectory_gap(ref_out, out)
        # steady states measured 2.5e-13 to 3.2e-13 (r-z) and 4.5e-13 (3D) in repeated runs: each
        # stops where |dE_aug| / (dt |E_aug|) < 1e-13, the two 0 to 5 steps apart, short of the
        # fixed point along the slow mode by about that much; 5e-12 is about 10x
        check(s["status"] == ref["status"] == "converged" and d < 5e-12 and gap < 1e-7,
              "fft %s: steady state = pfmg's to %.1e (need < 5e-12), %d and %d steps; every step's E, E_aug, A, V to %.1e (need < 1e-7)"
              % (name, d, s["steps"], ref["steps"], gap))
    # the user's linearized step multiplies by the assembled operator and preconditions with the
    # FFT pair (fft) or PCG-PFMG to -solver_tol (pfmg): the same steady state, from its own run
    # with each (measured 2026-12-21: 520 steps each, 1.2e-14 apart; E moves 8e-12 relative a
    # step there, so 1e-10 allows stops ~12 steps apart). Against the stabilized step's steady
    # state above it would be 4.8e-8: the earlier -rtol 1e-3 leaves that one short along the slow
    # mode (relax_steady)
    a, _ = runs.relax(SPHERE + flow + ["-solver", "fft"])
    b, _ = runs.relax(SPHERE + flow + ["-solver", "pfmg"])
    d = max(abs(a[k] / b[k] - 1) for k in ("E", "E_B", "A", "V"))
    check(a["status"] == b["status"] == "converged" and d < 1e-10,
          "fft r-z sphere, the defaults (%s, %s, dt %g): steady state = pfmg's to %.1e (need < 1e-10), %d and %d steps"
          % (a["step"], a["constraint_method"], a["dt"], d, a["steps"], b["steps"]))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("vesicle")
    ap.add_argument("what", choices=["physics", "steady", "anderson", "restart", "multigrid", "validation", "bad-input", "ranks", "fft", "torus", "defaults"])
    ap.add_argument("--mpiexec", default="mpiexec --allow-run-as-root --oversubscribe -n")
    a = ap.parse_args()
    check, runs = Checks(), Runs(a.vesicle, shlex.split(a.mpiexec))
    try:
        {"defaults": defaults, "physics": physics, "steady": steady, "anderson": anderson, "restart": restart, "multigrid": multigrid, "validation": validation,
         "bad-input": bad_input, "ranks": ranks, "fft": fft, "torus": torus}[a.what](runs, check)
    finally:
        runs.close()
    check.finish()


if __name__ == "__main__":
    main()
