#!/usr/bin/python3
"""Stability stress sweep of `vesicle relax`: dt limits, noise, odd inputs, long-run drift.

Writes OUT/report.md (Markdown tables; each row names its run [n], whose command is listed at the
end) and OUT/stress.csv (one row per run, with its command). tests/check_stress.py is the fast
CI subset with tolerances; this is the measurement behind them, at more steps and larger sizes.
  - dt sweep: every validation scene in input/ with -step stabilized and -step linearized: the
    largest dt with a monotone E_aug (tools/bench_relax.py's definition) and the largest dt that
    does not blow up within the sweep's steps; every blow-up is checked for the clean stop.
  - noise: a sphere from -noise a healed back to the noise-free steady state; amplitudes up to 1.
  - odd inputs: shapes on the axis and walls, cut by a wall, k_G/k = -1.9, -0.05, m R = +-2,
    eps = h in 3D (full tier: also at h = 1/4, where the E_aug creep from the O(h^4) gap between
    R_h and grad E_h should shrink about 300 times).
  - long runs: A and V drift, E_aug creep, bulk overshoot and far-field deviation.
usage, from the repository root:
  /usr/bin/python3 tools/stress.py [--quick] [--out runs/stress] [--binary build/vesicle]
(--quick: about 95 s on the 2-core development machine; the full tier about 15 minutes.)
"""
import argparse
import csv
import json
import math
import os
import pathlib
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time

HERE = pathlib.Path(__file__).resolve().parent
sys.path[:0] = [str(HERE), str(HERE.parent / "tests")]
import bench_relax as bench  # noqa: E402  the scenes, the monotone test, the summary reader
from check_relax import SPHERE  # noqa: E402
from check_stress import climb  # noqa: E402
from benchlib import EARLIER_DEFAULTS  # noqa: E402

ROOT = bench.ROOT
TIMEOUT = 1800  # s per run; a hang is reported as such
# tier: sweep steps (stabilized, linearized), sweep dts, noise steps, odd-input sizes, long runs
TIERS = {
    "quick": {"sweep_steps": {"stabilized": 120, "linearized": 30},
              "dts": {"stabilized": [0.8, 1.6, 3.2, 6.4], "linearized": [1.6, 6.4, 25.6]},
              "noise_steps": 1500, "amplitudes": [0.5, 1.0], "h": [0.5], "d3": [(12, 8, 1)],
              "long": [(16, 32, 8, 10000)]},
    "full": {"sweep_steps": {"stabilized": 200, "linearized": 100},
             "dts": {"stabilized": [0.4, 0.8, 1.6, 3.2, 6.4, 12.8], "linearized": [0.8, 1.6, 3.2, 6.4, 12.8, 25.6, 51.2]},
             "noise_steps": 6000, "amplitudes": [0.3, 0.5, 0.7, 1.0], "h": [0.5, 0.25], "d3": [(12, 8, 1), (24, 16, 1), (12, 8, 2)],
             "long": [(16, 32, 8, 100000), (24, 48, 10, 20000)]},
}


class Runner:
    """Runs vesicle relax in a scratch folder; keeps every run's figures and its command."""

    def __init__(self, binary, shown, tmp):
        self.binary, self.shown, self.tmp, self.runs = binary, shown, tmp, []

    def relax(self, section, case, args, steps, keep=False):
        n = len(self.runs) + 1
        out = self.tmp / f"r{n}"
        args = args + ["-steps", str(steps), "-progress", "0"]
        if "-every" not in args:
            args += ["-every", "0"]
        cmd = [str(self.binary), "relax", *EARLIER_DEFAULTS, *args, "-out", str(out)]
        shown = " ".join(shlex.quote(os.path.relpath(a, ROOT) if a.startswith(str(ROOT) + "/") else a) for a in [self.shown, "relax", *args, "-out", "DIR"])
        print(f"[{n}] {shown}", flush=True)
        t0 = time.time()
        try:
            p = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT)
            rc, err = p.returncode, p.stderr
        except subprocess.TimeoutExpired:
            rc, err = None, f"timeout after {TIMEOUT} s"
        r = {"run": n, "section": section, "case": case, "command": shown, "rc": rc, "wall": time.time() - t0}
        r.update(figures(out, rc, err))
        self.runs.append(r)
        if r["status"] == "failed":
            print(f"    failed (exit {rc}): {err.strip()[-300:]}", flush=True)
        if keep:
            r["dir"] = out
        else:
            shutil.rmtree(out, ignore_errors=True)
        return r


