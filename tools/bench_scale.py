#!/usr/bin/python3
"""Scale: time per relaxation step and peak memory per cell on large 3D grids, 1 rank against 2.

A 3D octant sphere (radius 0.4 of the box, h = eps / 2) relaxes a few
steps; the time per step is read off log.csv (steps after the first, so set-up is excluded) and the
peak resident memory per process comes from wait4 on the launched process tree. On a machine with
2 shared cores the 2-rank figure is indicative only.
Run from the repository root: /usr/bin/python3 tools/bench_scale.py [--quick] [--out FILE.csv]
"""
import csv
import os
import pathlib
import shlex
import shutil
import subprocess
import sys
import tempfile
import time

from benchlib import finish, machine, markdown, parse_args, EARLIER_DEFAULTS

ROOT = pathlib.Path(__file__).resolve().parent.parent
MPIEXEC = "mpiexec --allow-run-as-root --oversubscribe -n"
# tier: (grid sizes N for N^3 cells, steps per run)
# (ranks, solver): the distributed multigrid on 1 and 2 ranks, and the one-rank direct solve
RUNS = [(1, "pfmg"), (2, "pfmg"), (1, "fft")]
TIERS = {"full": ([128, 256], 4), "quick": ([48, 96], 4)}


def run(binary, tmp, n, steps, ranks, solver):
    """One run: (seconds per step after the first, peak RSS of the largest process in bytes,
    PCG iterations (or direct solves) per step)."""
    out = tmp / f"n{n}_r{ranks}_{solver}"
    # the octant of a sphere of radius 0.4 L, L = n h with h = eps / 2
    side = n / 2
    cmd = ([*shlex.split(MPIEXEC), str(ranks)] if ranks > 1 else []) + [
        str(binary), "relax", *EARLIER_DEFAULTS, "-options_file", str(ROOT / "input" / "octant_sphere.opts"),
        "-domain", f"{side:g},{side:g},{side:g}", "-cells", f"{n},{n},{n}",
        "-shape0_radius", f"{0.4 * side:g}", "-steps", str(steps), "-every", "0",
        "-checkpoint_every", str(10 * steps), "-progress", "0", "-solver", solver, "-out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _, status, usage = os.wait4(proc.pid, 0)
    err = proc.stderr.read()
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"bench_scale: `{' '.join(cmd)}` failed: {err.strip()}")
    with open(out / "log.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    walls = [float(r["wall_s"]) for r in rows]
    its = [float(r["solver_its"]) for r in rows if float(r["solver_its"]) > 0]
    shutil.rmtree(out)
    # ru_maxrss is in KiB on Linux: the largest process of the tree, i.e. one rank
    return (walls[-1] - walls[0]) / (len(walls) - 1), 1024 * usage.ru_maxrss, sum(its) / len(its)


def main():
    args = parse_args(__doc__, "bench_scale", "48^3 and 96^3 instead of 128^3 and 256^3")
    sizes, steps = TIERS["quick" if args.quick else "full"]
    start, rows = time.perf_counter(), []
    print(machine() + "\n")
    with tempfile.TemporaryDirectory(prefix="bench_scale_") as tmpdir:
        tmp = pathlib.Path(tmpdir)
        binary = shutil.copy2(args.binary, tmp / "vesicle")
        for n in sizes:
            for ranks, solver in RUNS:
                per_step, rss, its = run(binary, tmp, n, steps, ranks, solver)
                cells = n ** 3
                rows.append({"cells": cells, "grid": f"{n}^3", "ranks": ranks, "solver": solver,
                             "s_per_step": per_step, "its_per_step": its,
                             "ns_per_step_cell": 1e9 * per_step / cells,
                             "peak_rss_per_rank_GB": rss / 1e9,
                             "bytes_per_cell": rss * ranks / cells})
    for r in rows:
        one = next(q for q in rows if q["cells"] == r["cells"] and (q["ranks"], q["solver"]) == RUNS[0])
        r["speedup_vs_1"] = one["s_per_step"] / r["s_per_step"]
    markdown(["grid", "ranks", "solver", "s / step", "ns / step / cell", "peak RSS per rank [GB]",
              "bytes / cell (all ranks)", "speed-up vs 1 rank pfmg"],
             [[r["grid"], r["ranks"], r["solver"], f"{r['s_per_step']:.3g}", f"{r['ns_per_step_cell']:.0f}",
               f"{r['peak_rss_per_rank_GB']:.2f}", f"{r['bytes_per_cell']:.0f}",
               f"{r['speedup_vs_1']:.2f}"] for r in rows])
    print(f"\n{steps} steps of input/octant_sphere.opts scaled to each grid (h = eps / 2), c4, "
          "time per step excludes the first step; 2 ranks share the machine's 2 cores.")
    finish(args, rows, start)


if __name__ == "__main__":
    main()
