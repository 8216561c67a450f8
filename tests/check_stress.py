#!/usr/bin/python3
"""Stability stress tests of `vesicle relax`: the fast subset for CI (tools/stress.py is the sweep).

usage: check_stress.py VESICLE [--mpiexec "CMD -n"] [--only NAME ...]
Every case is a short run that must either run its steps with finite energies and E_aug not
rising beyond the case's stated tolerance, or stop with the clean NaN message (non-zero exit, one
error line naming the step, summary.json status "diverged", checkpoint.h5 kept); no run may hang
(each has a timeout). Each check prints one line (ok/FAIL) with its measured figure; the run ends
with 'N passed, N failed'. The figures quoted below were measured on the 2-core development
machine (c4, h = 1/2 unless said otherwise); the whole script takes 50 s there (90 s while
other jobs share the 2 cores).

Why E_aug may rise at all: the step follows R_h, which is the gradient of E_h only to O(h^4)
(tests/test_model.c: a 1.2e-2 relative gap at h = 1/2 for a sphere on the axis). Near a steady
state the gap dominates and E_aug creeps up slowly at a constant rate per unit time, whatever dt
(k_G = -1.9: 5.4e-4 |E| in 500 steps at dt 1, 6.2e-4 in 1000 steps at dt 0.5); the creep
shrinks about 300 times from h = 1/2 to 1/4, like the gap squared. Cases with k_G or m != 0 at
h = 1/2 (and eps = h in 3D) therefore have a creep tolerance above their measured creep; the
others must be monotone to round-off (CLIMB_ROUNDOFF).

Which configuration: every new relax run here starts from the earlier defaults (tests/checks.py
EARLIER_DEFAULTS: the stabilized step, the augmented Lagrangian, dt 1), its own options after
them. That configuration is what these cases test: the stabilized step's energy stability, whose
creep per step at dt 1 (and the stable limit near dt 6) the tolerances above were measured for,
as tools/stress.py sweeps it. The user's linearized step at dt 80 is not stress-tested here
(tests/README.md, "Which configuration a check runs").
"""
import argparse
import json
import math
import os
import shlex
import shutil
import subprocess
import tempfile
import time

from checks import EARLIER_DEFAULTS, Checks
from check_relax import INPUT, SPHERE, log, summary

TIMEOUT = 120          # s per run: every run here takes under 15 s; a hang is a failure
CLIMB_ROUNDOFF = 1e-9  # monotone: the smooth k_G = 0 sphere's largest climb is 1.2e-10
DIVERGED = "the field became NaN or Inf"


class Runs:
    """vesicle runs in fresh folders under one temporary directory, each with a timeout."""

    def __init__(self, vesicle, mpi):
        self.vesicle, self.mpi, self.top, self.n = vesicle, mpi, tempfile.mkdtemp(prefix="vesicle-stress-"), 0

    def folder(self):
        self.n += 1
        return os.path.join(self.top, "run%d" % self.n)

    def raw(self, cmd_args, ranks=None):
        """(exit code or None on timeout, stdout, stderr, seconds)."""
        if cmd_args[0] == "relax" and "-out" in cmd_args and "-restart" not in cmd_args:
            cmd_args = ["relax"] + EARLIER_DEFAULTS + cmd_args[1:]  # a restart reads its own run.opts
        cmd = (self.mpi + [str(ranks)] if ranks else []) + [self.vesicle] + cmd_args
        t0 = time.time()
        try:
            p = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT)
            return p.returncode, p.stdout, p.stderr, time.time() - t0
        except subprocess.TimeoutExpired as e:
            return None, "", "timeout after %d s: %s" % (TIMEOUT, e.stderr or ""), time.time() - t0

    def relax(self, args, out=None):
        """Run relax; (exit code, stderr, summary or {}, log rows as floats, folder)."""
        out = out or self.folder()
        rc, _, err, _ = self.raw(["relax"] + args + ["-out", out])
        s = summary(out) if os.path.exists(os.path.join(out, "summary.json")) else {}
        rows = [{k: float(v) for k, v in r.items()} for r in log(out)] if os.path.exists(os.path.join(out, "log.csv")) else []
        return rc, err, s, rows, out

    def energy(self, args, ranks=None):
        rc, out, err, _ = self.raw(["energy"] + args + ["-json"], ranks)
        if rc != 0:
            raise RuntimeError("vesicle energy failed (%s): %s" % (rc, err.strip()[-300:]))
        return json.loads(out)

    def close(self):
        shutil.rmtree(self.top, ignore_errors=True)


