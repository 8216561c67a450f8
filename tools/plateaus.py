#!/usr/bin/python3
"""The Gaussian energy's staircase in a relax run: plateaus of E_G and the jump between them.

A division changes the Euler characteristic by 2 and E_G by k_G/k * 0.5 (8 pi k units; -0.5 for
k_G = -k); divisions that overlap in time give a multiple. This reads log.csv, finds the plateaus
(runs of steps where E_G moves less than --flat per step), and prints each jump and the number of
divisions it is closest to.
usage: /usr/bin/python3 tools/plateaus.py RUN_DIR [--flat 2e-4] [--min-steps 20]
"""
import argparse
import csv
import pathlib


def plateaus(steps, eg, flat, min_steps):
    """(first step, last step, mean E_G) of every run of >= min_steps nearly constant rows."""
    found, start = [], 0
    for i in range(1, len(eg) + 1):
        if i == len(eg) or abs(eg[i] - eg[i - 1]) > flat:
            if i - start >= min_steps:
                seg = eg[start:i]
                found.append((steps[start], steps[i - 1], sum(seg[-5:]) / len(seg[-5:])))
            start = i
    return found


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=pathlib.Path)
    parser.add_argument("--flat", type=float, default=2e-4, help="largest |dE_G| per step on a plateau")
    parser.add_argument("--min-steps", type=int, default=20, help="shortest plateau in steps")
    args = parser.parse_args()
    with open(args.run / "log.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    steps = [int(r["step"]) for r in rows]
    eg = [float(r["E_G"]) for r in rows]
    found = plateaus(steps, eg, args.flat, args.min_steps)
    print("| plateau (steps) | E_G | jump | divisions | jump per division |")
    print("|---|---|---|---|---|")
    prev = None
    for first, last, value in found:
        if prev is None:
            print(f"| {first}-{last} | {value:.4f} | | | |")
        else:
            jump = value - prev
            n = round(abs(jump) / 0.5)
            per = f"{jump / n:.4f}" if n else "-"
            print(f"| {first}-{last} | {value:.4f} | {jump:+.4f} | {n} | {per} |")
        prev = value


if __name__ == "__main__":
    main()
