#!/usr/bin/python3
"""The edge between two basins of the flow: a start for a saddle search where no first path is known.

A neck drawn between two shapes (`-shapes_blend K`) relaxes back to the shapes apart when K is
small and into the joined state when K is large. Bisection in K, each drawn state holding the
scene's area and volume (shape 0's radius sets A, shape 1's centre along its axis sets V: a sphere
above a plane), finds the K where the flow turns. The two flows from either side of it follow
each other towards the saddle and part near it; before they part, the joined side's state where
the larger of their residuals is least is written with the unit difference of the two states as
its mode: DIR/edge.h5 holds /phi and /mode, what `vesicle string -path trace -trace_from` starts
from (the search refreshes the mode, so a rough one serves).

usage: /usr/bin/python3 tools/edge_state.py --binary build/vesicle --scene input/fusion_plane.opts
           --blend 10,20 --out DIR [--tol 0.1] [--steps N] [--ranks 1] [-- extra vesicle keys]
Writes DIR/edge.h5, DIR/edge.json (the bracket, each try), and the relax runs DIR/blend_K/.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np


class Vesicle:
    def __init__(self, args, extra):
        self.binary, self.scene, self.ranks, self.extra = args.binary, args.scene, args.ranks, extra

    def run(self, command, keys, out=None):
        cmd = [self.binary, command, "-options_file", self.scene] + self.extra + keys
        if self.ranks > 1:
            cmd = ["mpiexec", "--allow-run-as-root", "--oversubscribe", "-n", str(self.ranks)] + cmd
        if out:
            cmd += ["-out", out]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode:
            sys.exit(f"edge_state: {' '.join(cmd)} failed:\n{p.stderr.strip()}")
        return p

    def energy(self, keys):
        return json.loads(self.run("energy", keys + ["-json"]).stdout)


def scene_values(scene, extra):
    """Shape 0's radius and shape 1's height as the scene file (then the extra keys) give them."""
    keys = {}
    words = open(scene).read().split("\n")
    words = " ".join(w.split("#")[0] for w in words).split() + extra
    for i, w in enumerate(words[:-1]):
        if w.startswith("-"):
            keys[w[1:]] = words[i + 1]
    if "shape0_radius" not in keys or "shape1_center" not in keys:
        sys.exit("edge_state: expected -shape0_radius and -shape1_center (0,z) in the scene")
    return [float(keys["shape0_radius"]), float(keys["shape1_center"].split(",")[-1])]


def draw_keys(K, R, zc):
    return ["-shapes_blend", repr(K), "-shape0_radius", repr(R), "-shape1_center", f"0,{zc!r}"]


H = 1e-4  # eps: the difference step of draw()'s derivatives


def draw(v, K, R, zc, A0, V0):
    """Shape 0's radius and shape 1's height that give the drawn state of blend K the area A0 and
    volume V0 (Newton on the two, derivatives by differences)."""
    x = np.array([R, zc])
    for _ in range(20):
        e = v.energy(draw_keys(K, *x))
        f = np.array([e["A"] / A0 - 1, e["V"] / V0 - 1])
        if np.max(np.abs(f)) < 1e-10:
            return x
        J = np.empty((2, 2))
        for j in range(2):
            y = x.copy()
            y[j] += H
            ej = v.energy(draw_keys(K, *y))
            J[:, j] = (np.array([ej["A"] / A0 - 1, ej["V"] / V0 - 1]) - f) / H
        try:
            x = x - np.linalg.solve(J, f)
        except np.linalg.LinAlgError:
            sys.exit(f"edge_state: blend {K}: A and V do not move independently with shape 0's radius and "
                     "shape 1's height (expected a sphere and a plane)")
    sys.exit(f"edge_state: the drawn state of blend {K} does not reach A0 and V0")


def relax(v, K, x, A0, V0, out, every, steps):
    """The linearized flow (whose basins the edge parts) from the drawn state at A0 and V0."""
    keys = draw_keys(K, *x) + ["-A0", repr(A0), "-V0", repr(V0), "-index", "0", "-every", str(every), "-step", "linearized"]
    keys += ["-steps", str(steps)] if steps else []
    v.run("relax", keys, out)
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def log_rows(run):
    with open(os.path.join(run, "log.csv")) as f:
        head = f.readline().strip().split(",")
        rows = [dict(zip(head, map(float, line.split(",")))) for line in f if line.strip()]
    return rows


def edge(lo_run, hi_run, out):
    """The joined side's snapshot nearest the saddle: before the two runs part (their Euler
    characteristics differ by a whole component), the step where the larger of their residuals is
    least; its mode, the unit difference from the apart side's snapshot of that step."""
    hi, lo = ({int(r["step"]): r for r in log_rows(run)} for run in (hi_run, lo_run))
    part = min((s for s in hi if s in lo and abs(hi[s]["euler"] - lo[s]["euler"]) > 0.5), default=None)
    if part is None:
        sys.exit(f"edge_state: the bracket's two flows never part ({lo_run}, {hi_run}): raise --steps")
    def snaps(run):
        return set(int(n[5:-3]) for n in os.listdir(run) if n.startswith("snap_") and n.endswith(".h5"))
    both = [s for s in snaps(hi_run) & snaps(lo_run) if s < part and s in hi and s in lo]
    if not both:
        sys.exit(f"edge_state: the runs part at step {part}, before their first common snapshot: use a smaller --every")
    best = min(both, key=lambda s: max(hi[s]["residual"], lo[s]["residual"]))
    with h5py.File(os.path.join(hi_run, f"snap_{best:06d}.h5")) as a, h5py.File(os.path.join(lo_run, f"snap_{best:06d}.h5")) as b:
        phi, other, attrs = a["phi"][...], b["phi"][...], dict(a["phi"].attrs)
    mode = phi - other
    if not np.linalg.norm(mode) > 0:
        sys.exit(f"edge_state: the bracket's two states at step {best} are the same: no mode")
    mode /= np.linalg.norm(mode)
    tmp = out + ".part"
    with h5py.File(tmp, "w") as f:
        for name, data in (("phi", phi), ("mode", mode)):
            d = f.create_dataset(name, data=data)
            for k, val in attrs.items():
                d.attrs[k] = val
    os.replace(tmp, out)
    return best, hi[best]["residual"]