def scale(rows):
    """The energy scale E_B + |E_G| of the last row: |E_aug| itself is near 0 at k_G = -1.9."""
    return abs(rows[-1]["E_B"]) + abs(rows[-1]["E_G"])


def climb(rows, skip):
    """Largest rise of E_aug above its running minimum from step skip on, over the energy scale."""
    lo, worst = math.inf, 0.0
    for r in rows:
        if r["step"] >= skip:
            lo = min(lo, r["E_aug"])
            worst = max(worst, r["E_aug"] - lo)
    return worst / scale(rows)


def finite(rows):
    return bool(rows) and all(math.isfinite(r[k]) for r in rows for k in ("E", "E_aug", "E_B", "E_G", "A", "V"))


def num(x):
    return math.nan if x is None else x


def last_line(err):
    lines = [l for l in err.splitlines() if l.strip()]
    return lines[-1][:140] if lines else ""


def run_ok(runs, check, name, args, steps, skip, tol, extra=None):
    """A run that must finish its steps (or converge) with finite energies and a bounded climb."""
    rc, err, s, rows, out = runs.relax(args + ["-steps", str(steps), "-tol", "0"])
    ok = rc == 0 and s.get("status") in ("steps", "converged") and finite(rows)
    c = climb(rows, skip) if ok else math.nan
    check(ok and c < tol, "%-24s %s after %d steps, E_B %.6f, E_G %.6f, E_aug climb after step %d %.1e of E_B + |E_G| (need < %.0e)%s"
          % (name, s.get("status", "rc %s" % rc), s.get("steps", -1), num(s.get("E_B")), num(s.get("E_G")), skip, c, tol,
             "" if ok else ": " + last_line(err)))
    if extra and ok:
        extra(s, rows, out)
    return s, rows


def stops_cleanly(runs, check, name, args):
    """A run beyond the stable dt: the NaN stop, its one line, the summary and the checkpoint."""
    rc, err, s, rows, out = runs.relax(args)
    errors = [l for l in err.splitlines() if l.startswith("vesicle: error:")]
    ok = (rc not in (0, None) and len(errors) == 1 and DIVERGED in errors[0] and "step %d:" % (len(rows) - 1) in errors[0]
          and s.get("status") == "diverged" and os.path.exists(os.path.join(out, "checkpoint.h5")) and not os.path.exists(os.path.join(out, "final.h5")))
    check(ok, "%-24s exit %s, %d error line(s), status %s, checkpoint kept %s: %s"
          % (name, rc, len(errors), s.get("status"), os.path.exists(os.path.join(out, "checkpoint.h5")), errors[0][:120] if errors else last_line(err)))
    return out


