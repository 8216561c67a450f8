#!/usr/bin/python3
"""How far one computed path lies from another on the same grid: every image of RUN_A's string.h5
against the polyline through RUN_B's images, in the volume-weighted L2 norm the path is measured
in, relative to B's length; and the two summaries' saddle and barriers side by side. For the
trace's settings (-trace_theta, -trace_ell) against a finer trace, or a trace against a string.

usage: /usr/bin/python3 tools/path_compare.py RUN_A RUN_B
"""
import json
import os
import sys

import h5py
import numpy as np


def images(run):
    with h5py.File(os.path.join(run, "string.h5"), "r") as f:
        names = sorted(k for k in f if k.startswith("image_"))
        return [f[k][...] for k in names], dict(f[names[0]].attrs)


def weights(attrs, shape):
    """2 pi r dr dz per r-z cell, twice for the plane z = 0 (the model's weight, symmetry included)."""
    nr, nz = int(attrs["cells0"]), int(attrs["cells1"])
    hr, hz = float(attrs["domain0"]) / nr, float(attrs["domain1"]) / nz
    r = (np.arange(nr) + 0.5) * hr
    w = np.tile(2 * np.pi * r * hr * hz * 2, (nz, 1))
    if w.shape != shape:
        sys.exit("path_compare: an r-z run with the plane z = 0 expected (image shape %s)" % (shape,))
    return w


def distance_to_polyline(y, P, w):
    """The L2 (weight w) distance of y to the polyline through the points P."""
    best = np.inf
    for a, b in zip(P[:-1], P[1:]):
        d, e = b - a, y - a
        dd, ed = np.sum(w * d * d), np.sum(w * e * d)
        t = min(max(ed / dd, 0.0), 1.0) if dd > 0 else 0.0
        best = min(best, np.sum(w * (e - t * d) ** 2))
    return np.sqrt(max(best, 0.0))


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    a, b = sys.argv[1:]
    A, attrs = images(a)
    B, _ = images(b)
    w = weights(attrs, A[0].shape)
    length = sum(np.sqrt(np.sum(w * (q - p) ** 2)) for p, q in zip(B[:-1], B[1:]))
    dist = [distance_to_polyline(y, B, w) / length for y in A]
    sa, sb = (json.load(open(os.path.join(r, "summary.json"))) for r in (a, b))
    print("| | %s | %s |\n|---|---|---|" % (a, b))
    for k in ("E_saddle", "barrier_forward", "barrier_backward", "E_start", "E_end"):
        print("| %s | %.10f | %.10f |" % (k, sa[k], sb[k]))
    print("\nA's %d images from B's path (%d images, length %.6g), relative to its length: largest %.3e (image %d), median %.3e"
          % (len(A), len(B), length, max(dist), int(np.argmax(dist)), float(np.median(dist))))


if __name__ == "__main__":
    main()