def main():
    argv = sys.argv[1:]
    extra = argv[argv.index("--") + 1:] if "--" in argv else []
    argv = argv[:argv.index("--")] if "--" in argv else argv
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--binary", default="build/vesicle")
    ap.add_argument("--scene", required=True)
    ap.add_argument("--blend", required=True, help="K_apart,K_joined: a bracket of the edge (eps)")
    ap.add_argument("--tol", type=float, default=0.1, help="the bracket's width at the end (eps)")
    ap.add_argument("--ranks", type=int, default=1)
    ap.add_argument("--every", type=int, default=20, help="the relax runs' snapshot interval")
    ap.add_argument("--steps", type=int, default=0, help="each flow's steps at most (0: to its end); "
                    "enough that the apart side has come apart")
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    try:
        lo, hi = map(float, args.blend.split(","))
    except ValueError:
        sys.exit(f"edge_state: --blend {args.blend}: expected K_apart,K_joined")
    if not 0 <= lo < hi or args.tol < 1e-3:
        sys.exit(f"edge_state: --blend {args.blend} --tol {args.tol}: expected 0 <= K_apart < K_joined and a width >= 1e-3")
    if os.path.exists(args.out):
        sys.exit(f"edge_state: --out {args.out}: exists; expected a new folder")
    v = Vesicle(args, extra)
    start = v.energy([])
    os.makedirs(args.out)
    A0, V0 = start["A"], start["V"]
    apart = None  # the components the low blend relaxes to
    x = np.array(scene_values(args.scene, extra))
    tries, runs = [], {}

    def side(K):
        nonlocal x, apart
        x = draw(v, K, *x, A0, V0)
        run = os.path.join(args.out, f"blend_{K:.4f}")
        s = relax(v, K, x, A0, V0, run, args.every, args.steps)
        apart = s["components"] if apart is None else apart
        joined = s["components"] < apart
        tries.append({"blend": K, "radius": x[0], "plane": x[1], "E": s["E"], "components": s["components"], "status": s["status"], "steps": s["steps"]})
        # a joined flow cut off by --steps has not come apart so far; one whose edge is that near
        # lingers by the saddle, which is what the edge is for
        print(f"edge_state: blend {K:.4f} (radius {x[0]:.6f}, plane at {x[1]:.6f}): {'joined' if joined else 'apart'}, "
              f"E {s['E']:.10f} after {s['steps']} steps{'' if s['status'] == 'converged' else ' (at --steps)'}", flush=True)
        runs[K] = run
        return joined

    side(lo)
    if not side(hi):
        sys.exit(f"edge_state: --blend {args.blend}: the second did not relax to fewer components than the first "
                 f"({tries[0]['components']}, {tries[1]['components']}); expected a bracket across the edge, apart then joined")
    while hi - lo > args.tol:
        mid = 0.5 * (lo + hi)
        if side(mid):
            hi = mid
        else:
            lo = mid
    step, res = edge(runs[lo], runs[hi], os.path.join(args.out, "edge.h5"))
    with open(os.path.join(args.out, "edge.json"), "w") as f:
        json.dump({"A0": A0, "V0": V0, "bracket": [lo, hi], "runs": [runs[lo], runs[hi]], "edge_step": step, "edge_residual": res, "tries": tries}, f, indent=1)
    for K, run in runs.items():  # only the bracket's two runs are wanted
        if K not in (lo, hi):
            shutil.rmtree(run)
    print(f"edge_state: the edge lies between blend {lo:.4f} (apart) and {hi:.4f} (joined); "
          f"{args.out}/edge.h5 is the joined side's step {step} (residual {res:.3e})")


if __name__ == "__main__":
    main()
