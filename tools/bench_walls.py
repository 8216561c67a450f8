#!/usr/bin/python3
"""Benchmark of the walls' cost: the same scene with a sticky solid wall and with mirrors only.

For the r-z and 3D plate scenes (input/adhesion_rz.opts, input/adhesion_3d.opts) it times, side by
side and alternating (the machine is shared: the ratio is the figure), an energy evaluation
(`vesicle energy -repeat`, the fastest of them) and a fixed number of linearized steps (`vesicle
relax -steps`, per solver iteration, since the wall changes the path), and prints the ratios.
Run from the repository root: /usr/bin/python3 tools/bench_walls.py [--quick] [--out FILE.csv]
"""
import json
import pathlib
import subprocess
import tempfile
import time

from benchlib import ROOT, finish, load_summary, machine, markdown, parse_args

WALLS = {"adhesion_rz": ["-wall", "z0", "-adhesion", "0.002"], "adhesion_3d": ["-wall", "x0", "-adhesion", "0.002"]}


def scene(name):
    """The scene's keys without its walls, and its walls' keys."""
    keys, lines = [], (ROOT / "input" / (name + ".opts")).read_text().splitlines()
    for line in lines:
        parts = line.split("#", 1)[0].split()
        if parts and parts[0] not in ("-wall", "-adhesion", "-step", "-index", "-every"):
            keys += parts
    return keys, WALLS[name]


def energy_time(binary, keys, repeat):
    out = subprocess.run([str(binary), "energy"] + keys + ["-json", "-repeat", str(repeat)], capture_output=True, text=True, check=True).stdout

    return json.loads(out)["wall_s"]


def step_time(binary, keys, steps):
    with tempfile.TemporaryDirectory() as tmp:
        out = f"{tmp}/run"
        subprocess.run([str(binary), "relax"] + keys + ["-steps", str(steps), "-every", "0", "-progress", "0", "-out", out],
                       capture_output=True, text=True, check=True)
        s = load_summary(pathlib.Path(out) / "summary.json")
    return s["wall_s"] / s["steps"], s["solver_its_per_step"]


def main():
    args = parse_args(__doc__, "bench_walls", "fewer repetitions and steps")
    start = time.perf_counter()
    repeat, steps, rounds = (20, 5, 2) if args.quick else (50, 20, 3)
    print(machine())
    rows = []
    for name in WALLS:
        base, walls = scene(name)
        e = {"mirror": [], "walls": []}
        st = {"mirror": [], "walls": []}
        for _ in range(rounds):
            for kind, keys in (("mirror", base), ("walls", base + walls)):
                e[kind].append(energy_time(args.binary, keys, repeat))
                t, its = step_time(args.binary, keys, steps)
                st[kind].append(t / max(its, 1))
        row = {"scene": name, "energy_mirror_ms": 1e3 * min(e["mirror"]), "energy_walls_ms": 1e3 * min(e["walls"]),
               "step_per_its_mirror_ms": 1e3 * min(st["mirror"]), "step_per_its_walls_ms": 1e3 * min(st["walls"])}
        row["energy_ratio"] = row["energy_walls_ms"] / row["energy_mirror_ms"]
        row["step_ratio"] = row["step_per_its_walls_ms"] / row["step_per_its_mirror_ms"]
        rows.append(row)
    markdown(["scene", "E: mirrors (ms)", "E: walls (ms)", "ratio", "step per solver its: mirrors (ms)", "walls (ms)", "ratio"],
             [[r["scene"], "%.3f" % r["energy_mirror_ms"], "%.3f" % r["energy_walls_ms"], "%.3f" % r["energy_ratio"],
               "%.3f" % r["step_per_its_mirror_ms"], "%.3f" % r["step_per_its_walls_ms"], "%.3f" % r["step_ratio"]] for r in rows])
    finish(args, rows, start)


if __name__ == "__main__":
    main()
