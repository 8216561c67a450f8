#!/usr/bin/python3
"""Plots of the benchmark report: error against run time, log-log, one panel per case.

usage: /usr/bin/python3 tools/plot_bench.py DIR   (reads DIR/energy.csv and DIR/accuracy.csv,
writes DIR/energy.png and DIR/accuracy.png; a missing CSV is skipped)
"""
import csv
import math
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)

COLORS = {"e2": "tab:orange", "c4": "tab:blue", "spectral": "tab:green"}
FLOOR = 1e-16  # errors at round-off are drawn here so the log axis keeps them


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def panel(ax, rows, time_key, series, title):
    """One case: error against time for each scheme; series = [(error key, marker, label)]."""
    for scheme, color in COLORS.items():
        mine = sorted((r for r in rows if r["scheme"] == scheme), key=lambda r: float(r[time_key]))
        for key, marker, label in series:
            x = [float(r[time_key]) for r in mine]
            y = [max(float(r[key]), FLOOR) for r in mine]
            if x:
                ax.loglog(x, y, marker=marker, color=color, mfc=color if marker == "o" else "none",
                          label=f"{scheme} {label}")
    ax.set_title(title, fontsize=9)
    ax.grid(True, which="both", alpha=0.3)


def energy_plot(directory):
    rows = read(directory / "energy.csv")
    cases = list(dict.fromkeys(r["case"] for r in rows))
    cols = 3
    fig, axes = plt.subplots(math.ceil(len(cases) / cols), cols, figsize=(12, 3.6 * math.ceil(len(cases) / cols)),
                             squeeze=False)
    for ax, case in zip(axes.flat, cases):
        panel(ax, [r for r in rows if r["case"] == case], "wall_ms",
              [("err_E_B", "o", "E_B"), ("err_E_G", "s", "E_G")], case)
        ax.set_xlabel("wall time of one evaluation [ms]")
        ax.set_ylabel("|error| [8 pi k]")
    for ax in list(axes.flat)[len(cases):]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7)
    fig.suptitle("vesicle energy: error against run time (filled: E_B, open: E_G)")
    fig.tight_layout()
    fig.savefig(directory / "energy.png", dpi=110)


def accuracy_plot(directory):
    rows = read(directory / "accuracy.csv")
    fig, ax = plt.subplots(figsize=(6, 4.5))
    panel(ax, rows, "wall_s", [("err_E", "o", "E"), ("err_E_G", "s", "E_G")], rows[0]["case"])
    ax.set_xlabel("wall time to steady state [s]")
    ax.set_ylabel("|error| [8 pi k]")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(directory / "accuracy.png", dpi=110)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__.strip())
    directory = pathlib.Path(sys.argv[1])
    for name, plot in (("energy.csv", energy_plot), ("accuracy.csv", accuracy_plot)):
        if (directory / name).is_file():
            plot(directory)
            print(f"plot_bench: wrote {directory / name.replace('.csv', '.png')}")


if __name__ == "__main__":
    main()
