#!/usr/bin/python3
"""Plots of a `vesicle relax` folder: energies, residual and topology against time (run.png),
and the final field phi with its membrane phi = 0 (final.png; the newest snapshot while the run
is still going), next to the run's files.

usage: /usr/bin/python3 tools/plot_run.py DIR
"""
import csv
import glob
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_log(folder):
    rows = list(csv.DictReader(open(os.path.join(folder, "log.csv"))))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def plot_log(folder, log):
    fig, ax = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    for key in ("E", "E_B", "E_G"):
        ax[0].plot(log["t"], log[key], label=key)
    ax[0].set_ylabel("energy (8 pi k)")
    ax[0].legend()
    ax[1].semilogy(log["t"], log["residual"])
    ax[1].set_ylabel("residual (L2)")
    ax[2].plot(log["t"], log["euler"])
    ax[2].set_ylabel("Euler characteristic")
    ax[2].set_xlabel("t*")
    fig.suptitle(os.path.basename(os.path.abspath(folder)))
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "run.png"), dpi=100)


def plot_field(folder):
    path = os.path.join(folder, "final.h5")
    if not os.path.exists(path):
        snaps = sorted(glob.glob(os.path.join(folder, "snap_*.h5")))
        if not snaps:
            return
        path = snaps[-1]
    with h5py.File(path, "r") as f:
        phi = f["phi"][()]
        L = [f["phi"].attrs["domain%d" % d] for d in range(phi.ndim)][::-1]  # (z, y, x) order
    if phi.ndim == 3:  # the plane through the lower y wall
        phi, L = phi[:, 0, :], [L[0], L[2]]
    fig, ax = plt.subplots(figsize=(5, 5 * L[0] / L[1] if L[1] else 5))
    ax.imshow(phi, origin="lower", extent=(0, L[1], 0, L[0]), cmap="coolwarm", vmin=-1, vmax=1)
    ax.contour(np.linspace(0, L[1], phi.shape[1]), np.linspace(0, L[0], phi.shape[0]), phi, [0], colors="k")
    ax.set_xlabel("r or x (eps)")
    ax.set_ylabel("z (eps)")
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "final.png"), dpi=100)


def main():
    if len(sys.argv) != 2 or not os.path.exists(os.path.join(sys.argv[1], "log.csv")):
        sys.exit("usage: plot_run.py DIR (a vesicle relax folder with log.csv and final.h5)")
    plot_log(sys.argv[1], read_log(sys.argv[1]))
    plot_field(sys.argv[1])
    print("wrote %s and %s" % (os.path.join(sys.argv[1], "run.png"), os.path.join(sys.argv[1], "final.png")))


if __name__ == "__main__":
    main()
