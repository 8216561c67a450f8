#!/usr/bin/python3
"""The paper's figures of a `vesicle string` folder, as PNG files in DIR/figures/:
energy.png (Figure 1: E, E_B and E_G along the path, A and V held; a traced path's points too),
shapes.png (the membrane phi = 0 of images along the path), forces.png (Figure 2: the force field f
on the membrane over its normal component, phi below, for the images around the saddle), neck.png
(Figure 3: the neck's Gaussian energy, phase field against the sharp formula) and protein.png
(Figure 4: Delta E, its slope and f_p against the neck radius, the image on a second axis).
Axisymmetric (r, z) strings.

usage: /usr/bin/python3 tools/plot_string.py DIR
"""
import csv
import json
import math
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def table(path):
    rows = list(csv.DictReader(open(path)))
    return {k: np.array([float(r[k]) if r[k] != "" else math.nan for r in rows]) for k in rows[0]} if rows else {}


def grid(dset):
    a = dset.attrs
    n = [int(a["cells0"]), int(a["cells1"])]
    L = [float(a["domain0"]), float(a["domain1"])]
    h = [L[0] / n[0], L[1] / n[1]]
    return (np.arange(n[0]) + 0.5) * h[0], (np.arange(n[1]) + 0.5) * h[1]


def mirrored(z, a, plane, odd=False):
    """The full z range of a half-domain field (the z = 0 plane's mirror image below it)."""
    if not plane:
        return z, a
    return np.concatenate([-z[::-1], z]), np.concatenate([(-a if odd else a)[::-1], a], axis=0)


def symmetric(d):
    """The run's lower z wall is a symmetry plane (`-symmetry z` in its run.opts): only then is the
    field the upper half of the shapes, mirrored below z = 0 to draw them whole."""
    words = open(os.path.join(d, "run.opts")).read().split()
    return any(w == "-symmetry" and i + 1 < len(words) and "z" in words[i + 1].split(",") for i, w in enumerate(words))


def traced_points(d, s):
    """A traced path's points (its branch_B.csv), alpha and E, the saddle between the branches:
    denser than the images where the path is short in L2 and steep in E (the neck's pinch). The
    arc length is summed from the chords, each side scaled to the images' (the saddle at
    saddle_alpha); the start's branch is the one that ends at E_start."""
    rows = []
    for b in (0, 1):
        path = os.path.join(d, "branch_%d.csv" % b)
        if s.get("path") != "trace" or not os.path.exists(path):
            return None
        rows.append(table(path))
    start = 0 if abs(rows[0]["E"][-1] - s["E_start"]) <= abs(rows[1]["E"][-1] - s["E_start"]) else 1
    lo, hi = rows[start], rows[1 - start]
    a0, clo, chi = s["saddle_alpha"], np.cumsum(lo["chord"]), np.cumsum(hi["chord"])
    alpha = np.concatenate([(a0 * (1 - clo / clo[-1]))[::-1], [a0], a0 + (1 - a0) * chi / chi[-1]])
    E = np.concatenate([lo["E"][::-1], [s["E_saddle"]], hi["E"]])
    return alpha, E


