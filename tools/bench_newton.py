#!/usr/bin/python3
"""Benchmark of `vesicle relax -step newton` against the gradient-flow steps on the prolate capsule.

The issue-12 scene (L = 1.753 R, k_G = 0, both constraints, h = eps/2, the half box with the z = 0
plane, 8 eps of margin beyond the relaxed shape) at R = 10, 20, 40 and 80: Newton iterations or steps and wall time to a
residual 1e-8 of its first (-rtol 1e-8; -tol 1 and -etol 0, so that the residual alone decides).
Rows: Newton with its defaults (-newton_pc factored); with the Helmholtz pair (-newton_pc helmholtz,
the default before); with the pair, the linear update and the residual's merit (the defaults before
-newton_update profile and -newton_merit energy); with the pair and -newton_deflate 4; from the solved
R/2 capsule (the default run's) scaled up (tools/rescale_field.py,
the targets A0, V0 of the R capsule's own start: the same fixed point); the linearized step (dt 80)
and the stabilized one with Anderson mixing (dt 1.6, depth 8), each capped at a number of steps
that keeps the run in minutes (CAPS). Then the validation pair (input/two_spheres_rz.opts), and
E_B against lambda = 1/R at the sharp capsule's reduced volume (V0 set from A0: rows FIXED_V, each
from the R/2 one scaled up) with the fit E_B = E_0 + a lambda + b lambda^2.
Run from the repository root: /usr/bin/python3 tools/bench_newton.py [--quick] [--out FILE.csv]
(--quick: R = 10 and 20 only, smaller caps)
"""
import math
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

from benchlib import ROOT, finish, load_summary, machine, markdown, parse_args

STOP = ["-rtol", "1e-8", "-tol", "1", "-etol", "0", "-every", "0", "-progress", "0", "-checkpoint_every", "100000"]
FROM_HALF = "newton from R/2"
PAIR_PC = "newton -newton_pc helmholtz"
LINEAR = "newton -newton_pc helmholtz -newton_update linear -newton_merit residual"
DEFLATE = "newton -newton_pc helmholtz -newton_deflate 4"
FIXED_V = "newton, v = 0.9005, from R/2"
# The sharp capsule's reduced volume: a cylinder of length 1.753 R between two hemispheres,
# v = V / (4 pi / 3 (A / 4 pi)^(3/2)) = (4/3 + 1.753) / ((4/3) (1 + 1.753 / 2)^(3/2)). The capsule
# drawn as a phase field has v = 0.924, 0.906, 0.902 at R = 10, 20, 40 (its diffuse A and V), so
# E_B against 1/R is measured with V0 set to this v at the capsule's own A0.
V_SHARP = (4 / 3 + 1.753) / (4 / 3 * (1 + 1.753 / 2) ** 1.5)
METHODS = {
    "newton": ["-step", "newton"],
    PAIR_PC: ["-step", "newton", "-newton_pc", "helmholtz"],
    LINEAR: ["-step", "newton", "-newton_pc", "helmholtz", "-newton_update", "linear", "-newton_merit", "residual"],
    DEFLATE: ["-step", "newton", "-newton_pc", "helmholtz", "-newton_deflate", "4"],
    FROM_HALF: ["-step", "newton"],
    FIXED_V: ["-step", "newton"],
    "linearized dt 80": ["-step", "linearized", "-dt", "80"],
    "stabilized+Anderson(8) dt 1.6": ["-step", "stabilized", "-dt", "1.6", "-anderson", "8"],
}
# step caps per method and R: (full, quick); None: not run. Chosen so that the bench takes about
# 30 minutes on 2 idle cores (one R = 80 Newton iteration costs about 3.5 s with the pair, 5 s
# factored): the gradient-flow steps at R = 40 and the pair from the R = 80 capsule (the old
# solver's reference) are capped far from convergence.
CAPS = {
    "newton": {10: (400, 400), 20: (400, 400), 40: (400, None), 80: (200, None)},
    PAIR_PC: {10: (400, 400), 20: (400, 400), 40: (400, None), 80: (100, None)},
    LINEAR: {10: (400, 400), 20: (400, 400), 40: (None, None), 80: (None, None)},
    DEFLATE: {10: (400, 400), 20: (400, 400), 40: (None, None), 80: (None, None)},
    FROM_HALF: {10: (None, None), 20: (400, 400), 40: (400, None), 80: (400, None)},
    FIXED_V: {10: (400, 400), 20: (400, 400), 40: (400, None), 80: (100, None)},
    "linearized dt 80": {10: (20000, 3000), 20: (1000, 500), 40: (200, None), 80: (None, None)},
    "stabilized+Anderson(8) dt 1.6": {10: (20000, 20000), 20: (60000, 5000), 40: (10000, None), 80: (None, None)},
}
PAIR = ["-options_file", str(ROOT / "input" / "two_spheres_rz.opts")]


