#!/usr/bin/python3
"""The adhesion transition by continuation in w: a vesicle of area 4 pi R^2, its volume free, on
the plate z = 0, relaxed by Newton at each reduced adhesion w = W R^2 / k in turn, each run from
the last one's final state, against the sharp-interface theory (tools/sharp_adhesion.py), whose
bound state exists only above w_a = 2 (Seifert and Lipowsky 1990).

Printed and written to OUT/transition.csv for each w, as each run ends: the contact radius from
E_W (r_c = sqrt(-E_W / (pi W))), E_B + E_W, the sharp r_c (both in eps) and F; OUT/transition.png
draws (r_c / R)^2 against w. Run again with the same --out, it reads the runs that finished and
restarts one that was stopped.

usage: /usr/bin/python3 tools/adhesion_transition.py --binary build/vesicle --R 20 --out DIR
           [--w 8,6,4,3,2.5,2.2,2,1.5,1] [--cells-per-eps 2]
       /usr/bin/python3 tools/adhesion_transition.py --draw FILE.png DIR [DIR ...]   # several R
"""
import argparse
import csv
import json
import math
import os
import pathlib
import subprocess
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import sharp_adhesion  # noqa: E402

WELL_CENTRE = 6.0  # -wall_gap 1 plus WALL_OFFSET 5 (model/walls.h)


def relax(binary, keys, out):
    """A Newton run into out; one that finished is read again, one that was stopped restarted."""
    if not os.path.exists(os.path.join(out, "summary.json")):
        cmd = [binary, "relax"] + (["-restart", out] if os.path.isdir(out) else keys + ["-out", out])
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode:
            sys.exit("adhesion_transition: %s failed:\n%s" % (" ".join(cmd), p.stderr.strip()))
        if not os.path.exists(os.path.join(out, "summary.json")):
            sys.exit("adhesion_transition: %s has no summary.json after its restart: remove the folder to run it again" % out)
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def sharp_states(ws):
    """The sharp bound state's r_c / R and F at each w, (0, 1) at and below w_a = 2: continued
    downwards from the largest w (and from 8, where the solver's first guess holds)."""
    out, sh = {}, None
    for w in sorted(set(ws) | {8.0}, reverse=True):
        if w <= 2:
            out[w] = (0.0, 1.0)
            continue
        sh = sharp_adhesion.continue_to(1.0, w, 0.0, start=sh)
        out[w] = (sh.rc, sh.EB + sh.EW)
    return out


def write_rows(path, rows):
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=list(rows[0]))
        wr.writeheader()
        wr.writerows(rows)
    os.replace(tmp, path)


def read_rows(path):
    path = path / "transition.csv" if path.is_dir() else path
    if not path.exists():
        sys.exit("adhesion_transition: %s: no such file (expected an earlier --out folder or its transition.csv)" % path)
    with open(path) as f:
        return [{k: float(v) if k in ("w", "W", "rc_pf", "rc_sharp") else v for k, v in r.items()} for r in csv.DictReader(f)]


def draw(path, sets):
    """(r_c / R)^2 against w of each set of rows, R from each row's w and W."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for rows in sets:
        R = math.sqrt(rows[0]["w"] / (8 * math.pi * rows[0]["W"]))
        ax.plot([r["w"] for r in rows], [(r["rc_pf"] / R) ** 2 for r in rows], "o-", label="phase field, R = %.3g eps" % R)
    rows = max(sets, key=len)
    R = math.sqrt(rows[0]["w"] / (8 * math.pi * rows[0]["W"]))
    ax.plot([r["w"] for r in rows], [(r["rc_sharp"] / R) ** 2 for r in rows], "k.--", label="sharp (w_a = 2)")
    ax.set_xlabel("w = W R^2 / k")
    ax.set_ylabel("(r_c / R)^2")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--binary", default="build/vesicle")
    ap.add_argument("--R", type=float, help="the vesicle's radius sqrt(A / 4 pi), eps")
    ap.add_argument("--w", default="8,6,4,3,2.5,2.2,2,1.5,1", help="the reduced adhesions, in order")
    ap.add_argument("--cells-per-eps", type=int, default=2)
    ap.add_argument("--out", type=pathlib.Path)
    ap.add_argument("--draw", type=pathlib.Path, metavar="FILE.png", help="draw the DIRs' transition.csv together")
    ap.add_argument("dirs", nargs="*", type=pathlib.Path, help="--draw: earlier --out folders or their CSVs")
    a = ap.parse_args()
    if a.draw:
        if not a.dirs:
            sys.exit("adhesion_transition: --draw: expected one or more folders or CSVs")
        draw(a.draw, [read_rows(d) for d in a.dirs])
        print("transition: wrote %s" % a.draw)
        return
    if a.dirs:
        sys.exit("adhesion_transition: %s: folders are read with --draw only" % a.dirs[0])
    if a.R is None or a.out is None:
        sys.exit("adhesion_transition: --R and --out are needed (or --draw FILE.png DIR...)")
    try:
        ws = [float(x) for x in a.w.split(",")]
    except ValueError:
        sys.exit("adhesion_transition: --w: expected numbers separated by commas, got '%s'" % a.w)
    if a.R <= 0 or any(w <= 0 for w in ws):
        sys.exit("adhesion_transition: --R and --w: expected positive values")
    if a.cells_per_eps < 1:
        sys.exit("adhesion_transition: --cells-per-eps: expected 1 or more, got %d" % a.cells_per_eps)
    a.out.mkdir(parents=True, exist_ok=True)
    R, n = a.R, a.cells_per_eps
    Lr, Lz = math.ceil(1.5 * R), math.ceil(2.5 * R + WELL_CENTRE)
    base = ["-geometry", "axisymmetric", "-domain", "%d,%d" % (Lr, Lz), "-cells", "%d,%d" % (n * Lr, n * Lz),
            "-wall", "z0", "-constrain", "area", "-A0", repr(4 * math.pi * R * R), "-step", "newton",
            "-every", "0", "-progress", "0"]
    start = ["-shape0_type", "sphere", "-shape0_center", "0,%g" % (WELL_CENTRE + R), "-shape0_radius", repr(R)]
    sharp = sharp_states(ws)
    rows, prev = [], None
    for w in ws:
        W = w / (8 * math.pi * R * R)
        out = str(a.out / ("w_%g" % w))
        s = relax(a.binary, base + ["-adhesion", repr(W)] + (["-init", prev] if prev else start), out)
        prev = os.path.join(out, "final.h5")
        rc_s, F_s = sharp[w]
        rows.append({"w": w, "W": W, "rc_pf": math.sqrt(max(-s["E_W"], 0) / (math.pi * W)), "EBW_pf": s["E_B"] + s["E_W"],
                     "A_contact": s["A_contact"], "rc_sharp": rc_s * R, "F_sharp": F_s, "status": s["status"], "steps": s["steps"]})
        write_rows(a.out / "transition.csv", rows)
        r = rows[-1]
        print("transition: w %g: r_c %.3f eps (sharp %.3f), E_B + E_W %.5f (sharp %.5f), %s in %d iterations" % (
            w, r["rc_pf"], r["rc_sharp"], r["EBW_pf"], F_s, s["status"], s["steps"]), flush=True)
    draw(a.out / "transition.png", [rows])
    print("transition: wrote %s and %s" % (a.out / "transition.csv", a.out / "transition.png"))

if __name__ == "__main__":
    main()