def figures(out, rc, err):
    """Status, energies, monotonicity and constraint errors of one run folder."""
    spath = out / "summary.json"
    keys = ("status", "steps", "E", "E_B", "E_G", "dA_rel", "dV_rel", "components", "energy_increases", "dt", "M1")
    if not spath.exists():
        return {**dict.fromkeys(keys), "status": "failed" if rc is not None else "hang", "rows": []}
    s = bench.load_summary(spath)
    with open(out / "log.csv", newline="") as f:
        rows = [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]
    r = {k: s.get(k) for k in keys}
    r["rows"] = rows
    if s["status"] == "diverged":
        r["components"] = None  # counted on the NaN field
        errors = [l for l in err.splitlines() if l.startswith("vesicle: error:")]
        m = re.search(r"step (\d+):", errors[0]) if len(errors) == 1 else None
        r["nan_step"] = int(m.group(1)) if m else None
        r["clean_stop"] = bool(m and bench.DIVERGED in errors[0] and rc not in (0, None) and (out / "checkpoint.h5").exists()
                               and not (out / "final.h5").exists())
    else:
        finite = [x for x in rows if all(math.isfinite(x[k]) for k in ("E_aug", "E_B", "E_G"))]
        r["rises"] = bench.rises(rows)
        r["climb20"] = climb(finite, 20) if len(finite) > 20 else math.nan
    return r


def cell(r):
    """One sweep cell: ok, rise N, NaN@S (clean) or NaN@S (unclean!)."""
    if r["status"] == "diverged":
        return f"NaN@{r['nan_step']}" + ("" if r.get("clean_stop") else " (unclean stop!)") + f" [{r['run']}]"
    if r["status"] in ("failed", "hang"):
        return f"{r['status']} [{r['run']}]"
    return ("ok" if r["rises"] == 0 else f"rise {r['rises']}") + f" [{r['run']}]"


def table(header, rows):
    line = lambda cells: "| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |"
    out = [line(header), "|" + "|".join("---" for _ in header) + "|"] + [line(row) for row in rows]
    return "\n".join(out) + "\n"


def e(x, fmt=".1e"):
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, fmt)


def dt_sweep(R, tier):
    """Largest monotone and largest stable dt per scene and step."""
    text = []
    for step in ("stabilized", "linearized"):
        dts, steps, rows = tier["dts"][step], tier["sweep_steps"][step], []
        for scene in bench.SCENES:
            res = {dt: R.relax("dt sweep", f"{scene} {step}", ["-options_file", str(ROOT / "input" / f"{scene}.opts"), "-step", step, "-constraint_method", "augmented", "-dt", str(dt)], steps)
                   for dt in dts}
            ok = [dt for dt, r in res.items() if r["status"] in ("steps", "converged")]
            mono = [dt for dt in ok if res[dt]["rises"] == 0]
            rows.append([scene, *(cell(res[dt]) for dt in dts), e(max(mono, default=None), "g"), e(max(ok, default=None), "g")])
        text.append(f"### -step {step}, {steps} steps per run\n\n" + table(["scene", *(f"dt {dt:g}" for dt in dts), "largest monotone dt", "largest stable dt"], rows))
    text.append(f"ok: E_aug never rose by more than {bench.RISE_TOL:g} relative after step {bench.SKIP_STEPS} (tools/bench_relax.py); "
                "rise N: N such rises; NaN@S: stopped at step S with the one-line message, summary status diverged, checkpoint kept "
                "(otherwise marked unclean). Stable means no blow-up within the run's steps.\n")
    return "## dt sweep\n\n" + "\n".join(text)


