#!/usr/bin/python3
"""The fusion path's physics at several R*, beside the paper's (its Figure 2 and Discussion,
R* = 87.5): one Markdown table, a column a run, and with -plot FILE.png each quantity against
lambda = eps / R* (the paper's value as a star at lambda = 1 / 87.5). A run is a folder of
`vesicle string` (traced or a string) with summary.json and run.opts; R* is its -shape0_radius.

usage: /usr/bin/python3 tools/physics_table.py RUN_DIR... [-plot FILE.png]
"""
import json
import os
import sys

# the paper's values (energies in 8 pi k; nm and pN at eps = 5/6 nm, k = 20 k_BT)
PAPER = {"R": 87.5, "E_start": 1.0, "E_end": 1.12, "E_saddle": 1.45, "fusion_separated": 0.45,
         "barrier_backward": 0.33, "E_G_neck_max": 0.5, "delta_r_nm": 37.4, "f_p_pN": 18.2}

ROWS = [  # key, label, format
    ("E_start", "E_start (the adhered pair)", "%.6f"),
    ("E_separated", "E of the pair drawn apart", "%.6f"),
    ("E_end", "E_end (the fused vesicle)", "%.6f"),
    ("E_saddle", "E_saddle", "%.6f"),
    ("barrier_forward", "fusion barrier from the adhered pair", "%.6f"),
    ("fusion_separated", "fusion barrier from the separated pair", "%.6f"),
    ("barrier_backward", "fission barrier (saddle - fused)", "%.6f"),
    ("E_G_neck_max", "largest E_G^neck", "%.4f"),
    ("neck_r0", "neck radius at the saddle (eps)", "%.3f"),
    ("delta_r_nm", "delta r (nm)", "%.1f"),
    ("f_p_pN", "f_p (pN)", "%.1f"),
    ("components", "components start -> end", "%s"),
    ("saddle_eigenvalues", "the saddle's two lowest eigenvalues", "%s"),
    ("cells", "cells", "%s"),
]


def radius(run):
    for line in open(os.path.join(run, "run.opts")):
        w = line.split()
        if len(w) == 2 and w[0] == "-shape0_radius":
            return float(w[1].split(",")[0])
    sys.exit("%s: no -shape0_radius in run.opts" % run)


def figures(run):
    s = json.load(open(os.path.join(run, "summary.json")))
    f = dict(s)
    f["R"] = radius(run)
    if "barrier_forward_separated" in s:
        f["fusion_separated"] = s["barrier_forward_separated"]
    f["components"] = "%s -> %s" % (s.get("components_start"), s.get("components_end"))
    eig = s.get("saddle_eigenvalues") or []
    f["saddle_eigenvalues"] = ", ".join("%.3e" % x for x in eig[:2])
    f["cells"] = "x".join(map(str, s["cells"]))
    return f


def cell(f, key, fmt):
    v = f.get(key)
    if v is None:
        return ""
    return fmt % v if fmt != "%s" else str(v)


def table(runs):
    cols = sorted((figures(r) for r in runs), key=lambda f: f["R"])
    print("| | " + " | ".join("R* = %g" % f["R"] for f in cols) + " | paper, R* = 87.5 |")
    print("|---|" + "---|" * (len(cols) + 1))
    for key, label, fmt in ROWS:
        paper = PAPER.get(key)
        print("| %s | %s | %s |" % (label, " | ".join(cell(f, key, fmt) for f in cols), "" if paper is None else "%g" % paper))
    return cols


def plot(cols, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    keys = [("E_saddle", "E_saddle"), ("fusion_separated", "fusion barrier, separated"), ("barrier_backward", "fission barrier"),
            ("E_G_neck_max", "largest E_G^neck (paper: below 0.5)"), ("delta_r_nm", "delta r (nm)"), ("f_p_pN", "f_p (pN)")]
    fig, axes = plt.subplots(2, 3, figsize=(11, 6), constrained_layout=True)
    for ax, (key, label) in zip(axes.flat, keys):
        pts = [(1 / f["R"], f[key]) for f in cols if f.get(key) is not None]
        if pts:
            ax.plot(*zip(*pts), "o-", label="vesicle")
        ax.plot([1 / PAPER["R"]], [PAPER[key]], "*", ms=12, label="paper")
        ax.set_xlabel("lambda = eps / R*")
        ax.set_title(label)
        ax.set_xlim(left=0)
    axes.flat[0].legend()
    fig.savefig(path, dpi=120)


def main(argv):
    out = None
    if "-plot" in argv:
        i = argv.index("-plot")
        out = argv[i + 1]
        argv = argv[:i] + argv[i + 2:]
    if not argv:
        sys.exit(__doc__)
    cols = table(argv)
    if out:
        plot(cols, out)


if __name__ == "__main__":
    main(sys.argv[1:])
