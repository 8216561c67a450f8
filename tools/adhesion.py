#!/usr/bin/python3
"""The contact of an r-z vesicle on the plate z = 0: its bound radius, bound area and the
meridian's curvature, read off the phi = 0 contour of a relax run's final.h5 (or any r-z field).

The bound part is the run of the contour, from the axis, that stays within `--band` eps of its
height at the axis; its edge is the contact line. The meridian's curvature is the curvature of
the field's level set, from a quintic spline of phi, at the contour's points (a smoothing spline
through the contour itself flattens the peak); its peak beyond the contact line is the contact
curvature, which the sharp-interface theory puts at sqrt(2 W / k) = sqrt(16 pi W) (Seifert and
Lipowsky 1990), W read from the run's run.opts. `--plot FILE.png` draws the contour and the curvature along it.
usage: /usr/bin/python3 tools/adhesion.py RUN_DIR [--band 0.5] [--plot FILE.png]
"""
import argparse
import math
import pathlib
import sys

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from scipy.interpolate import splev, splprep  # noqa: E402


def run_key(run, key):
    for line in (run / "run.opts").read_text().splitlines():
        parts = line.split()
        if parts and parts[0] == key:
            return parts[1]
    return None


def read_field(path):
    """phi and its cell centres r, z of an r-z field."""
    with h5py.File(path) as f:
        d = f["phi"]
        if d.attrs["geometry"] != b"axisymmetric":
            sys.exit("adhesion.py: %s is not an r-z field" % path)
        phi = d[:]
        L = (float(d.attrs["domain0"]), float(d.attrs["domain1"]))
    nz, nr = phi.shape
    return phi, (np.arange(nr) + 0.5) * L[0] / nr, (np.arange(nz) + 0.5) * L[1] / nz


def level_set_curvature(path, r, z):
    """The curvature in the r-z plane of phi's level set through each point (r, z): the
    meridian's, positive where the membrane bends toward the inside (phi > 0). phi is mirrored
    across the axis, where it is even."""
    from scipy.interpolate import RectBivariateSpline
    phi, rc, zc = read_field(path)
    m = 6
    sp = RectBivariateSpline(zc, np.r_[-rc[:m][::-1], rc], np.hstack([phi[:, :m][:, ::-1], phi]), kx=5, ky=5)
    pz, pr = sp.ev(z, r, dx=1), sp.ev(z, r, dy=1)
    pzz, prr, prz = sp.ev(z, r, dx=2), sp.ev(z, r, dy=2), sp.ev(z, r, dx=1, dy=1)
    return -(pz * pz * prr - 2 * pr * pz * prz + pr * pr * pzz) / (pr * pr + pz * pz) ** 1.5


def contour(path):
    """The phi = 0 contour (r, z), ordered from the axis, of the field in path."""
    phi, r, z = read_field(path)
    fig, ax = plt.subplots()  # its own figure: a caller's current axes stay clean
    cs = ax.contour(r, z, phi, levels=[0.0])
    plt.close(fig)
    seg = max(cs.allsegs[0], key=len)
    if seg[0][0] > seg[-1][0] or (abs(seg[0][0] - seg[-1][0]) < 1e-9 and seg[0][1] > seg[-1][1]):
        seg = seg[::-1]
    return seg[:, 0], seg[:, 1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=pathlib.Path)
    ap.add_argument("--band", type=float, default=0.5, help="eps: the bound part's height tolerance")
    ap.add_argument("--plot", type=pathlib.Path)
    a = ap.parse_args()
    field = a.run / "final.h5" if a.run.is_dir() else a.run
    W = float(run_key(a.run, "-adhesion") or "nan") if a.run.is_dir() else float("nan")
    r, z = contour(field)
    # start at the bottom point on the axis, follow the contour outwards
    i0 = int(np.argmin(z + 1e3 * r))
    r, z = r[i0:], z[i0:]
    tck, _ = splprep([r, z], s=len(r) * 1e-4)
    u = np.linspace(0, 1, 4000)
    x, y = splev(u, tck)
    kappa = level_set_curvature(field, x, y)
    bound = np.abs(y - y[0]) < a.band
    edge = int(np.argmin(bound)) if not bound.all() else len(bound) - 1
    rc = x[edge]
    top = edge + int(np.argmax(y[edge:]))
    peak = edge + int(np.argmax(kappa[edge:top])) if top > edge else edge
    C = math.sqrt(16 * math.pi * W)
    print("adhesion: %s: bound radius %.3f eps (within %.2g eps of z = %.3f at the axis), bound area %.2f eps^2"
          % (field, rc, a.band, y[0], math.pi * rc * rc))
    print("adhesion: the meridian's curvature peaks at %.5f per eps at r = %.3f, z = %.3f; sharp contact curvature sqrt(16 pi W) = %.5f (W = %g): ratio %.3f"
          % (kappa[peak], x[peak], y[peak], C, W, kappa[peak] / C))
    if a.plot:
        fig, ax = plt.subplots(1, 2, figsize=(10, 4))
        ax[0].plot(x, y, "k-")
        ax[0].plot([rc], [y[edge]], "ro", label="contact line")
        ax[0].set_aspect("equal")
        ax[0].set_xlabel("r (eps)")
        ax[0].set_ylabel("z (eps)")
        ax[0].legend()
        s = np.concatenate([[0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
        ax[1].plot(s, kappa, "k-", label="meridian curvature")
        if math.isfinite(C):
            ax[1].axhline(C, color="r", ls="--", label="sqrt(2 W / k)")
        ax[1].set_xlabel("arc length from the axis (eps)")
        ax[1].set_ylabel("curvature (1/eps)")
        ax[1].legend()
        fig.tight_layout()
        fig.savefig(a.plot, dpi=120)


if __name__ == "__main__":
    main()
