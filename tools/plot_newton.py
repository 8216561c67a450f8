#!/usr/bin/python3
"""The capsule's E_B against lambda = eps/R, and the fit E_0 + a lambda + b lambda^2, from
tools/bench_newton.py's CSV (the converged rows at the sharp capsule's reduced volume).

usage: /usr/bin/python3 tools/plot_newton.py NEWTON.csv OUT.png
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__.strip())
    with open(sys.argv[1], newline="") as f:
        best = {}
        for r in csv.DictReader(f):  # as bench_newton's table
            if r["R"].isdigit() and r["method"].startswith("newton, v =") and r["status"] == "converged":
                best.setdefault(int(r["R"]), r)
        rows = [best[R] for R in sorted(best)]
    if len(rows) < 3:
        sys.exit("plot_newton: fewer than 3 converged Newton capsules in " + sys.argv[1])
    lam = np.array([1 / float(r["R"]) for r in rows])
    e = np.array([float(r["E_B"]) for r in rows])
    b, a, e0 = np.polyfit(lam, e, 2)
    x = np.linspace(0, lam.max() * 1.05, 100)
    fig, ax = plt.subplots(figsize=(5, 3.6))
    ax.plot(lam, e, "o", label="phase field (Newton, converged)")
    ax.plot(x, e0 + a * x + b * x * x, "-", label=f"fit: {e0:.5f} {a:+.4f} λ {b:+.3f} λ²")
    ax.plot([0], [e0], "s", label=f"E_0 = {e0:.5f} (sharp limit)")
    for r, l, v in zip(rows, lam, e):
        ax.annotate(f"R = {r['R']}", (l, v), textcoords="offset points", xytext=(4, 4), fontsize=8)
    ax.set_xlabel("λ = ε / R")
    ax.set_ylabel("E_B / (8 π k)")
    ax.set_title("capsule L = 1.753 R, k_G = 0, v = 0.9005: approach to the sharp limit", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=120)


if __name__ == "__main__":
    main()
