#!/usr/bin/python3
"""The benchmark report: every figure of "fast and accurate" from one command.

Runs, one after the other so they do not compete for the cores, the energy error-vs-time table,
the implicit-solve comparison (with the memory-bandwidth triad), the relaxation throughput and dt
sweep, the time to steady state, the relaxation error-vs-time table, the large-grid scale run, the
string variants, Newton against the gradient flow (the capsule at R = 10 to 80, and its E_B against
1/R) and the stability stress sweep
(tools/stress.py), and writes DIR/report.md with every table, the CSVs and the plots.
usage: /usr/bin/python3 tools/bench.py [--quick] [--out DIR]   (default DIR: runs/bench-quick or
runs/bench-full; the quick tier takes a few minutes, the full one under an hour)
"""
import argparse
import csv
import pathlib
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
TOOLS = ROOT / "tools"
PY = "/usr/bin/python3"
# Bytes each cell moves per step, counted from the code (c4, 8-byte reals; caches hold a few
# grid lines, not a field). A compact derivative reads its ghosted input and writes the
# right-hand side, then the Thomas sweeps read and write it twice more (48 B); a ghost exchange
# copies a field (16 B); the model's pointwise passes and the step's vector updates touch about
# 40 arrays once (320 B). A PCG iteration with one PFMG V(1,1) cycle: the matrix-vector product
# reads the 5- or 7-point coefficients and writes a vector (56 / 72 B), two dot products and three
# updates (104 B), and the cycle does a relaxation, a residual and a relaxation on every level
# (about 3 x (coefficients + 24 B) + 16 B for the transfers), with semi-coarsening halving the
# cells per level, so twice the fine grid's share: 2 x 3 x 64 + 32 = 416 B (r-z) and
# 2 x 3 x 80 + 32 = 512 B (3D).
DERIVS = {"axisymmetric": 8, "cartesian": 12}
INPUTS = 3
POINTWISE_B, DERIV_B, GHOST_B = 320, 48, 16
PCG_ITER_B = {"axisymmetric": 56 + 104 + 416, "cartesian": 72 + 104 + 512}
# The direct solve: copy in and out (32 B), a forward and an inverse transform pass per
# transformed direction (32 B each), and in r-z the Thomas sweeps along r (32 B).
FFT_SOLVE_B = {"axisymmetric": 32 + 32 + 32, "cartesian": 32 + 3 * 32}


def section(title, cmd, report, out_md):
    """Run one benchmark, keep its stdout as DIR/<name>.md, append it to the report."""
    print(f"bench: {title}: {' '.join(map(str, cmd))}", file=sys.stderr, flush=True)
    start = time.perf_counter()
    proc = subprocess.run(list(map(str, cmd)), capture_output=True, text=True, cwd=ROOT)
    if proc.returncode != 0:
        sys.exit(f"bench: {title} failed:\n{proc.stderr.strip()}")
    out_md.write_text(proc.stdout)
    report.append(f"## {title}\n\n`{' '.join(map(str, cmd))}` ({time.perf_counter() - start:.0f} s)\n\n{proc.stdout}\n")


def triad_gbs(path):
    with open(path, newline="") as f:
        return max(float(r["GB_per_s"]) for r in csv.DictReader(f))


