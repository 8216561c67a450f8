#!/usr/bin/python3
"""Several minimal energy paths beside each other: E - E_start along the arc length of each run's
mep.csv (left), and each saddle's membrane, the phi = 0 contour of saddle.h5 mirrored about the
axis (right; a run with the symmetry plane z = 0 drawn whole). For paths of different scenes at one size (a vesicle fusing with a flat membrane
beside two vesicles fusing), or one scene on several grids or boxes. Axisymmetric (r, z) runs.

usage: /usr/bin/python3 tools/plot_paths.py OUT.png RUN[:LABEL] RUN[:LABEL] ...
"""
import csv
import json
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_string import symmetric  # noqa: E402  (a run with the symmetry plane z = 0)


def path_energy(run):
    rows = list(csv.DictReader(open(os.path.join(run, "mep.csv"))))
    return np.array([float(r["alpha"]) for r in rows]), np.array([float(r["E"]) for r in rows])


def saddle_field(run):
    with h5py.File(os.path.join(run, "saddle.h5"), "r") as f:
        d = f["phi"]
        if d.attrs["geometry"] != b"axisymmetric":
            sys.exit(f"plot_paths: {run}: r-z runs only")
        nr, nz = int(d.attrs["cells0"]), int(d.attrs["cells1"])
        lr, lz = float(d.attrs["domain0"]), float(d.attrs["domain1"])
        return (np.arange(nr) + 0.5) * lr / nr, (np.arange(nz) + 0.5) * lz / nz, d[...]


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__.strip().splitlines()[-1])
    out, runs = argv[0], [a.split(":", 1) if ":" in a else [a, os.path.basename(a.rstrip("/"))] for a in argv[1:]]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.5), gridspec_kw={"width_ratios": [1.3, 1]})
    x0 = None  # each saddle beside the last, a few eps apart
    for k, (run, label) in enumerate(runs):
        s = json.load(open(os.path.join(run, "summary.json")))
        a, e = path_energy(run)
        c = f"C{k}"
        ax.plot(a, e - s["E_start"], "o-", ms=3, color=c,
                label=f"{label}: fusion {s['barrier_forward']:.4f}, fission {s['barrier_backward']:.4f}")
        ax.plot([s["saddle_alpha"]], [s["E_saddle"] - s["E_start"]], "*", ms=12, color=c)
        r, z, phi = saddle_field(run)
        if symmetric(run):  # drawn whole: the mirror image below z = 0, then the pair lifted to z > 0
            z, phi = np.concatenate([-z[::-1], z]) + z[-1], np.concatenate([phi[::-1], phi])
        rr = np.concatenate([-r[::-1], r])
        x0 = 0 if x0 is None else x0 + r[-1] + 4
        bx.contour(rr + x0, z, np.hstack([phi[:, ::-1], phi]), levels=[0], colors=c)
        bx.text(x0, z[-1], label, ha="center", va="top", color=c, fontsize=8)
        x0 += r[-1]
    ax.set_xlabel("arc length alpha")
    ax.set_ylabel("E - E_start (8 pi k)")
    ax.axhline(0, color="0.7", lw=0.8)
    ax.legend(fontsize=8)
    ax.set_title("the paths (star: the saddle)")
    bx.set_aspect("equal")
    bx.set_xlabel("r (eps), each mirrored about its axis")
    bx.set_ylabel("z (eps)")
    bx.set_title("the saddles, phi = 0")
    fig.tight_layout()
    tmp = out + ".part.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, out)
    print(f"plot_paths: {out}")


if __name__ == "__main__":
    main(sys.argv[1:])
