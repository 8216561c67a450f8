#!/usr/bin/python3
"""The fusion and fission barriers of string runs against their k_G patch's strength and size.

Reads each run folder's run.opts (-kG_patch0_radius, -kG_patch0_dkG, -kG_patch0_center) and
summary.json, prints a Markdown table (8 pi k and k_BT at the runs' kappa), and draws both barriers
against the change of k_G / k, one line per patch radius (a run whose fused end split again as it
relaxed has no fused minimum: an x at zero fission barrier); a run without a patch (or of strength 0) is
the dkG = 0 point of every line.
usage: /usr/bin/python3 tools/plot_kg_barriers.py RUN_DIR... [--out FIG.png]
"""
import argparse
import json
import pathlib
import sys


def read_opts(path):
    keys = {}
    for line in path.read_text().splitlines():
        parts = line.split("#", 1)[0].split()
        if parts:
            keys[parts[0]] = parts[1] if len(parts) > 1 else "true"
    return keys


def run_row(folder):
    d = pathlib.Path(folder)
    s, o = json.loads((d / "summary.json").read_text()), read_opts(d / "run.opts")
    patch = "-kG_patch0_type" in o and float(o.get("-kG_patch0_dkG", "0")) != 0  # strength 0: the constant
    return {"run": d.name, "radius": float(o.get("-kG_patch0_radius", "5")) if patch else None,
            "width": float(o.get("-kG_patch0_width", "1")) if patch else None,
            "center": o.get("-kG_patch0_center", "") if patch else "", "dkG": float(o.get("-kG_patch0_dkG", "0")) if patch else 0.0,
            "kG": float(o.get("-kG", "-1")), "status": s["status"], "index": s["saddle_index"], "forward": s["barrier_forward"],
            "backward": s["barrier_backward"], "kT": s["kappa_kT"], "neck_r0": s["neck_r0"], "iterations": s["iterations"],
            # both ends of one topology: an end left its state as it relaxed (the fused end split
            # again: both 2; the pair joined: both 1)
            "fused": s["components_start"] != s["components_end"], "joined": s["components_start"] == 1}


def table(rows):
    print("| run | patch radius, width | centre | dkG (k_G / k inside) | forward (8 pi k) | backward | forward (k_BT) | backward (k_BT) | saddle neck r_0 | index | iterations |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        kt = 8 * 3.141592653589793 * r["kT"]
        size = "%g, %g" % (r["radius"], r["width"]) if r["radius"] is not None else "none"
        r0 = "%.2f" % r["neck_r0"] if r["neck_r0"] is not None else ""
        if r["fused"]:
            b = "%.6f | %.6f | %.1f | %.1f | %s | %s" % (r["forward"], r["backward"], r["forward"] * kt, r["backward"] * kt, r0, r["index"])
        else:
            b = "none: %s | | | | | " % ("the pair joined as it relaxed" if r["joined"] else "the fused end split again")
        print("| %s | %s | %s | %+g (%g) | %s | %d%s |" % (r["run"], size, r["center"], r["dkG"], r["kG"] + r["dkG"], b, r["iterations"],
                                                         "" if r["status"] == "converged" else " (" + r["status"] + ")"))


def figure(rows, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plain = [r for r in rows if r["radius"] is None]
    radii = sorted({r["radius"] for r in rows if r["radius"] is not None and r["center"] in ("0,0", "0,0,0")})
    fig, ax = plt.subplots(1, 2, figsize=(10, 4), sharex=True)
    for rad in radii:
        pts = sorted([r for r in rows if r["radius"] == rad and r["center"] in ("0,0", "0,0,0")] + plain, key=lambda r: r["dkG"])
        fused = [r for r in pts if r["fused"]]
        for a, key in zip(ax, ("forward", "backward")):
            line = a.plot([r["dkG"] for r in fused], [r[key] for r in fused], "o-", label="patch radius %g eps" % rad)[0]
            split = [r["dkG"] for r in pts if not r["fused"] and not r["joined"]]
            if split and key == "backward":  # no fused minimum: no fission barrier
                a.plot(split, [0] * len(split), "x", ms=9, color=line.get_color())
    for a, key in zip(ax, ("fusion (forward)", "fission (backward)")):
        a.set_xlabel("change of k_G / k in the patch")
        a.set_ylabel("barrier, 8 pi k")
        a.set_title(key)
        a.axhline(0, color="grey", lw=0.5)
        a.grid(alpha=0.3)
    ax[0].legend()
    ax[1].text(0.98, 0.97, "x: no fused minimum (the fused end split again)", transform=ax[1].transAxes, va="top", ha="right", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print("figure: %s" % out, file=sys.stderr)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--out", help="the figure (PNG)")
    a = ap.parse_args()
    rows = sorted((run_row(d) for d in a.runs), key=lambda r: (r["radius"] is not None, r["radius"] or 0, r["center"], r["dkG"]))
    table(rows)
    if a.out:
        figure(rows, a.out)


if __name__ == "__main__":
    main()