def capsule(R):
    """The scene's keys at radius R (tests/check_newton.py's boxes)."""
    Lr, Lz = R + 8, -(-(196 * R + 800) // 100)
    return ["-domain", f"{Lr},{Lz}", "-cells", f"{2 * Lr},{2 * Lz}", "-symmetry", "z", "-shape0_type", "capsule",
            "-shape0_center", "0,0", "-shape0_radius", str(R), "-shape0_length", f"{round(1.753 * R, 4):g}", "-kG", "0"]


def from_half(tmp, R, finals, targets):
    """The keys of the R capsule's grid started from the solved R/2 capsule (finals[R // 2]),
    scaled up, with the targets (A0, V0); the scaling's time is returned with them."""
    keys = capsule(R)
    domain, cells = keys[keys.index("-domain") + 1], keys[keys.index("-cells") + 1]
    init = tmp / f"R{R}_from_half_{len(list(tmp.glob('*.h5')))}.h5"
    t0 = time.perf_counter()
    subprocess.run(["/usr/bin/python3", str(ROOT / "tools" / "rescale_field.py"), str(finals[R // 2]), str(init), "--scale", "2",
                    "--cells", cells, "--domain", domain], check=True, capture_output=True)
    A0, V0 = targets
    return (["-domain", domain, "-cells", cells, "-symmetry", "z", "-init", str(init), "-A0", repr(A0), "-V0", repr(V0), "-kG", "0"],
            time.perf_counter() - t0)


def run(binary, tmp, name, scene, method, steps, keep=None):
    """One run; returns a row (dict) from its summary and the first and last residual of its log.
    keep: a path to copy the final field to."""
    out = tmp / name
    cmd = [str(binary), "relax", *scene, *METHODS[method], *STOP, "-steps", str(steps), "-out", str(out)]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0 and not (out / "summary.json").exists():
        sys.exit(f"bench_newton: `{' '.join(cmd)}` failed: {proc.stderr.strip()}")
    s = load_summary(out / "summary.json")
    lines = (out / "log.csv").read_text().splitlines()
    col = lines[0].split(",").index("residual")
    res0 = float(lines[1].split(",")[col])
    if keep and (out / "final.h5").exists():
        shutil.copy2(out / "final.h5", keep)
    shutil.rmtree(out)
    return {"scene": name.split("_")[0], "cells": math.prod(s["cells"]), "method": method, "status": s["status"], "steps": s["steps"],
            "wall_s": s["wall_s"], "process_s": wall, "res_ratio": s["residual"] / res0, "E": s["E"], "E_B": s["E_B"], "v": s["v"],
            "A0": s["A0"], "V0": s["V0"], "krylov_per_step": s["solver_its_per_step"], "command": " ".join(cmd[1:-2])}


def capsules(binary, tmp, radii, quick):
    rows, finals, finals_v, targets = [], {}, {}, {}
    for R in radii:
        for method in METHODS:
            cap = CAPS[method][R][1 if quick else 0]
            half = finals_v if method == FIXED_V else finals
            if not cap or (method == FROM_HALF or (method == FIXED_V and R > 10)) and R // 2 not in half:
                continue
            extra, A0 = 0.0, targets.get(R, (0, 0))[0]
            if method == FROM_HALF:
                scene, extra = from_half(tmp, R, finals, targets[R])
            elif method == FIXED_V and R > 10:
                scene, extra = from_half(tmp, R, finals_v, (A0, V_SHARP * 4 / 3 * math.pi * (A0 / (4 * math.pi)) ** 1.5))
            elif method == FIXED_V:
                scene = capsule(R) + ["-V0", repr(V_SHARP * 4 / 3 * math.pi * (A0 / (4 * math.pi)) ** 1.5)]
            else:
                scene = capsule(R)
            keep = tmp / f"R{R}_{len(rows)}_final.h5" if method in ("newton", FIXED_V) else None
            r = run(binary, tmp, f"R{R}_{len(rows)}", scene, method, cap, keep)
            r["R"], r["scale_s"] = R, extra
            rows.append(r)
            if method == "newton":
                targets[R] = (r["A0"], r["V0"])
            if method in ("newton", FIXED_V) and r["status"] == "converged":
                (finals if method == "newton" else finals_v)[R] = keep
            print(f"R = {R} {method}: {r['status']} after {r['steps']} steps, {r['wall_s']:.1f} s", file=sys.stderr, flush=True)
    return rows


def steady_rows(rows):
    """Per R the converged capsule at the sharp reduced volume (FIXED_V)."""
    best = {}
    for r in rows:
        if isinstance(r["R"], int) and r["method"] == FIXED_V and r["status"] == "converged":
            best.setdefault(r["R"], r)
    return [best[R] for R in sorted(best)]


def fit(rows):
    """E_B = E_0 + a lambda + b lambda^2 through the converged capsules (least squares)."""
    pts = [(1 / r["R"], r["E_B"]) for r in steady_rows(rows)]
    if len(pts) < 3:
        return None
    import numpy as np
    lam, e = np.array(pts).T
    b, a, e0 = np.polyfit(lam, e, 2)
    return e0, a, b, float(np.max(np.abs(np.polyval([b, a, e0], lam) - e)))


def main():
    args = parse_args(__doc__, "bench_newton", "R = 10 and 20 only, smaller caps")
    start = time.perf_counter()
    radii = [10, 20] if args.quick else [10, 20, 40, 80]
    print(machine() + "\n")
    with tempfile.TemporaryDirectory(prefix="bench_newton_") as tmpdir:
        tmp = pathlib.Path(tmpdir)
        binary = shutil.copy2(args.binary, tmp / "vesicle")  # immune to a concurrent relink
        rows = capsules(binary, tmp, radii, args.quick)
        for i, method in enumerate(("newton", PAIR_PC, DEFLATE)):
            r = run(binary, tmp, f"pair_{i}", PAIR, method, 400)
            r["R"], r["scale_s"] = "pair", 0.0
            rows.append(r)
            print(f"pair {method}: {r['status']} after {r['steps']} steps, {r['wall_s']:.1f} s", file=sys.stderr, flush=True)
    markdown(["R (eps)", "cells", "method", "steps (Newton: iterations)", "status", "wall [s]", "residual / first",
              "Krylov or solver its / step", "E_B"],
             [[r["R"], r["cells"], r["method"], r["steps"], r["status"],
               f"{r['wall_s']:.1f}" + (f" (+{r['scale_s']:.1f} scaling)" if r["scale_s"] else ""), f"{r['res_ratio']:.1e}",
               f"{r['krylov_per_step']:.0f}", f"{r['E_B']:.10f}"] for r in rows])
    f = fit(rows)
    print(f"\nE_B of the capsule against lambda = eps/R at the sharp capsule's reduced volume v = {V_SHARP:.6f} (rows '{FIXED_V}'; v as measured):\n")
    markdown(["R (eps)", "lambda", "v", "E_B / (8 pi k)", "from"] + (["fit - E_B"] if f else []),
             [[r["R"], f"{1 / r['R']:.4f}", f"{r['v']:.6f}", f"{r['E_B']:.10f}", r["method"]]
              + ([f"{f[0] + f[1] / r['R'] + f[2] / r['R'] ** 2 - r['E_B']:.1e}"] if f else []) for r in steady_rows(rows)])
    if f:
        print(f"\nfit E_B = E_0 + a lambda + b lambda^2: E_0 = {f[0]:.6f}, a = {f[1]:.4f}, b = {f[2]:.4f} "
              f"(largest misfit {f[3]:.1e}); E_0: the sharp-interface limit at that reduced volume")
    print("\ncommands (each with -steps CAP -out DIR; 'from R/2' runs on tools/rescale_field.py's output):\n")
    for r in rows:
        print(f"    vesicle {r['command']}")
    finish(args, rows, start)


if __name__ == "__main__":
    main()