def noise_cases(runs, check):
    """-noise: the same field on any rank count, not re-applied on a restart, and healed."""
    rz = SPHERE[:12]  # the grid and the sphere of SPHERE, without the relax-only keys
    d3 = ["-geometry", "cartesian", "-domain", "12,12,12", "-cells", "12,12,12", "-symmetry", "x,y,z",
          "-shape0_type", "sphere", "-shape0_center", "0,0,0", "-shape0_radius", "8"]
    clean = runs.energy(rz)
    one = runs.energy(rz + ["-noise", "0.1,7"])
    other = runs.energy(rz + ["-noise", "0.1,8"])
    check(one["E_B"] > 100 * clean["E_B"] and abs(other["E_B"] / one["E_B"] - 1) > 1e-4,
          "noise: applied (E_B %.4g, noise-free %.4g) and seeded (seed 8 vs 7: E_B differs by %.1e relative, need > 1e-4)"
          % (one["E_B"], clean["E_B"], abs(other["E_B"] / one["E_B"] - 1)))
    uniform(runs, check, rz)
    # measured 2.0e-15, 2.2e-15, 8.9e-16 (2026-12-16; 2.4e-15 before): the round-off of the sums
    # in another order; 2e-14 is about 10x the largest
    for label, base, split in (("r-z split r", rz, "x"), ("r-z split z", rz, "y"), ("3D split z", d3, "z")):
        a = runs.energy(base + ["-noise", "0.1,7"])
        b = runs.energy(base + ["-noise", "0.1,7", "-da_processors_" + split, "2"], ranks=2)
        d = max(abs(b[k] / a[k] - 1) for k in ("E_B", "E_G", "A", "V"))
        check(d < 2e-14, "noise: %-12s 2 ranks = 1 rank: max rel. difference of E_B, E_G, A, V %.1e (need < 2e-14)" % (label, d))
    # a restart reads -noise back from run.opts but must continue the checkpoint, not perturb it
    args = SPHERE + ["-noise", "0.1", "-constrain", "volume", "-checkpoint_every", "10"]
    _, _, full, _, _ = runs.relax(args + ["-steps", "60"])
    part = runs.folder()
    runs.relax(args + ["-steps", "30"], out=part)
    rc, _, err, _ = runs.raw(["relax", "-restart", part, "-steps", "60"])
    s = summary(part)
    d = max(abs(s[k] / full[k] - 1) for k in ("E", "E_aug", "A", "V"))
    # measured 1.8e-15, and 2.3e-15, 1.6e-15, 2.2e-15 in three repeats: each process times its own
    # FFTW_MEASURE plans, which moves the round-off; re-applied noise would put E_B back near 4e3
    check(rc == 0 and d < 2e-14, "noise: 30 steps + restart to 60 = 60 steps (noise not re-applied): max rel. difference %.1e (need < 2e-14)" % d)
    # Healing. The noise excites the l = 2 shape mode of the sphere, whose bending relaxation
    # time is ~10^4 steps at R = 10 (it goes as R^4): at 1500 steps the noisy run is 5.3e-7
    # (volume) and 4.0e-7 (area and volume, projection) above the noise-free steady state and
    # still falling (3.1e-8 and 2.0e-8 at 6000 steps); E_aug falls at every step after the 5th,
    # and the volume is on target to 1.6e-10 (projection: 1.1e-15). With both constraints by
    # the augmented Lagrangian E_aug climbs 12 % while the area multiplier catches up (see
    # tools/stress.py). The targets are the noise-free field's: the noisy one's A is 2.6 times
    # larger (the noise's gradients).
    shape = runs.energy(SPHERE[:14])
    A0, V0 = repr(shape["A"]), repr(shape["V"])
    clean = SPHERE + ["-kG", "0", "-m", "0", "-dt", "0.8", "-tol", "1e-13"]
    for label, cons in (("volume", ["-constrain", "volume", "-V0", V0]),
                        ("area,volume projection", ["-constrain", "area,volume", "-A0", A0, "-V0", V0, "-constraint_method", "projection"])):
        rc, err, ref, _, _ = runs.relax(clean + cons + ["-steps", "5000"])
        if rc != 0 or ref.get("status") != "converged":
            check(False, "noise: noise-free reference (%s) did not converge: %s" % (label, last_line(err)))
            continue
        s, rows = run_ok(runs, check, "noise 0.1 " + label, clean + ["-noise", "0.1"] + cons, 1500, 5, CLIMB_ROUNDOFF)
        if rows:
            gap = s["E"] / ref["E"] - 1
            dc = max(abs(s["dV_rel"]), abs(s["dA_rel"]))
            check(0 <= gap < 1e-6 and dc < 1e-8 and rows[0]["E_B"] > 1000 * ref["E_B"],
                  "noise 0.1 %s: heals from E_B %.0f to %.4e above the noise-free steady E = %.10f (need < 1e-6), constraint error %.1e (need < 1e-8)"
                  % (label, rows[0]["E_B"], gap, ref["E"], dc))


def uniform(runs, check, shape):
    """The saved perturbation is uniform in [-a, a]: bounds, mean, spread, neighbour correlation."""
    try:
        import h5py  # only here and in bulk(), as in check_relax.py's bad-input case
    except ImportError:
        check(False, "noise: the distribution check reads fields with h5py (python3-h5py), which is missing")
        return
    files = [os.path.join(runs.top, name) for name in ("clean.h5", "noisy.h5")]
    runs.raw(["energy"] + shape + ["-save", files[0]])
    runs.raw(["energy"] + shape + ["-noise", "0.1,3", "-save", files[1]])
    with h5py.File(files[0], "r") as f0, h5py.File(files[1], "r") as f1:
        d = [float(x) for x in (f1["phi"][...] - f0["phi"][...]).ravel()]
    n = len(d)
    mean = sum(d) / n
    std = math.sqrt(sum((x - mean) ** 2 for x in d) / n)
    corr = sum((a - mean) * (b - mean) for a, b in zip(d, d[1:])) / ((n - 1) * std * std)
    # a uniform law on [-0.1, 0.1]: std 0.1/sqrt(3) = 0.0577, and the mean and the correlation of
    # neighbours within 4 standard errors of 0 (0.0577 * 4/sqrt(n), 4/sqrt(n)); 2304 cells
    ok = -0.1 <= min(d) and max(d) <= 0.1 and abs(mean) < 4 * 0.0577 / math.sqrt(n) and abs(std / 0.0577 - 1) < 0.05 and abs(corr) < 4 / math.sqrt(n)
    check(ok, "noise: a = 0.1 is uniform: range [%.4f, %.4f], mean %.1e, std %.4f (0.0577), neighbour correlation %.3f, %d cells"
          % (min(d), max(d), mean, std, corr, n))


