#!/usr/bin/python3
"""The state of a relax run where one logged quantity first reaches a value.

A published figure quoted at a run's final time is a point on the relaxation path, not its end;
this reads log.csv, finds the first step where COLUMN crosses VALUE, and prints every column
interpolated linearly between the two rows around it (for example the torus' E_B where E_G
reaches the paper's -0.04813).
usage: /usr/bin/python3 tools/path_point.py RUN_DIR COLUMN VALUE
"""
import argparse
import csv
import pathlib
import sys


def crossing(rows, column, value):
    """The interpolated row where `column` first reaches `value`, or None if it never does."""
    x = [float(r[column]) for r in rows]
    for i in range(1, len(x)):
        if (x[i - 1] - value) * (x[i] - value) <= 0 and x[i] != x[i - 1]:
            w = (value - x[i - 1]) / (x[i] - x[i - 1])
            return {k: float(rows[i - 1][k]) + w * (float(rows[i][k]) - float(rows[i - 1][k])) for k in rows[i]}
    return None


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=pathlib.Path)
    parser.add_argument("column", help="a log.csv column, e.g. E_G")
    parser.add_argument("value", type=float)
    args = parser.parse_args()
    with open(args.run / "log.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows or args.column not in rows[0]:
        sys.exit("path_point: %s has no column '%s'" % (args.run / "log.csv", args.column))
    row = crossing(rows, args.column, args.value)
    if row is None:
        sys.exit("path_point: %s never reaches %g (from %s to %s)" % (args.column, args.value, rows[0][args.column], rows[-1][args.column]))
    for k in ("step", "t", "E", "E_B", "E_G", "A", "V", "residual"):
        print("%-8s %.10g" % (k, row[k]))


if __name__ == "__main__":
    main()
