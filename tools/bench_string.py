#!/usr/bin/python3
"""The string method's cost: step variants side by side on one string, to the same convergence.

Every variant starts from the same first path (the built-in k_G = 0 merge, whose own step does not
depend on the variant's) on the reduced fusion scene of tests/check_string.py (spheres R* = 10 on
input/fusion_small.opts's eps = 1.5 h, 12 images), and runs to convergence (-tol 1e-7) or its
iteration cap. Prints iterations, wall time, the cost of one image step per cell, the saddle and
barriers, and how far the converged string lies from the first variant's (the same path?).
Run from the repository root: /usr/bin/python3 tools/bench_string.py [--quick] [--out FILE.csv]
"""
import pathlib
import shutil
import subprocess
import tempfile
import time

import h5py
import numpy as np

from benchlib import finish, load_summary, machine, markdown, parse_args

ROOT = pathlib.Path(__file__).resolve().parent.parent
# the scene file's own -step newton -climb -index 2 are undone: each variant names its step
REDUCED = (f"-options_file {ROOT}/input/fusion_small.opts -domain 14,30 -cells 21,45 -shape0_center 0,11 "
           "-shape0_radius 10 -images 12 -progress 0 -tol 1e-7 -step linearized -climb false -index 0").split()
CELLS = 21 * 45
# variant: (options, ranks, iteration cap)
VARIANTS = {
    "linearized dt 50": ("-dt 50", 1, 8000),
    "linearized dt 50, 2 ranks": ("-dt 50", 2, 8000),
    "linearized dt 25": ("-dt 25", 1, 12000),
    "linearized dt 80": ("-dt 80", 1, 8000),
    "linearized dt 50, cubic": ("-dt 50 -reparam cubic", 1, 8000),
    "linearized dt 50, climbing": ("-dt 50 -climb", 1, 8000),
    "stabilized dt 1.6": ("-step stabilized -dt 1.6", 1, 20000),
    # Newton's -tol bounds the motion per iteration, not per unit time: 50 times stricter than the
    # flow's at dt 50
    "newton, climbing": ("-step newton -climb", 1, 3000),
    "newton, climbing, 2 ranks": ("-step newton -climb", 2, 3000),
    "newton, -string_dt_max 1000, climbing": ("-step newton -climb -string_dt_max 1000", 1, 3000),
    "newton, -string_dt_max 50, climbing": ("-step newton -climb -string_dt_max 50", 1, 3000),
}
QUICK = ["linearized dt 50", "linearized dt 50, 2 ranks", "newton, climbing"]


def images(out):
    with h5py.File(out / "string.h5") as f:
        names = sorted(k for k in f if k.startswith("image_"))
        return np.array([f[k][...] for k in names])


def run(binary, opts, ranks, cap, out):
    mpi = ["mpiexec", "--allow-run-as-root", "--oversubscribe", "-n", str(ranks)] if ranks > 1 else []
    t0 = time.perf_counter()
    p = subprocess.run(mpi + [str(binary), "string"] + REDUCED + opts.split() + ["-steps", str(cap), "-out", str(out)],
                       capture_output=True, text=True)
    if p.returncode:
        raise SystemExit(f"bench_string: {opts} failed: {p.stderr.strip()[-400:]}")
    return load_summary(out / "summary.json"), time.perf_counter() - t0


def main():
    args = parse_args(__doc__, "bench_string", "two variants only (the default step on 1 and 2 ranks)")
    start = time.perf_counter()
    print(machine())
    top = pathlib.Path(tempfile.mkdtemp(prefix="vesicle-bench-string-"))
    rows, ref = [], None
    try:
        for name in (QUICK if args.quick else VARIANTS):
            opts, ranks, cap = VARIANTS[name]
            s, wall = run(args.binary, opts, ranks, cap, top / name.replace(" ", "_").replace(",", ""))
            phi = images(top / name.replace(" ", "_").replace(",", ""))
            ref = phi if ref is None else ref
            # the largest difference of an image from the first variant's, relative to its scale
            dist = float(np.max(np.abs(phi - ref)))
            rows.append({"variant": name, "ranks": ranks, "status": s["status"], "iterations": s["iterations"], "wall_s": round(s["wall_s"], 1),
                         "us_per_image_step_per_cell": round(1e6 * s["wall_s"] * ranks / max(s["iterations"], 1) / s["images"] / CELLS, 3),
                         "E_start": round(s["E_start"], 6), "E_saddle": round(s["E_saddle"], 6), "E_end": round(s["E_end"], 6),
                         "barrier_forward": round(s["barrier_forward"], 6), "barrier_backward": round(s["barrier_backward"], 6),
                         "max_phi_diff_vs_first": f"{dist:.1e}"})
            print(f"  {name}: {s['status']} after {s['iterations']} iterations, {s['wall_s']:.1f} s", flush=True)
    finally:
        shutil.rmtree(top, ignore_errors=True)
    markdown(list(rows[0]), [list(r.values()) for r in rows])
    finish(args, rows, start)


if __name__ == "__main__":
    main()
