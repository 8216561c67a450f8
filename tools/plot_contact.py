#!/usr/bin/python3
"""The contact line of adhered r-z vesicles against the sharp limit: the meridian's curvature over
sqrt(2 W / k) near the contact line (phase field, sharp, and the sharp one with the contact
layer of tools/contact_layer.py), and E_pf - E_sharp with and without the layer against lambda.

usage: /usr/bin/python3 tools/plot_contact.py RUN [RUN ...] --out FILE.png
Each RUN is a relax run of an adhered vesicle, as for `tools/sharp_adhesion.py --compare RUN`.
"""
import argparse
import math
import pathlib
import sys

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import contact_layer  # noqa: E402
import sharp_adhesion  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("runs", nargs="+", type=pathlib.Path)
    ap.add_argument("--out", type=pathlib.Path, required=True)
    a = ap.parse_args()
    for run in a.runs:
        if not (run / "final.h5").exists() or not (run / "summary.json").exists():
            sys.exit("plot_contact.py: %s: no final.h5 or summary.json (expected a finished relax run)" % run)
        if not float(sharp_adhesion.adhesion_W(run)) > 0:
            sys.exit("plot_contact.py: %s: -adhesion is 0 or not set (expected an adhered run)" % run)
    if not a.out.parent.is_dir():
        sys.exit("plot_contact.py: --out: %s is not a folder" % a.out.parent)
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    lam, dE, rest = [], [], []
    for run in sorted(a.runs, key=lambda r: sharp_adhesion.read_run(r)[0]["A"]):
        out, sh = sharp_adhesion.compare(run, quiet=True)
        summ, W, r, z = sharp_adhesion.read_run(run)
        R, w, rc = out["R"], out["w"], out["rc_sharp"]
        C = math.sqrt(2 * w) / R
        s_pf, _, _, _, k_pf = sharp_adhesion.curvature_of(run / "final.h5", r, z)
        s_sh, _, _, _, k_sh = sh.meridian(20000)
        s = np.linspace(rc - 2 / C, rc + 2 / C, 600)
        x = (s - rc) * C
        line, = ax[0].plot(x, np.interp(s, s_pf, k_pf) / C, label="R = %.0f eps" % R)
        k_l = contact_layer.composite_curvature(s, s_sh * R, k_sh / R, rc, C, out["range"])
        ax[0].plot(x, k_l / C, "--", color=line.get_color(), lw=1)
        lam.append(1 / R), dE.append(-out["dE"]), rest.append(-out["dE_rest"])
    ax[0].plot(x, np.where(x > 0, np.interp(s, s_sh * R, k_sh / R) / C, 0), "k-", lw=1, label="sharp (the last run's v, w)")
    ax[0].set_xlabel("(s - s_c) / R1, R1 = (2 W / k)^(-1/2)")
    ax[0].set_ylabel("meridian curvature / sqrt(2 W / k)")
    ax[0].set_title("phase field (solid), sharp + layer (dashed)")
    ax[0].legend(fontsize=8)
    if min(dE + rest) <= 0:
        print("plot_contact: a run's E_sharp - E_pf or its rest is not positive: left off the log-log plot", file=sys.stderr)
    ax[1].loglog(lam, dE, "o-", label="E_sharp - E_pf")
    ax[1].loglog(lam, rest, "s-", label="less the layer's lambda^(1/2) term")
    ref = np.array(lam)
    ax[1].loglog(ref, dE[0] * np.sqrt(ref / ref[0]), "k:", lw=1, label="lambda^(1/2)")
    ax[1].loglog(ref, rest[0] * ref / ref[0], "k--", lw=1, label="lambda")
    ax[1].set_xlabel("lambda = eps / R")
    ax[1].set_ylabel("8 pi k")
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print("plot_contact: wrote %s (%d runs)" % (a.out, len(a.runs)))


if __name__ == "__main__":
    main()