def roofline(scale_csv, gbs):
    """Modelled bytes per cell and step against the measured time on the large grids (the small
    scenes live in cache, where a DRAM roofline says nothing): the fraction of the triad rate."""
    lines = ["| grid | ranks | solver | ns/step/cell | solves or PCG its/step | modelled B/cell/step | at triad rate [ns] | fraction of roofline |",
             "|---|---|---|---|---|---|---|---|"]
    with open(scale_csv, newline="") as f:
        for r in csv.DictReader(f):
            its = float(r["its_per_step"])  # PCG iterations, or solves for fft
            per_solve = FFT_SOLVE_B if r["solver"] == "fft" else PCG_ITER_B
            b = POINTWISE_B + DERIVS["cartesian"] * DERIV_B + INPUTS * GHOST_B + its * per_solve["cartesian"]
            ideal = b / gbs  # bytes / (GB/s) = ns; the triad is one rank's, so 2-rank rows are indicative
            measured = float(r["ns_per_step_cell"])
            lines.append(f"| {r['grid']} | {r['ranks']} | {r['solver']} | {measured:.0f} | {its:.1f} | {b:.0f} | "
                         f"{ideal:.0f} | {ideal / measured:.2f} |")
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes: a few minutes")
    parser.add_argument("--out", type=pathlib.Path, help="report folder")
    args = parser.parse_args()
    tier = "quick" if args.quick else "full"
    out = (args.out or ROOT / "runs" / f"bench-{tier}").resolve()
    vesicle, solve = ROOT / "build" / "vesicle", ROOT / "build" / "bench_solve"
    if not (vesicle.is_file() and solve.is_file()):
        sys.exit("bench: build first: bash tools/build.sh")
    out.mkdir(parents=True, exist_ok=True)
    quick = ["--quick"] if args.quick else []
    report = [f"# vesicle benchmark report ({tier} tier)\n"]
    start = time.perf_counter()
    jobs = [
        ("Energy: error against run time", [PY, TOOLS / "bench_energy.py", *quick, "--out", out / "energy.csv"], "energy"),
        ("Implicit solve: hypre, PETSc and the direct floor",
         [solve, *(["-quick"] if args.quick else []), "-csv", out / "solve.csv", "-triad_csv", out / "triad.csv"], "solve"),
        ("Relaxation: throughput and dt sweep", [PY, TOOLS / "bench_relax.py", *quick, "--out", out / "relax.csv"], "relax"),
        ("Time to steady state", [PY, TOOLS / "bench_steady.py", *quick, "--out", out / "steady.csv"], "steady"),
        ("Relaxation: error against run time", [PY, TOOLS / "bench_accuracy.py", *quick, "--out", out / "accuracy.csv"], "accuracy"),
        ("Scale: large 3D grids, 1 and 2 ranks", [PY, TOOLS / "bench_scale.py", *quick, "--out", out / "scale.csv"], "scale"),
        ("String method: step variants to the same path", [PY, TOOLS / "bench_string.py", *quick, "--out", out / "string.csv"], "string"),
        ("Newton against the gradient flow: the capsule at R = 10 to 80",
         [PY, TOOLS / "bench_newton.py", *quick, "--out", out / "newton.csv"], "newton"),
    ]
    for title, cmd, name in jobs:
        section(title, cmd, report, out / f"{name}.md")
    stress = [PY, TOOLS / "stress.py", *quick, "--out", out / "stress"]
    section("Stability stress sweep", stress, [], out / "stress.log")  # its tables are in its own report
    report.append((out / "stress" / "report.md").read_text().replace("# vesicle stress report", "## Stability stress sweep", 1))
    gbs = triad_gbs(out / "triad.csv")
    report.append(f"## Throughput against the memory roofline\n\nTriad bandwidth (bench_solve, same run): "
                  f"{gbs:.1f} GB/s. The bytes per cell and step are a count of the array passes "
                  "(tools/bench.py, POINTWISE_B ... PCG_ITER_B); the fraction is the time those bytes "
                  f"take at the triad rate over the measured time.\n\n{roofline(out / 'scale.csv', gbs)}\n")
    subprocess.run([PY, TOOLS / "plot_bench.py", out], check=True)
    report.append("## Plots\n\n![energy](energy.png)\n\n![accuracy](accuracy.png)\n")
    if not args.quick:  # the quick tier's two radii do not fix a quadratic fit
        subprocess.run([PY, TOOLS / "plot_newton.py", out / "newton.csv", out / "newton_EB.png"], check=True)
        report.append("![E_B against 1/R](newton_EB.png)\n")
    report.append(f"total: {time.perf_counter() - start:.0f} s\n")
    (out / "report.md").write_text("\n".join(report))
    print(f"bench: wrote {out / 'report.md'}", file=sys.stderr)


if __name__ == "__main__":
    main()
