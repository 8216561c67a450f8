#!/usr/bin/python3
"""Relaxation accuracy against run time: the steady state of one scene for e2, c4 and spectral.

A sphere (R = 10 eps, m* = -0.05, k_G = -k, area and volume held) relaxes to R_h = 0 on grids
h = eps, eps/2, eps/4 (...), with Anderson mixing so every run reaches a residual 1e-7 of its
first value; the error of E, E_B and E_G against the finest spectral run is set against the wall
time to get there. Prints a Markdown table; --out writes a CSV (tools/plot_bench.py plots it).
Run from the repository root: /usr/bin/python3 tools/bench_accuracy.py [--quick] [--out FILE.csv]
"""
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

from benchlib import finish, load_summary, machine, markdown, parse_args, EARLIER_DEFAULTS

ROOT = pathlib.Path(__file__).resolve().parent.parent
SCENE = ("-geometry axisymmetric -domain 24,24 -symmetry z -shape0_type sphere -shape0_center 0,0 "
         "-shape0_radius 10 -quadrature corrected -m -0.05 -kG -1 -constrain area,volume "
         "-constraint_method projection -dt 1.6 -anderson 8 -solver_tol 1e-10 "
         "-steps 5000 -tol 1e-14 -rtol 1e-7 -every 0 -progress 0")
SCHEMES = ["e2", "c4", "spectral"]
# tier: (cells across the 24 eps box, reference spectral cells)
TIERS = {"full": ([24, 48, 96, 192], 384), "quick": ([24, 48], 96)}


def relax(binary, tmp, fd, n):
    """One run to steady state; returns its summary."""
    out = tmp / f"{fd}_{n}"
    cmd = [str(binary), "relax", *EARLIER_DEFAULTS, *SCENE.split(), "-fd", fd, "-cells", f"{n},{n}", "-out", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"bench_accuracy: `{' '.join(cmd)}` failed: {proc.stderr.strip()}")
    summary = load_summary(out / "summary.json")
    shutil.rmtree(out)
    return summary


def main():
    args = parse_args(__doc__, "bench_accuracy", "h = eps and eps/2, reference eps/4")
    sizes, ref_n = TIERS["quick" if args.quick else "full"]
    start, rows = time.perf_counter(), []
    print(machine() + "\n")
    with tempfile.TemporaryDirectory(prefix="bench_accuracy_") as tmpdir:
        tmp = pathlib.Path(tmpdir)
        binary = shutil.copy2(args.binary, tmp / "vesicle")
        ref = relax(binary, tmp, "spectral", ref_n)
        for n in sizes:
            for fd in SCHEMES:
                s = relax(binary, tmp, fd, n)
                rows.append({"case": "sphere_m relax", "scheme": fd, "N": n, "h": 24 / n,
                             "status": s["status"], "steps": s["steps"], "wall_s": s["wall_s"],
                             **{f"err_{k}": abs(s[k] - ref[k]) for k in ("E", "E_B", "E_G")}})
    markdown(["scheme", "h [eps]", "status", "steps", "wall [s]", "\\|E - ref\\|", "\\|E_B - ref\\|",
              "\\|E_G - ref\\|"],
             [[r["scheme"], f"{r['h']:g}", r["status"], r["steps"], f"{r['wall_s']:.2f}",
               f"{r['err_E']:.1e}", f"{r['err_E_B']:.1e}", f"{r['err_E_G']:.1e}"] for r in rows])
    print(f"\nreference: spectral, h = {24 / ref_n:g} eps, {ref['steps']} steps, {ref['wall_s']:.1f} s: "
          f"E = {ref['E']:.12g}, E_B = {ref['E_B']:.12g}, E_G = {ref['E_G']:.12g}")
    print(f"scene: vesicle relax {SCENE}")
    finish(args, rows, start)


if __name__ == "__main__":
    main()