def noise(R, tier):
    """Noisy spheres against the noise-free steady state."""
    steps = tier["noise_steps"]
    sph = SPHERE + ["-kG", "0", "-m", "0", "-dt", "0.8", "-tol", "1e-13"]
    shape = json.loads(subprocess.run([str(R.binary), "energy", *SPHERE[:14], "-json"], capture_output=True, text=True, check=True).stdout)
    A0, V0 = repr(shape["A"]), repr(shape["V"])
    vol = ["-constrain", "volume", "-V0", V0]
    both = ["-constrain", "area,volume", "-A0", A0, "-V0", V0]
    refs = {"volume": R.relax("noise", "reference, volume", sph + vol, 20000),
            "area,volume": R.relax("noise", "reference, area,volume", sph + both, 20000)}
    cases = [("0.1", "volume", vol, []), ("0.1", "area,volume", both, ["-constraint_method", "projection"]),
             ("0.1", "area,volume", both, []), ("0.1", "area,volume", both, ["-M1", repr(refs["area,volume"]["M1"])]),
             ("0.1", "volume", vol, ["-step", "linearized", "-dt", "4"]),
             *((f"{a:g}", "volume", vol, []) for a in tier["amplitudes"])]
    rows = []
    for a, con, cargs, extra in cases:
        r = R.relax("noise", f"a = {a}, {con} {' '.join(extra)}", sph + cargs + extra + ["-noise", a], steps if "-step" not in extra else steps // 5)
        ref = refs[con]
        ok = r["status"] in ("steps", "converged")
        gap = r["E"] / ref["E"] - 1 if ok else None
        cerr = max(abs(r["dA_rel"] or 0), abs(r["dV_rel"] or 0)) if ok else None
        c5 = climb(r["rows"], 5) if ok else None
        r.update(heal_gap=gap, climb5=c5)
        rows.append([a, con + (" " + " ".join(extra) if extra else ""), r["status"] + (f"@{r.get('nan_step')}" if not ok else ""), r["steps"],
                     e(gap, ".2e"), e(c5), e(cerr), e(r["components"], "d"), e(r["M1"] if "area" in con else None, ".3g"), f"[{r['run']}] ref [{ref['run']}]"])
    head = ["a", "constraints / step", "status", "steps", "E / E_noise-free - 1", "E_aug climb after step 5", "constraint error", "components", "M1", "runs"]
    return ("## Noise on a sphere (R = 10, h = 1/2, k_G = 0, m = 0, dt 0.8; targets: the noise-free field's A and V)\n\n" + table(head, rows)
            + "\nThe climb is the largest rise of E_aug above its running minimum, over E_B + |E_G| (tests/check_stress.py). The noise "
            "excites the sphere's l = 2 shape mode, which relaxes in ~10^4 steps at R = 10, so the gap falls slowly. With both "
            "constraints by the augmented Lagrangian the auto penalty M1 is computed on the noisy field (its A is 2.6 A0), ~160 times "
            "below the smooth field's, and E_aug climbs while the area multiplier catches up; the smooth field's M1 (the reference "
            "run's) given by hand blows up: the penalty is explicit, and A starts 2.6 times off target. At a = 0.5 the noise nucleates a cavity of phi < 0 inside the vesicle, "
            "and the run relaxes, monotonically, to that other local minimum (E about 2). A larger amplitude puts |phi| near 1 + a, where "
            "the explicit W''(phi) = 3 phi^2 - 1 exceeds what the stabilization covers (a larger -beta does not help; a smaller dt does).\n")


def odd_inputs(R, tier):
    """Walls, axes and extreme parameters: the E_aug creep and the constraint errors."""
    rows = []

    def run(case, args, steps):
        r = R.relax("odd inputs", case, args + ["-tol", "0"], steps)
        rows.append([case, r["status"] + (f"@{r.get('nan_step')}" if r["status"] == "diverged" else ""), r["steps"], e(r["E_B"], ".6f"),
                     e(r["E_G"], ".6f"), e(r.get("climb20")), r.get("rises", "-"), e(max(abs(r["dA_rel"] or 0), abs(r["dV_rel"] or 0))), f"[{r['run']}]"])

    for h in tier["h"]:
        n = str(int(round(24 / h)))
        sph = ["-domain", "24,24", "-cells", f"{n},{n}", "-shape0_type", "sphere", "-shape0_radius", "10", "-quadrature", "corrected"]
        z0 = sph + ["-shape0_center", "0,0"]
        run(f"h = {h:g}: sphere on axis + wall z = 0 (no symmetry)", z0, 500)
        run(f"h = {h:g}: sphere cut by the wall z = Lz", sph + ["-shape0_center", "0,18"], 500)
        for label, extra in (("k_G = -1.9 k", ["-kG", "-1.9"]), ("k_G = -0.05 k", ["-kG", "-0.05"]), ("m R = +2", ["-m", "0.2"]), ("m R = -2", ["-m", "-0.2"]),
                             ("k_G = 0, m = 0", ["-kG", "0"])):
            run(f"h = {h:g}: {label}", z0 + ["-symmetry", "z"] + extra, 500)
    for L, Rad, per_eps in tier["d3"]:
        n = L * per_eps
        base = ["-geometry", "cartesian", "-domain", f"{L},{L},{L}", "-cells", f"{n},{n},{n}", "-shape0_type", "sphere", "-shape0_radius", str(Rad)]
        what = "eps = h" if per_eps == 1 else f"eps = {per_eps}h"
        run(f"3D {what}, {n}^3, R = {Rad}: octant sphere", base + ["-symmetry", "x,y,z", "-shape0_center", "0,0,0"], 300)
        run(f"3D {what}, {n}^3, R = {Rad}: cut by the wall z = Lz", base + ["-symmetry", "x,y", "-shape0_center", f"0,0,{L - 3 * Rad / 8:g}"], 300)
    head = ["case", "status", "steps", "E_B", "E_G", "E_aug climb after step 20", "rises", "constraint error", "run"]
    return ("## Odd inputs (k_G = -1 and m = 0 unless given, dt 1, area and volume, -tol 0)\n\n" + table(head, rows)
            + "\nrises: tools/bench_relax.py's count (beyond 1e-12 relative after step 5). A steady creep of E_aug where k_G or m != 0 "
            "is the O(h^4) gap between R_h and grad E_h, not the time step (the same per unit time at dt 0.5 and 1).\n")


def bulk(out, L, N, R0, step):
    """max |phi| - 1 and the largest | |phi| - 1 | more than 6 eps from the initial sphere."""
    import h5py
    import numpy as np
    with h5py.File(out / f"snap_{step:06d}.h5", "r") as f:
        phi = f["phi"][...]
    x = (np.arange(N) + 0.5) * L / N
    z, r = np.meshgrid(x, x, indexing="ij")
    far = np.abs(np.hypot(z, r) - R0) > 6
    return float(np.abs(phi).max() - 1), float(np.abs(np.abs(phi[far]) - 1).max())


def long_runs(R, tier):
    rows = []
    for L, N, Rad, n in tier["long"]:
        args = ["-domain", f"{L},{L}", "-cells", f"{N},{N}", "-symmetry", "z", "-shape0_type", "sphere", "-shape0_center", "0,0",
                "-shape0_radius", str(Rad), "-tol", "0", "-every", str(n // 2)]
        r = R.relax("long run", f"{N}^2, R = {Rad}, {n} steps", args, n, keep=True)
        if r["status"] != "steps":
            rows.append([f"{N}^2, R = {Rad}", n, r["status"], *["-"] * 6, f"[{r['run']}]"])
            continue
        lr = r["rows"]
        A0, V0 = lr[0]["A"], lr[0]["V"]
        drift = max(max(abs(x["A"] / A0 - 1), abs(x["V"] / V0 - 1)) for x in lr[1000:])
        (o1, f1), (o2, f2) = (bulk(r["dir"], L, N, Rad, s) for s in (n // 2, n))
        shutil.rmtree(r["dir"], ignore_errors=True)
        r.update(drift=drift, creep=climb(lr, 100), overshoot_mid=o1, overshoot_end=o2, far_mid=f1, far_end=f2)
        rows.append([f"{N}^2, R = {Rad}", n, r["status"], e(drift), e(r["creep"]), f"{lr[n // 2]['residual']:.2e} -> {lr[n]['residual']:.2e}",
                     f"{o1:.4e} -> {o2:.4e}", f"{f1:.4e} -> {f2:.4e}", f"{r['wall']:.0f}", f"[{r['run']}]"])
    head = ["sphere (r-z, k_G = -1, dt 1)", "steps", "status", "max A, V drift after step 1000", "E_aug creep after step 100",
            "residual mid -> end", "max |phi| - 1 mid -> end", "far field mid -> end", "wall s", "run"]
    return ("## Long runs (area and volume, -tol 0)\n\n" + table(head, rows)
            + "\nDrift: max |A/A0 - 1|, |V/V0 - 1| (relative; the steady-state tolerance -ctol is 1e-8). Far field: the largest "
            "| |phi| - 1 | more than 6 eps from the initial sphere. Creep: as in the odd-input table.\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="the few-minute tier")
    ap.add_argument("--out", type=pathlib.Path, default=ROOT / "runs" / "stress", help="folder for report.md and stress.csv (default runs/stress)")
    ap.add_argument("--binary", type=pathlib.Path, default=ROOT / "build" / "vesicle", help="vesicle executable (default build/vesicle)")
    ap.add_argument("--only", nargs="+", choices=["dt", "noise", "odd", "long"], help="run only these sections")
    a = ap.parse_args()
    if not a.binary.is_file():
        sys.exit(f"stress: {a.binary} not found; build first: cmake -S . -B build && cmake --build build -j2")
    tier_name = "quick" if a.quick else "full"
    tier, start = TIERS[tier_name], time.time()
    a.out.mkdir(parents=True, exist_ok=True)
    sections = {"dt": dt_sweep, "noise": noise, "odd": odd_inputs, "long": long_runs}
    with tempfile.TemporaryDirectory(prefix="stress_") as tmpdir:
        tmp = pathlib.Path(tmpdir)
        binary = shutil.copy2(a.binary, tmp / "vesicle")  # immune to a concurrent relink
        R = Runner(pathlib.Path(binary), os.path.relpath(a.binary), tmp)
        parts = [sections[k](R, tier) for k in (a.only or sections)]
    total = time.time() - start
    report = [f"# vesicle stress report ({tier_name} tier)\n", f"{bench.machine()}; binary {a.binary}; total {total:.0f} s; "
              f"command: /usr/bin/python3 tools/stress.py{' --quick' if a.quick else ''}\n", *parts,
              "## Commands\n\nEach figure above comes from the run [n]; DIR is any new folder.\n",
              *(f"- [{r['run']}] `{r['command']}`" for r in R.runs), ""]
    (a.out / "report.md").write_text("\n".join(report))
    keys = ["run", "section", "case", "status", "steps", "nan_step", "clean_stop", "dt", "E", "E_B", "E_G", "rises", "climb20", "climb5", "heal_gap",
            "dA_rel", "dV_rel", "components", "drift", "creep", "overshoot_mid", "overshoot_end", "far_mid", "far_end", "wall", "rc", "command"]
    with open(a.out / "stress.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        w.writerows(R.runs)
    print("\n".join(report[2:-2 - len(R.runs)]))
    print(f"stress: wrote {a.out / 'report.md'} and {a.out / 'stress.csv'} ({len(R.runs)} runs, {total:.0f} s)")


if __name__ == "__main__":
    main()