def geometry_cases(runs, check):
    """Shapes touching the axis and a wall, and a vesicle cut by a wall that is no symmetry plane."""
    wall = SPHERE[:4] + SPHERE[6:]  # SPHERE without its -symmetry z: the wall at z = 0 cuts it
    # k_G = -1 at h = 1/2: the creep, 3.4e-7 measured in both
    half, _ = run_ok(runs, check, "sphere on axis + wall", wall, 500, 20, 1e-6)
    whole, _ = run_ok(runs, check, "same, -symmetry z", SPHERE, 500, 20, 1e-6)
    if half and whole:
        d = abs(2 * half["E_B"] / whole["E_B"] - 1)
        # measured 4.4e-16 (in 4 repeats); 2e-14: two processes, whose FFTW_MEASURE plans may
        # differ, and identical 500-step runs measured up to 1.8e-15 apart
        check(d < 2e-14, "sphere cut by the wall at its centre = half the symmetric one: 2 E_B / E_B(symmetry) - 1 = %.1e (need < 2e-14)" % d)
    # the mirror image across z = 24 overlaps the sphere: one fused vesicle through the wall;
    # monotone (measured 0 increases in 500 steps)
    cut = SPHERE[:4] + ["-shape0_type", "sphere", "-shape0_center", "0,18", "-shape0_radius", "10"] + SPHERE[12:]
    run_ok(runs, check, "r-z cut by z = Lz wall", cut, 500, 20, CLIMB_ROUNDOFF)
    cut3 = ["-geometry", "cartesian", "-domain", "12,12,12", "-cells", "12,12,12", "-symmetry", "x,y", "-shape0_type", "sphere",
            "-shape0_center", "0,0,9", "-shape0_radius", "8", "-every", "0", "-progress", "0"]
    run_ok(runs, check, "3D cut by z = Lz wall", cut3, 300, 20, CLIMB_ROUNDOFF)  # measured 0 increases


def parameter_cases(runs, check):
    """Extreme but legal parameters; the creep tolerances are about 3 times the measured creep."""
    # measured climbs after step 20 (of E_B + |E_G|): 1.2e-6, 2.5e-10, 2.0e-7, 1.9e-7
    for name, extra, tol in (("k_G = -1.9 k", ["-kG", "-1.9"], 4e-6), ("k_G = -0.05 k", ["-kG", "-0.05"], CLIMB_ROUNDOFF),
                             ("m R = +2", ["-m", "0.2"], 6e-7), ("m R = -2", ["-m", "-0.2"], 6e-7)):
        run_ok(runs, check, name, SPHERE + extra, 500, 20, tol)
    # eps = h in 3D: the gap is largest (README: two_spheres_3d rises 3e-7 per step); 2.3e-5 measured
    # (the same octant at eps = 2h, 24^3: 7e-8)
    d3 = ["-geometry", "cartesian", "-domain", "12,12,12", "-cells", "12,12,12", "-symmetry", "x,y,z", "-shape0_type", "sphere",
          "-shape0_center", "0,0,0", "-shape0_radius", "8", "-every", "0", "-progress", "0"]
    run_ok(runs, check, "3D eps = h", d3, 300, 20, 7e-5)


def dt_cases(runs, check):
    """dt beyond the stable limit stops cleanly (two_spheres_rz at dt 6.4: NaN at step 18), and
    the kept checkpoint continues at a stable dt."""
    out = stops_cleanly(runs, check, "dt 6.4 stabilized", ["-options_file", os.path.join(INPUT, "two_spheres_rz.opts"), "-step", "stabilized", "-constraint_method", "augmented", "-dt", "6.4",
                                                         "-steps", "300", "-every", "0", "-progress", "0"])
    rc, _, err, _ = runs.raw(["relax", "-restart", out, "-dt", "0.8", "-steps", "50"])
    s = summary(out)
    check(rc == 0 and s["status"] == "steps" and s["steps"] == 50 and s["energy_increases"] == 0,
          "the diverged run restarts from its checkpoint at dt 0.8: %s after %s steps, energy increases %s" % (s["status"], s["steps"], s["energy_increases"]))


