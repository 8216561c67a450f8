#!/usr/bin/python3
"""The figures of a `vesicle string -path trace` run folder as Markdown tables: every stage of the
saddle's ladder (radius, grid, Newton and Krylov iterations, wall time, memory, E, residual, the
unstable mode's curvature), both traced branches (points, Newton iterations a point, Krylov a
Newton iteration, wall time) and the path's summary (saddle, barriers, neck, protein force).
The benchmark of the ladder and the trace: run it on input/fusion_paper.opts, or on a smaller
scene, and keep the tables in tools/report/.

usage: /usr/bin/python3 tools/path_table.py RUN_DIR
"""
import csv
import glob
import json
import os
import sys


def main(run):
    print("| stage | R* | cells | iterations | Krylov / iteration | wall s | peak MB | E | residual | rho |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    s0 = json.load(open(os.path.join(run, "stage_00", "summary.json")))
    print("| 0 (string, %d images) | | %s | %d | | %.1f + %.1f | | %.10f | %.1e | %s |" % (
        s0["images"], "x".join(map(str, s0["cells"])), s0["iterations"], s0["wall_s"], s0["setup_s"], s0["E_saddle"],
        s0["saddle_residual"], s0["saddle_eigenvalues"][0] if s0["saddle_eigenvalues"] else "-"))
    for d in sorted(glob.glob(os.path.join(run, "stage_[0-9][0-9]")))[1:]:
        s = json.load(open(os.path.join(d, "summary.json")))
        print("| %d | %g | %dx%d | %d | %.0f | %.1f | %.0f | %.10f | %.1e | %.3e |" % (
            s["stage"], s["R"], s["cells"][0], s["cells"][1], s["iterations"], s["krylov"] / max(1, s["iterations"]), s["wall_s"],
            s.get("peak_rss_mb", float("nan")), s["E"], s["residual"], s["rho"]))
    print()
    print("| branch | points | Newton / point (max) | Krylov / Newton | wall s | its minimum's E |")
    print("|---|---|---|---|---|---|")
    for b in (0, 1):
        path = os.path.join(run, "branch_%d.csv" % b)
        if not os.path.exists(path):
            print("| %d | (not traced yet) | | | | |" % b)
            continue
        rows = list(csv.DictReader(open(path)))
        pts = [r for r in rows if r["end"] == "0"]
        its = [int(r["newton_its"]) for r in pts]
        kry = sum(int(r["krylov_its"]) for r in pts)
        print("| %d | %d | %.2f (%d) | %.0f | %.1f | %.10f |" % (b, len(pts), sum(its) / len(its), max(its), kry / max(1, sum(its)),
                                                            sum(float(r["wall_s"]) for r in rows), float(rows[-1]["E"])))
    if not os.path.exists(os.path.join(run, "summary.json")):
        return  # the path is not joined yet: no summary
    s = json.load(open(os.path.join(run, "summary.json")))
    print()
    keys = ["E_start", "E_end", "E_saddle", "barrier_forward", "barrier_backward", "barrier_forward_kT", "barrier_backward_kT",
            "saddle_index", "saddle_eigenvalues", "E_G_neck_max", "neck_r0", "delta_r_nm", "f_p_pN", "A0", "V0", "path_s", "wall_s"]
    print("| " + " | ".join(keys) + " |")
    print("|" + "---|" * len(keys))
    print("| " + " | ".join(str(s.get(k)) for k in keys) + " |")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
