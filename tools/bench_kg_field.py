#!/usr/bin/python3
"""Benchmark of k_G as a field: the same scene with a patch of k_G and with the constant.

For the protein scene (input/fusion_protein.opts' pair, r-z) and a 3D octant sphere with a ball
patch (radius 2) on its pole it times, side by side and alternating (the machine is shared: the ratio is the
figure), an energy evaluation (`vesicle energy -repeat`, the fastest), linearized steps and Newton
iterations (`vesicle relax -steps`, per solver iteration), and prints the ratios.
Run from the repository root: /usr/bin/python3 tools/bench_kg_field.py [--quick] [--out FILE.csv]
"""
import time

from benchlib import ROOT, finish, machine, markdown, parse_args
from bench_walls import energy_time, step_time

PATCH = ["-kG_patch0_type", "ball", "-kG_patch0_radius", "4", "-kG_patch0_width", "1", "-kG_patch0_dkG", "0.5"]
OCTANT = ["-geometry", "cartesian", "-domain", "20,20,20", "-cells", "40,40,40", "-symmetry", "x,y,z",
          "-shape0_type", "sphere", "-shape0_center", "0,0,0", "-shape0_radius", "10"]
NEWTON = ["-step", "newton", "-newton_pc", "helmholtz"]


def protein_pair():
    """The protein scene's pair and grid without its patch, string and step keys."""
    keys, drop = [], ("-images", "-climb", "-index", "-steps", "-tol", "-step", "-newton_pc")
    for line in (ROOT / "input" / "fusion_protein.opts").read_text().splitlines():
        parts = line.split("#", 1)[0].split()
        if parts and parts[0] not in drop and not parts[0].startswith("-kG_patch"):
            keys += parts
    return keys


SCENES = {"protein_rz": (protein_pair(), PATCH + ["-kG_patch0_center", "0,0"]),
          "octant_3d": (OCTANT, PATCH + ["-kG_patch0_center", "0,0,10", "-kG_patch0_radius", "2"])}


def main():
    args = parse_args(__doc__, "bench_kg_field", "fewer repetitions and steps")
    start = time.perf_counter()
    repeat, steps, rounds = (20, 5, 2) if args.quick else (50, 20, 3)
    print(machine())
    rows = []
    for name, (base, patch) in SCENES.items():
        t = {k: [] for k in ("E_const", "E_field", "flow_const", "flow_field", "newton_const", "newton_field")}
        for _ in range(rounds):
            for kind, keys in (("const", base), ("field", base + patch)):
                t["E_" + kind].append(energy_time(args.binary, keys, repeat))
                s, its = step_time(args.binary, keys, steps)
                t["flow_" + kind].append(s / max(its, 1))
                s, its = step_time(args.binary, keys + NEWTON, max(steps // 5, 2))
                t["newton_" + kind].append(s / max(its, 1))
        row = {"scene": name}
        for k, v in t.items():
            row[k + "_ms"] = 1e3 * min(v)
        for k in ("E", "flow", "newton"):
            row[k + "_ratio"] = row[k + "_field_ms"] / row[k + "_const_ms"]
        rows.append(row)
    markdown(["scene", "E: constant (ms)", "field (ms)", "ratio", "flow step / solver its: constant (ms)", "field (ms)", "ratio",
              "Newton / Krylov its: constant (ms)", "field (ms)", "ratio"],
             [[r["scene"]] + ["%.3f" % r[k + s] for k in ("E", "flow", "newton") for s in ("_const_ms", "_field_ms", "_ratio")] for r in rows])
    finish(args, rows, start)


if __name__ == "__main__":
    main()
