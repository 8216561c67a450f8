#!/usr/bin/python3
"""Benchmark of `vesicle relax` on the validation scenes: speed, PCG iterations, final energies.

A dt sweep of short runs finds, per scene, the largest dt with a monotone E_aug and the largest
dt that does not blow up. Prints Markdown tables for the README.
Run from the repository root: /usr/bin/python3 tools/bench_relax.py [--quick] [--out FILE.csv]
"""
import csv
import math
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

from benchlib import finish, load_summary, machine, markdown, parse_args, EARLIER_DEFAULTS

ROOT = pathlib.Path(__file__).resolve().parent.parent
SOLVERS = ["pfmg", "fft"]  # the multigrid every rank count can use, and the one-rank direct solve
SCENES = ["two_spheres_rz", "two_spheres_3d", "close_spheres_kG0", "torus"]
# The benchmark times the paper's dynamics, whatever step a scene file chooses to reach its steady
# state: the stabilized step with the augmented Lagrangian, at the paper's dt.
PAPER_STEP = ["-step", "stabilized", "-constraint_method", "augmented"]
PAPER_DT = {"two_spheres_rz": 0.8, "two_spheres_3d": 0.8, "close_spheres_kG0": 0.8, "torus": 1}
DTS = [0.4, 0.8, 1.6, 3.2, 6.4, 12.8]
# tier: (steps of the main run, steps of a sweep run, largest dt of the sweep)
TIERS = {"full": (2000, 200, 12.8), "quick": (300, 60, 6.4)}
RISE_TOL, SKIP_STEPS = 1e-12, 5  # monotone: no relative E_aug rise beyond RISE_TOL after step 5
DIVERGED = "the field became NaN or Inf"


def relax(binary, tmp, scene, steps, dt=None, solver="auto"):
    """One relaxation run; returns its summary (dict) and log rows (list of dicts of floats)."""
    name = f"{scene}_{dt or 'own'}_{solver}"
    cmd = [str(binary), "relax", *EARLIER_DEFAULTS, "-options_file", str(ROOT / "input" / f"{scene}.opts"),
           "-out", str(tmp / name), "-steps", str(steps), "-every", "0", "-progress", "0",
           "-solver", solver, *PAPER_STEP, "-dt", str(dt or PAPER_DT[scene])]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0 and DIVERGED not in proc.stderr:
        sys.exit(f"bench_relax: `{' '.join(cmd)}` failed: {proc.stderr.strip()}")
    summary = load_summary(tmp / name / "summary.json")
    with open(tmp / name / "log.csv", newline="") as f:
        log = [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]
    shutil.rmtree(tmp / name)
    return summary, log


def rises(log):
    """Number of E_aug increases between log rows beyond RISE_TOL (relative) after SKIP_STEPS."""
    pairs = [(a["E_aug"], b["E_aug"]) for a, b in zip(log, log[1:]) if a["step"] >= SKIP_STEPS]
    return sum(1 for a, b in pairs if not math.isfinite(b) or b - a > RISE_TOL * abs(a))


def sweep(binary, tmp, scene, steps, dt_max):
    """Short runs for every sweep dt: {dt: (status, steps run, own rises, energy_increases)}."""
    result = {}
    for dt in (d for d in DTS if d <= dt_max):
        summary, log = relax(binary, tmp, scene, steps, dt)
        result[dt] = (summary["status"], summary["steps"], rises(log), summary["energy_increases"])
    return result


def sweep_cell(status, steps, own, reported):
    """Short text for one sweep run: ok, rise OWN/REPORTED, or NaN@STEP."""
    if status == "diverged":
        return f"NaN@{steps}"
    return "ok" if own == 0 else f"rise {own}/{reported}"


def bench_scene(binary, tmp, scene, tier, runs):
    """Main runs at the scene's own dt with each solver, plus the dt sweep: rows (dicts)."""
    main_steps, sweep_steps, dt_max = tier
    return [scene_row(scene, *relax(binary, tmp, scene, main_steps, solver=solver), runs)
            for solver in SOLVERS]


def scene_row(scene, summary, log, runs):
    """One row of the table from a main run and the scene's sweep."""
    cells = math.prod(summary["cells"])
    its = [r["solver_its"] for r in log if r["solver_its"] > 0] or [0]  # the final row takes no step
    return {"scene": scene, "solver": summary["solver"], "cells": cells, "dt": summary["dt"], "steps": summary["steps"],
            "status": summary["status"], "wall_s": summary["wall_s"],
            "ns_per_step_cell": 1e9 * summary["wall_s"] / max(summary["steps"], 1) / cells,
            "solve_share": summary["solve_s"] / max(summary["wall_s"], 1e-9),
            "pcg_its": summary["solver_its_per_step"], "pcg_min": min(its), "pcg_max": max(its),
            "E_B": summary["E_B"], "E_G": summary["E_G"], "rises": rises(log),
            "energy_increases": summary["energy_increases"],
            "dt_monotone": max((dt for dt, r in runs.items() if r[0] != "diverged" and r[2] == 0),
                               default=None),
            "dt_stable": max((dt for dt, r in runs.items() if r[0] != "diverged"), default=None),
            **{f"dt={dt}": sweep_cell(*r) for dt, r in runs.items()}}


def main():
    args = parse_args(__doc__, "bench_relax", "shorter runs, dt sweep up to 6.4")
    start, tier = time.perf_counter(), TIERS["quick" if args.quick else "full"]
    print(machine() + "\n")
    with tempfile.TemporaryDirectory(prefix="bench_relax_") as tmpdir:
        tmp = pathlib.Path(tmpdir)
        binary = shutil.copy2(args.binary, tmp / "vesicle")  # immune to a concurrent relink
        rows = []
        for scene in SCENES:
            runs = sweep(binary, tmp, scene, tier[1], tier[2])
            rows += bench_scene(binary, tmp, scene, tier, runs)
    fmt = lambda dt: "none" if dt is None else f"{dt:g}"
    markdown(["scene", "solver", "cells", "dt", "steps", "status", "wall [s]", "ns/step/cell",
              "solve share", "solves or PCG its/step (min-max)", "E_B", "E_G", "E_aug rises (own/summary)",
              "max monotone dt", "max stable dt"],
             [[r["scene"], r["solver"], r["cells"], f"{r['dt']:g}", r["steps"], r["status"],
               f"{r['wall_s']:.2f}", f"{r['ns_per_step_cell']:.0f}", f"{r['solve_share']:.2f}",
               f"{r['pcg_its']:.1f} ({r['pcg_min']:.0f}-{r['pcg_max']:.0f})", f"{r['E_B']:.6f}",
               f"{r['E_G']:.6f}", f"{r['rises']}/{r['energy_increases']}",
               fmt(r["dt_monotone"]), fmt(r["dt_stable"])] for r in rows])
    dts = [k for k in rows[0] if k.startswith("dt=")]
    print(f"\ndt sweep, {tier[1]} steps each (ok: monotone E_aug; rise N/M: N rises beyond "
          f"{RISE_TOL:g} relative after step {SKIP_STEPS}, M = energy_increases of summary.json; "
          "NaN@S: blew up at step S):\n")
    markdown(["scene", *dts], [[r["scene"], *(r[k] for k in dts)] for r in rows if r["solver"] == SOLVERS[0]])
    finish(args, rows, start)


if __name__ == "__main__":
    main()