def energy(d, m, s):
    fig, ax = plt.subplots(2, 1, figsize=(7, 7), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    ax[0].plot(m["alpha"], m["E"], "o-", label="E")
    ax[0].plot(m["alpha"], m["E_B"], "s-", label="E_B (bending)")
    ax[0].plot(m["alpha"], m["E_G"], "^-", label="E_G (Gaussian)")
    ax[0].axvline(s["saddle_alpha"], color="gray", ls=":", label="saddle %.4f" % s["E_saddle"])
    traced = traced_points(d, s)
    if traced is not None:
        ax[0].plot(traced[0], traced[1], "-", color="black", lw=0.8, label="E, the %d traced points" % len(traced[0]))
    ax[0].set_ylabel("energy (8 pi k)")
    ax[0].legend()
    ax[0].set_title("minimal energy path: barriers %.4f forward, %.4f backward (%.0f, %.0f k_BT)"
                    % (s["barrier_forward"], s["barrier_backward"], s["barrier_forward_kT"], s["barrier_backward_kT"]), fontsize=10)
    ax[1].plot(m["alpha"], m["A"] / s["A0"] - 1, "o-", label="A / A0 - 1")
    ax[1].plot(m["alpha"], m["V"] / s["V0"] - 1, "s-", label="V / V0 - 1")
    ax[1].set_ylabel("constraint error")
    ax[1].set_xlabel("alpha (equal L2 arc length)")
    ax[1].legend()
    fig.tight_layout()
    return fig


def shapes(d, m, s):
    plane = symmetric(d)
    with h5py.File(os.path.join(d, "string.h5"), "r") as f:
        n = len(m["image"])
        r, z = grid(f["image_000"])
        picks = sorted(set(np.linspace(0, n - 1, min(n, 8)).round().astype(int)) | {s["saddle_image"]})
        fig, ax = plt.subplots(1, len(picks), figsize=(1.6 * len(picks) + 1, 4.5), sharey=True)
        for a, i in zip(np.atleast_1d(ax), picks):
            zz, phi = mirrored(z, f["image_%03d" % i][...], plane)
            a.contourf(r, zz, phi, levels=[0, 2], colors=["#9ecae1"])
            a.contour(r, zz, phi, levels=[0], colors="k", linewidths=1)
            a.contour(-r, zz, phi, levels=[0], colors="k", linewidths=1)
            a.set_aspect("equal")
            a.set_title("i = %d%s" % (i, " (saddle)" if i == s["saddle_image"] else ""), fontsize=9)
            a.set_xlabel("r (eps)")
        np.atleast_1d(ax)[0].set_ylabel("z (eps)")
    fig.suptitle("the membrane phi = 0 along the path (fusion left to right, fission right to left)", fontsize=10)
    fig.tight_layout()
    return fig


def forces(d, m, s):
    n, k = len(m["image"]), s["saddle_image"]
    picks = [i for i in (k - 2, k - 1, k + 1, k + 3) if 0 <= i < n]
    fig, ax = plt.subplots(1, len(picks), figsize=(3.4 * len(picks), 5.5))
    half = symmetric(d)  # the upper half above its mirror (phi drawn there); else the whole field
    with h5py.File(os.path.join(d, "string.h5"), "r") as fs, h5py.File(os.path.join(d, "forces.h5"), "r") as ff:
        r, z = grid(fs["image_000"])
        for a, i in zip(np.atleast_1d(ax), picks):
            phi, fv, fn = fs["image_%03d" % i][...], ff["force_%03d" % i][...], ff["force_normal_%03d" % i][...]
            zz, phim = mirrored(z, phi, True)
            _, fnm = mirrored(z, fn, True)
            _, fr = mirrored(z, fv[..., 0], True)
            _, fz = mirrored(z, fv[..., 1], True, odd=True)
            if not half:
                zz, phim, fnm, fr, fz = z, phi, fn, fv[..., 0], fv[..., 1]
            R, Z = np.meshgrid(r, zz)
            top, bot = (Z >= 0, Z < 0) if half else (Z == Z, Z != Z)
            lim = np.max(np.abs(fnm)) or 1
            c = a.contourf(R, np.where(top, Z, np.nan), np.where(top, fnm, np.nan), levels=np.linspace(-lim, lim, 21), cmap="RdBu_r")
            a.contourf(R, np.where(bot, Z, np.nan), np.where(bot, phim, np.nan), levels=np.linspace(-1, 1, 11), cmap="Greys", extend="both")
            cs = a.contour(R, Z, phim, levels=[0], colors="k", linewidths=1)
            # arrows on the membrane: points of the phi = 0 contour, f of the nearest cell, the
            # largest arrow 3 eps long
            pts = np.concatenate([p for p in cs.allsegs[0] if len(p)]) if any(len(p) for p in cs.allsegs[0]) else np.zeros((0, 2))
            pts = pts[:: max(1, len(pts) // 40)]
            hr, hz = r[1] - r[0], zz[1] - zz[0]
            ii = np.clip(np.round(pts[:, 0] / hr - 0.5).astype(int), 0, len(r) - 1)
            jj = np.clip(np.round((pts[:, 1] - zz[0]) / hz).astype(int), 0, len(zz) - 1)
            ur, uz = fr[jj, ii], fz[jj, ii]
            fm = float(np.max(np.hypot(ur, uz))) if len(pts) else 0
            if fm > 0:
                q = a.quiver(pts[:, 0], pts[:, 1], ur, uz, color="darkgreen", angles="xy", scale_units="xy", scale=fm / 3, width=0.012)
                a.quiverkey(q, 0.55, 1.03, fm, "%.1e" % fm, labelpos="E", coordinates="axes", fontproperties={"size": 8})
            a.set_aspect("equal")
            a.set_title("i = %d" % i, fontsize=9, loc="left")
            a.set_xlabel("r (eps)")
            cb = fig.colorbar(c, ax=a, orientation="horizontal", pad=0.12, label="f . n (8 pi k / eps^4)", ticks=[-lim, 0, lim], format="%.1e")
            cb.ax.tick_params(labelsize=8)
        np.atleast_1d(ax)[0].set_ylabel("z (eps)")
    fig.suptitle("force field f = -(dEbar/dphi) grad phi on the membrane (arrows); its normal component" + (" above, phi below" if half else ""), fontsize=10)
    fig.tight_layout()
    return fig


def neck(d, m, s):
    fig, ax = plt.subplots(figsize=(7, 4.5))
    i = m["image"]
    ax.plot(i, m["E_G_neck"], "-", lw=2, label="phase field, Eq. (neck_energy)")
    ax.plot(i, m["E_G_neck_sharp"], "o--", label="sharp, from the phi = 0 contour: sqrt(1 - (r(Z)/R_n)^2) / 2")
    ax.axvline(s["saddle_image"], color="gray", ls=":", label="saddle")
    ax.set_xlabel("image i")
    ax.set_ylabel("E_G of the neck (8 pi k)")
    ax.legend()
    ax.set_title("the neck's Gaussian energy along the path", fontsize=10)
    fig.tight_layout()
    return fig


def protein(d, m, s):
    pc = table(os.path.join(d, "forces.csv"))
    fig, ax = plt.subplots(figsize=(7, 5))
    if not pc:
        ax.text(0.5, 0.5, "no fission branch (no neck at the saddle or at either end)", ha="center", transform=ax.transAxes)
        return fig
    r = pc["neck_r_nm"]
    ax.plot(r, pc["dE_kT"], "s-", color="tab:red", label="Delta E = E(r_0) - E(r_n)")
    ax.set_xlabel("neck radius r_n (nm, eps = %.4g nm)" % s["eps_nm"])
    ax.set_ylabel("Delta E (k_BT, k = %g k_BT)" % s["kappa_kT"], color="tab:red")
    a2 = ax.twinx()
    a2.plot(r, pc["slope_pN"], "^-", color="tab:orange", label="d Delta E / d r_n")
    a2.plot(r, pc["f_p_pN"], "o-", color="tab:blue", label="f_p = Delta E / (r_n - r_0)")
    a2.set_ylabel("force (pN)")
    top = ax.secondary_xaxis("top", functions=(lambda x: np.interp(x, r, pc["image"]), lambda i: np.interp(i, pc["image"], r)))
    top.set_xlabel("image i")
    lines = ax.get_legend_handles_labels()[0] + a2.get_legend_handles_labels()[0]
    ax.legend(lines, [l.get_label() for l in lines], loc="upper left", fontsize=9)
    ax.set_title("fission: delta r = %.2f nm, f_p = %.1f pN" % (s["delta_r_nm"], s["f_p_pN"]), fontsize=10, pad=28)
    fig.tight_layout()
    return fig


def main():
    if len(sys.argv) != 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        sys.exit(0 if len(sys.argv) == 2 else 2)
    d = sys.argv[1]
    for need in ("mep.csv", "summary.json", "string.h5", "forces.h5"):
        if not os.path.exists(os.path.join(d, need)):
            sys.exit("plot_string.py: %s has no %s (not a finished vesicle string folder)" % (d, need))
    m, s = table(os.path.join(d, "mep.csv")), json.load(open(os.path.join(d, "summary.json")))
    if s.get("geometry") != "axisymmetric":
        sys.exit("plot_string.py: the figures are drawn for axisymmetric (r, z) strings; this one is %s" % s.get("geometry"))
    os.makedirs(os.path.join(d, "figures"), exist_ok=True)
    for name, make in (("energy", energy), ("shapes", shapes), ("forces", forces), ("neck", neck), ("protein", protein)):
        fig = make(d, m, s)
        path = os.path.join(d, "figures", name + ".png")
        fig.savefig(path, dpi=110)
        plt.close(fig)
        print("wrote", path)


if __name__ == "__main__":
    main()