def long_run(runs, check):
    """10^4 steps of a small r-z sphere (R = 8, k_G = -1) with both constraints: A and V stay on
    target (measured 4.9e-11), the bulk does not grow, and the gap creep stays bounded (5.7e-6
    measured, at a nearly constant rate while the residual falls 3 times per 5000 steps; at
    10^5 steps it stops at 7.0e-6 as the residual reaches 1.8e-13, tools/stress.py)."""
    n = 10000
    args = ["-domain", "16,16", "-cells", "32,32", "-symmetry", "z", "-shape0_type", "sphere", "-shape0_center", "0,0",
            "-shape0_radius", "8", "-every", str(n // 2), "-progress", "0", "-tol", "0", "-steps", str(n)]
    rc, err, s, rows, out = runs.relax(args)
    if rc != 0 or len(rows) != n + 1 or not finite(rows):
        check(False, "long run: %s, %d log rows: %s" % (s.get("status", rc), len(rows), last_line(err)))
        return
    A0, V0 = s["A0"], s["V0"]
    drift = max(max(abs(r["A"] / A0 - 1), abs(r["V"] / V0 - 1)) for r in rows[1000:])
    # measured 4.9e-11; 5e-10 is 10x (under 1e-8 a drift 200 times the measured one would pass)
    check(drift < 5e-10, "long run: max |A/A0 - 1|, |V/V0 - 1| over steps 1000-%d: %.1e (need < 5e-10)" % (n, drift))
    mid, end = rows[n // 2], rows[n]
    creep = climb(rows, 100)
    check(creep < 2e-5 and end["residual"] < mid["residual"],
          "long run: E_aug creep after step 100 %.1e of E_B + |E_G| (need < 2e-5), residual %.2e at %d -> %.2e at %d (need falling)"
          % (creep, mid["residual"], n // 2, end["residual"], n))
    bulk(check, out, n)


def bulk(check, out, n):
    """max |phi| - 1 and the far field's deviation from +-1 must not grow from the middle to the end."""
    try:
        import h5py  # only here, as in check_relax.py's bad-input case: tools/setup.sh installs it
    except ImportError:
        check(False, "long run: the bulk check reads the snapshots with h5py (python3-h5py), which is missing")
        return
    R, L, N = 8.0, 16.0, 32
    h = L / N
    figs = []
    for step in (n // 2, n):
        with h5py.File(os.path.join(out, "snap_%06d.h5" % step), "r") as f:
            phi = f["phi"][...]
        over, far = 0.0, 0.0
        for k in range(N):
            for i in range(N):
                p = float(phi[k, i])
                over = max(over, abs(p) - 1)
                if abs(math.hypot((i + 0.5) * h, (k + 0.5) * h) - R) > 6:  # cells more than 6 eps off the interface
                    far = max(far, abs(abs(p) - 1))
        figs.append((over, far))
    (o1, f1), (o2, f2) = figs
    # measured: overshoot 6.0995e-4 -> 6.1013e-4, far field 9.077e-4 -> 9.100e-4 (+0.25 %: the
    # bulk offset set by the pressure follows the slow creep; unstable noise would grow by decades)
    check(o2 <= 1.01 * o1 + 1e-12 and f2 <= 1.01 * f1 + 1e-12 and max(o2, f2) < 1e-2,
          "long run: max |phi| - 1 %.4e -> %.4e, far-field |phi| - 1 deviation %.4e -> %.4e from step %d to %d (need growth < 1 %%, both < 1e-2)"
          % (o1, o2, f1, f2, n // 2, n))


CASES = {"noise": noise_cases, "geometry": geometry_cases, "parameters": parameter_cases, "dt": dt_cases, "long": long_run}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("vesicle")
    ap.add_argument("--mpiexec", default="mpiexec --allow-run-as-root --oversubscribe -n")
    ap.add_argument("--only", nargs="+", choices=list(CASES), help="run only these groups")
    a = ap.parse_args()
    check, runs = Checks(), Runs(a.vesicle, shlex.split(a.mpiexec))
    t0 = time.time()
    try:
        for name in a.only or CASES:
            t = time.time()
            CASES[name](runs, check)
            print("     (%s: %.1f s)" % (name, time.time() - t), flush=True)
    finally:
        runs.close()
    print("     total %.1f s" % (time.time() - t0))
    check.finish()


if __name__ == "__main__":
    main()
