#!/usr/bin/python3
"""Benchmark of `vesicle relax -step newton` against the gradient-flow steps on the prolate capsule.

The issue-12 scene (L = 1.753 R, k_G = 0, both constraints, h = eps/2, the half box with the z = 0
plane, 8 eps of margin) at R = 10, 20, 40 (and 80 with --r80): steps or Newton iterations and wall
time to a residual 1e-8 of its first (-rtol 1e-8; -tol 1 and -etol 0, so that the residual alone
decides), Newton beside the linearized step (dt 80) and the stabilized one with Anderson mixing
(dt 1.6, depth 8), each capped at a number of steps that keeps the run in minutes.
Run from the repository root: /usr/bin/python3 tools/bench_newton.py [--quick] [--r80] [--out FILE.csv]
"""
import math
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

from benchlib import finish, load_summary, machine, markdown, parse_args

STOP = ["-rtol", "1e-8", "-tol", "1", "-etol", "0", "-every", "0", "-progress", "0", "-checkpoint_every", "100000"]
METHODS = {
    "newton": ["-step", "newton"],
    "linearized dt 80": ["-step", "linearized", "-dt", "80"],
    "stabilized+Anderson(8) dt 1.6": ["-step", "stabilized", "-dt", "1.6", "-anderson", "8"],
}
# step caps per method and R: (full, quick); None: not run
CAPS = {
    "newton": {10: (400, 400), 20: (400, 400), 40: (400, None), 80: (800, None)},
    "linearized dt 80": {10: (20000, 3000), 20: (3000, 500), 40: (1000, None), 80: (None, None)},
    "stabilized+Anderson(8) dt 1.6": {10: (20000, 20000), 20: (60000, 5000), 40: (60000, None), 80: (None, None)},
}


def capsule(R):
    """The scene's keys at radius R (tests/check_newton.py's boxes)."""
    Lr, Lz = R + 8, math.ceil(1.8765 * R + 8)
    return ["-domain", f"{Lr},{Lz}", "-cells", f"{2 * Lr},{2 * Lz}", "-symmetry", "z", "-shape0_type", "capsule",
            "-shape0_center", "0,0", "-shape0_radius", str(R), "-shape0_length", f"{round(1.753 * R, 4):g}", "-kG", "0"]


def run(binary, tmp, R, method, steps):
    """One run; returns a row (dict) from its summary and the first and last residual of its log."""
    out = tmp / f"R{R}_{method.split()[0]}"
    cmd = [str(binary), "relax", *capsule(R), *METHODS[method], *STOP, "-steps", str(steps), "-out", str(out)]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0 and not (out / "summary.json").exists():
        sys.exit(f"bench_newton: `{' '.join(cmd)}` failed: {proc.stderr.strip()}")
    s = load_summary(out / "summary.json")
    lines = (out / "log.csv").read_text().splitlines()
    col = lines[0].split(",").index("residual")
    res0 = float(lines[1].split(",")[col])
    shutil.rmtree(out)
    return {"R": R, "cells": math.prod(s["cells"]), "method": method, "status": s["status"], "steps": s["steps"],
            "wall_s": s["wall_s"], "process_s": wall, "res_ratio": s["residual"] / res0, "E_B": s["E_B"],
            "krylov_per_step": s["solver_its_per_step"], "command": " ".join(cmd[1:-2])}


def main():
    r80 = "--r80" in sys.argv  # this tool's own flag; benchlib's parser knows the shared ones
    sys.argv = [a for a in sys.argv if a != "--r80"]
    args = parse_args(__doc__, "bench_newton", "R = 10 and 20 only, smaller caps")
    start = time.perf_counter()
    radii = [10, 20] if args.quick else [10, 20, 40] + ([80] if r80 else [])
    print(machine() + "\n")
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench_newton_") as tmpdir:
        tmp = pathlib.Path(tmpdir)
        binary = shutil.copy2(args.binary, tmp / "vesicle")  # immune to a concurrent relink
        for R in radii:
            for method in METHODS:
                cap = CAPS[method][R][1 if args.quick else 0]
                if cap:
                    rows.append(run(binary, tmp, R, method, cap))
                    r = rows[-1]
                    print(f"R = {R} {method}: {r['status']} after {r['steps']} steps, {r['wall_s']:.1f} s", file=sys.stderr, flush=True)
    markdown(["R (eps)", "cells", "method", "steps (Newton: iterations)", "status", "wall [s]", "residual / first",
              "Krylov or solver its / step", "E_B"],
             [[r["R"], r["cells"], r["method"], r["steps"], r["status"], f"{r['wall_s']:.1f}", f"{r['res_ratio']:.1e}",
               f"{r['krylov_per_step']:.0f}", f"{r['E_B']:.8f}"] for r in rows])
    print("\ncommands (each with -steps CAP -out DIR):\n")
    for r in rows:
        print(f"    vesicle {r['command']}")
    finish(args, rows, start)


if __name__ == "__main__":
    main()
