#!/usr/bin/python3
"""Time to steady state: the plain stabilized step against faster iterations with the same fixed point.

Each scene runs with a step budget under several methods; the figure that decides how long a user
waits is the wall time each method needs to bring E_aug below what the plain step (default dt)
reaches at the end of its budget, read off log.csv. Prints a Markdown table; --out writes a CSV.
Run from the repository root: /usr/bin/python3 tools/bench_steady.py [--quick] [--out FILE.csv]
"""
import csv
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

from benchlib import finish, load_summary, machine, markdown, parse_args, EARLIER_DEFAULTS

ROOT = pathlib.Path(__file__).resolve().parent.parent
SPHERE = ("-geometry axisymmetric -domain 24,24 -cells 48,48 -symmetry z -shape0_type sphere "
          "-shape0_center 0,0 -shape0_radius 10 -quadrature corrected -m -0.05 -kG 0 "
          "-constrain area,volume")
# scene: (options, steps of the plain run in the full and quick tiers)
SCENES = {
    "sphere_m": (SPHERE, 20000, 20000),
    "torus": ("-options_file input/torus.opts", 40000, 8000),
    "two_spheres_rz": ("-options_file input/two_spheres_rz.opts", 20000, 4000),
}
PROJ = "-constraint_method projection"
PLAIN_STEP = "-step stabilized -constraint_method augmented"  # whatever the scene file chooses
# method: (options, fraction of the plain budget it gets)
METHODS = {
    "stabilized dt 0.8": (f"{PLAIN_STEP} -dt 0.8", 1.0),
    "stabilized dt 1.6": (f"{PLAIN_STEP} -dt 1.6", 0.5),
    "anderson 5, dt 1.6": (f"-step stabilized -dt 1.6 -anderson 5 {PROJ}", 0.5),
    "anderson 8, dt 1.6": (f"-step stabilized -dt 1.6 -anderson 8 {PROJ}", 0.5),
    "linearized dt 40": (f"-step linearized -dt 40 {PROJ}", 0.02),
}
PLAIN = "stabilized dt 0.8"


def relax(binary, tmp, scene_opts, method_opts, steps, name):
    """One run to steady state or `steps`; returns (summary, log rows as dicts of floats)."""
    cmd = [str(binary), "relax", *EARLIER_DEFAULTS, *scene_opts.split(), *method_opts.split(), "-steps", str(steps),
           "-tol", "1e-12", "-every", "0", "-progress", "0", "-out", str(tmp / name)]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    if proc.returncode != 0:
        print(f"bench_steady: `{' '.join(cmd)}`: {proc.stderr.strip()}", file=sys.stderr)
    summary = load_summary(tmp / name / "summary.json")
    with open(tmp / name / "log.csv", newline="") as f:
        log = [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]
    shutil.rmtree(tmp / name)
    return summary, log


def reach(log, target):
    """(step, wall_s) of the first row with E_aug <= target, or (None, None)."""
    row = next((r for r in log if r["E_aug"] <= target), None)
    return (int(row["step"]), row["wall_s"]) if row else (None, None)


def bench_scene(binary, tmp, scene, budget):
    """Rows for one scene; the plain run sets the target energy."""
    opts = SCENES[scene][0]
    runs = {}
    for method, (mopts, frac) in METHODS.items():
        runs[method] = relax(binary, tmp, opts, mopts, max(10, int(budget * frac)), scene)
    target = runs[PLAIN][1][-1]["E_aug"]
    target += 1e-13 * abs(target)
    rows = []
    for method, (summary, log) in runs.items():
        step, wall = reach(log, target)
        rows.append({"scene": scene, "method": method, "status": summary["status"],
                     "steps": summary["steps"], "wall_s": summary["wall_s"],
                     "ms_per_step": 1e3 * summary["wall_s"] / max(summary["steps"], 1),
                     "E_aug": log[-1]["E_aug"], "E_B": summary["E_B"], "E_G": summary["E_G"],
                     "residual": summary["residual"], "steps_to_target": step,
                     "wall_to_target": wall, "energy_increases": summary["energy_increases"]})
    plain = next(r for r in rows if r["method"] == PLAIN)
    for r in rows:
        r["speedup"] = (plain["wall_to_target"] / r["wall_to_target"]
                        if r["wall_to_target"] else None)
    return rows


def main():
    args = parse_args(__doc__, "bench_steady", "smaller step budgets")
    start = time.perf_counter()
    print(machine() + "\n")
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench_steady_") as tmpdir:
        tmp = pathlib.Path(tmpdir)
        binary = shutil.copy2(args.binary, tmp / "vesicle")
        for scene, (_, full, quick) in SCENES.items():
            rows += bench_scene(binary, tmp, scene, quick if args.quick else full)
    fmt = lambda v, f: "-" if v is None else format(v, f)
    markdown(["scene", "method", "status", "steps", "wall [s]", "ms/step", "final E_aug",
              "residual", "steps to target", "s to target", "speed-up", "E_aug rises"],
             [[r["scene"], r["method"], r["status"], r["steps"], f"{r['wall_s']:.2f}",
               f"{r['ms_per_step']:.2f}", f"{r['E_aug']:.10f}", f"{r['residual']:.1e}",
               fmt(r["steps_to_target"], "d"), fmt(r["wall_to_target"], ".2f"),
               fmt(r["speedup"], ".1f"), r["energy_increases"]] for r in rows])
    print(f"\ntarget = the final E_aug of `{PLAIN}` on each scene; s to target = wall time of "
          "the first log row at or below it (wall_s of log.csv).")
    finish(args, rows, start)


if __name__ == "__main__":
    main()
