#!/usr/bin/python3
"""A solved phase field scaled up in size, as the first guess of a larger vesicle (continuation in R).

Reads phi from SRC.h5 (a vesicle field or checkpoint), stretches it by --scale about the origin
(the axis and the symmetry planes stay put; --pin ZS,ZD about the axis point z = ZS instead,
which lands at z = ZD: a pair's contact point, with no symmetry plane) onto the grid --cells /
--domain, and redraws the interface at the new size: with d = sqrt(2) atanh(phi) the signed
distance the source profile tanh(d / sqrt 2) encodes (in eps; |phi| clipped below 1), the new
field is tanh(scale d(x / scale) / sqrt 2), so the interface keeps its width eps while the shape
grows. d is linear across the interface, so its bilinear interpolation is accurate where the
profile matters. Only the start changes: the constraint targets are the caller's (-A0, -V0 of the
larger vesicle's own start).

With --scale 1 the same shape moves onto a finer grid. SRC may be a string's string.h5: then DST is
a folder, each image_NNN becomes DST/snap_NNN.h5 (the names a relax folder's snapshots have), and
`-init_path DST` takes them in order (a converged path refined as the first path of the finer
grid's string).

usage: /usr/bin/python3 tools/rescale_field.py SRC.h5 DST.h5 --scale 2 --cells NR,NZ --domain LR,LZ
       /usr/bin/python3 tools/rescale_field.py RUN/string.h5 DIR --scale 1 --cells NR,NZ --domain LR,LZ
The output holds /phi with the grid attributes -init checks (geometry, cellsN, domainN), and a
source's /mode (a saddle's unstable mode) interpolated as it is: a start for `-trace_from`.
"""
import os
import argparse
import sys

import h5py
import numpy as np

CLIP = 1 - 1e-12  # |phi| of the bulk; its atanh (14) is far beyond the profile's reach


def centers(n, length):
    return (np.arange(n) + 0.5) * length / n


def bilinear(f, xs, ys, x, y):
    """f[j, i] on the cell centres (xs[i], ys[j]) at the points (x, y); constant beyond the last
    centres (the walls are zero-flux: the field's normal derivative is zero there)."""
    def index(c, p):
        t = np.interp(p, c, np.arange(len(c)))  # clamps beyond the ends
        i0 = np.minimum(np.floor(t).astype(int), len(c) - 2)
        return i0, t - i0
    i0, a = index(xs, x)
    j0, b = index(ys, y)
    return ((1 - a) * (1 - b) * f[j0, i0] + a * (1 - b) * f[j0, i0 + 1] + (1 - a) * b * f[j0 + 1, i0]
            + a * b * f[j0 + 1, i0 + 1])


def rescale(ds, scale, cells, domain, pin=(0.0, 0.0)):
    """The field of dataset ds (with its grid attributes) on the target grid, and its geometry."""
    if ds.ndim != 2:
        sys.exit(f"rescale_field: {ds.file.filename}: {ds.name} is {ds.ndim}-dimensional; r-z (2D) fields only")
    phi = ds[...]
    src_cells = [int(ds.attrs[f"cells{d}"]) for d in range(2)]
    src_domain = [float(ds.attrs[f"domain{d}"]) for d in range(2)]
    d = np.sqrt(2) * np.arctanh(np.clip(phi, -CLIP, CLIP))
    r, z = np.meshgrid(centers(cells[0], domain[0]), centers(cells[1], domain[1]))
    ds_ = bilinear(d, centers(src_cells[0], src_domain[0]), centers(src_cells[1], src_domain[1]), r / scale, (z - pin[1]) / scale + pin[0])
    return np.tanh(scale * ds_ / np.sqrt(2)), ds.attrs["geometry"], src_cells


def interpolated(ds, scale, cells, domain, pin=(0.0, 0.0)):
    """A field that is no profile (a saddle's unstable mode): interpolated as it is, at x / scale."""
    src_cells = [int(ds.attrs[f"cells{d}"]) for d in range(2)]
    src_domain = [float(ds.attrs[f"domain{d}"]) for d in range(2)]
    r, z = np.meshgrid(centers(cells[0], domain[0]), centers(cells[1], domain[1]))
    return bilinear(ds[...], centers(src_cells[0], src_domain[0]), centers(src_cells[1], src_domain[1]), r / scale, (z - pin[1]) / scale + pin[0])


def write(path, phi, geometry, cells, domain, mode=None):
    with h5py.File(path, "w") as f:
        for name, data in (("phi", phi), ("mode", mode)):
            if data is None:
                continue
            o = f.create_dataset(name, data=data)
            o.attrs["geometry"] = np.bytes_(geometry)
            for k in range(2):
                o.attrs[f"cells{k}"] = cells[k]
                o.attrs[f"domain{k}"] = domain[k]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("src")
    ap.add_argument("dst")
    ap.add_argument("--scale", type=float, required=True)
    ap.add_argument("--cells", required=True, help="NR,NZ of the target grid")
    ap.add_argument("--domain", required=True, help="LR,LZ of the target grid")
    ap.add_argument("--pin", default="0,0", help="ZS,ZD: the axis point z = ZS of the source lands at z = ZD (default 0,0)")
    a = ap.parse_args()
    try:
        pin = tuple(float(c) for c in a.pin.split(","))
    except ValueError:
        pin = ()
    if len(pin) != 2:
        sys.exit("rescale_field: --pin: expected ZS,ZD (two heights on the axis, eps), got '%s'" % a.pin)
    cells = [int(c) for c in a.cells.split(",")]
    domain = [float(c) for c in a.domain.split(",")]
    if len(cells) != 2 or len(domain) != 2 or a.scale <= 0:
        sys.exit("rescale_field: expected --cells NR,NZ --domain LR,LZ (r-z fields) and --scale > 0")
    with h5py.File(a.src, "r") as f:
        images = sorted(k for k in f if k.startswith("image_"))
        if "phi" in f:
            phi, geometry, src = rescale(f["phi"], a.scale, cells, domain, pin)
            mode = interpolated(f["mode"], a.scale, cells, domain, pin) if "mode" in f else None
            write(a.dst, phi, geometry, cells, domain, mode)
            print(f"rescale_field: {a.src} ({src[0]} x {src[1]}) scaled {a.scale:g}-fold onto {cells[0]} x {cells[1]}: {a.dst}")
            return
        if not images:
            sys.exit(f"rescale_field: {a.src}: expected /phi (a field) or image_NNN datasets (a string's string.h5)")
        os.makedirs(a.dst, exist_ok=True)
        paths = []
        for name in images:
            phi, geometry, src = rescale(f[name], a.scale, cells, domain, pin)
            paths.append(os.path.join(a.dst, "snap_" + name[len("image_"):] + ".h5"))
            write(paths[-1], phi, geometry, cells, domain)
    print(f"rescale_field: {a.src}: {len(images)} images ({src[0]} x {src[1]}) scaled {a.scale:g}-fold onto {cells[0]} x {cells[1]}: {paths[0]} to {paths[-1]}; for the string: -init_path {a.dst}")


if __name__ == "__main__":
    main()
