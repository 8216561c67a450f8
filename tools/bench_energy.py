#!/usr/bin/python3
"""Benchmark of `vesicle energy`: accuracy and speed of the c4, e2 and spectral schemes.

For the paper's Table shapes it prints a Markdown table (errors against the finest spectral run,
wall time of one evaluation, cells per second) and the observed convergence orders.
Run from the repository root: /usr/bin/python3 tools/bench_energy.py [--quick] [--out FILE.csv]
"""
import argparse
import json
import math
import pathlib
import subprocess
import sys
import time

from benchlib import finish

BINARY = pathlib.Path(__file__).resolve().parent.parent / "build" / "vesicle"  # --binary overrides
SCHEMES = ["c4", "e2", "spectral"]
AXI = ["-geometry", "axisymmetric", "-quadrature", "corrected"]
CART = ["-geometry", "cartesian", "-symmetry", "x,y,z"]
# name: (geometry options, domain, shape options, exact E_G = k_G * chi / 4 with k_G = -1).
# N is the number of cells across 40 eps in r-z and 20 eps in 3D: h = 40 / N or 20 / N.
CASES = {
    "sphere": (AXI, (40, 40), "-shape0_type sphere -shape0_center 0,20 -shape0_radius 10", -0.5),
    "torus": (AXI, (40, 40), "-shape0_type torus -shape0_center 0,20 -shape0_radius 20,10", 0.0),
    "cylinder": (AXI, (40, 40), "-shape0_type cylinder -shape0_radius 10", 0.0),
    "sphere3d": (CART, (20, 20, 20), "-shape0_type sphere -shape0_center 0,0,0 -shape0_radius 10",
                 -0.5),
    "torus3d": (CART, (40, 40, 20), "-shape0_type torus -shape0_center 0,0,0 -shape0_radius 20,10",
                0.0),
    "two_spheres3d": (CART, (20, 20, 30),
                      "-shape0_type sphere -shape0_center 0,0,12.5 -shape0_radius 10", -1.0),
}
SPAN = {2: 40, 3: 20}
# tier: dimension -> (table sizes N, reference spectral size)
TIERS = {
    "full": {2: ([40, 80, 120, 160, 240], 480), 3: ([16, 24, 32, 48, 64], 96)},
    "quick": {2: ([40, 60, 80, 120], 160), 3: ([12, 16, 20, 24], 40)},
}
REF_TIMEOUT_S = 60


def run(case, scheme, n, repeat=1, timeout=None):
    """Run one energy evaluation and return the parsed JSON object."""
    geometry, domain, shape, _ = CASES[case]
    cells = [n * d // SPAN[len(domain)] for d in domain]
    cmd = [str(BINARY), "energy", *geometry, "-domain", ",".join(map(str, domain)),
           "-cells", ",".join(map(str, cells)), *shape.split(),
           "-fd", scheme, "-json", "-repeat", str(repeat)]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except OSError as err:  # e.g. the binary is being relinked by a concurrent build
        sys.exit(f"bench_energy: cannot run {BINARY}: {err.strerror}")
    if proc.returncode != 0:
        sys.exit(f"bench_energy: `{' '.join(cmd)}` failed: {proc.stderr.strip()}")
    return json.loads(proc.stdout)


def measure(case, scheme, n):
    """Estimate the wall time with one evaluation, then repeat for at least ~0.3 s."""
    first = run(case, scheme, n)["wall_s"]
    return run(case, scheme, n, repeat=max(3, int(0.3 / first)))


def reference(case, sizes, ref_n, notes):
    """Finest spectral run of a case; falls back to the largest table size if it is too slow."""
    try:
        ref = run(case, "spectral", ref_n, timeout=REF_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        notes.append(f"{case}: spectral N={ref_n} took over {REF_TIMEOUT_S} s; "
                     f"using N={sizes[-1]} as reference")
        ref_n = sizes[-1]
        ref = run(case, "spectral", ref_n)
    exact = CASES[case][3]
    notes.append(f"{case}: reference spectral N={ref_n}: E_B = {ref['E_B']:.12g}, "
                 f"E_G = {ref['E_G']:.12g} (exact E_G = {exact}, |ref - exact| = "
                 f"{abs(ref['E_G'] - exact):.1e})")
    return ref


def bench_case(case, sizes, ref_n, notes):
    """Rows of one case; the schemes of one size run side by side."""
    ref = reference(case, sizes, ref_n, notes)
    rows = []
    for n in sizes:
        for scheme in SCHEMES:
            out = measure(case, scheme, n)
            cells = math.prod(out["cells"]) if isinstance(out["cells"], list) else out["cells"]
            rows.append({"case": case, "scheme": scheme, "N": n, "cells": cells,
                         "err_E_B": abs(out["E_B"] - ref["E_B"]),
                         "err_E_G": abs(out["E_G"] - ref["E_G"]),
                         "wall_ms": 1e3 * out["wall_s"], "cells_per_s": cells / out["wall_s"]})
    return rows


def order(e1, e2, n1, n2):
    """Observed order between two sizes, or None when an error is at round-off level."""
    if min(e1, e2) < 1e-13:
        return None
    return math.log2(e1 / e2) / math.log2(n2 / n1)


def orders(rows):
    """Convergence orders of the E_B and E_G errors between successive sizes, per scheme."""
    result = []
    for a in rows:
        nxt = [b for b in rows if (b["case"], b["scheme"]) == (a["case"], a["scheme"])
               and b["N"] > a["N"]]
        if nxt:
            b = min(nxt, key=lambda r: r["N"])
            result.append([a["case"], a["scheme"], f"{a['N']}->{b['N']}",
                           *(order(a[k], b[k], a["N"], b["N"]) for k in ("err_E_B", "err_E_G"))])
    return result


def markdown(header, rows):
    """Print a Markdown table."""
    fmt = lambda v: "-" if v is None else f"{v:.2f}" if isinstance(v, float) else str(v)
    print("| " + " | ".join(header) + " |")
    print("|" + "|".join("---" for _ in header) + "|")
    for row in rows:
        print("| " + " | ".join(map(fmt, row)) + " |")


def machine():
    """Date, `uname -m` and the CPU model."""
    arch = subprocess.run(["uname", "-m"], capture_output=True, text=True).stdout.strip()
    cpu = "unknown"
    with open("/proc/cpuinfo") as f:
        cpu = next((l.split(":", 1)[1].strip() for l in f if l.startswith("model name")), cpu)
    return f"date: {time.strftime('%Y-%m-%d %H:%M:%S %Z')}, machine: {arch}, cpu: {cpu}"


def main():
    global BINARY
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small grids only")
    parser.add_argument("--out", metavar="FILE.csv", help="also write the rows as CSV")
    parser.add_argument("--binary", type=pathlib.Path, default=BINARY,
                        help="vesicle executable (default: build/vesicle of this repository)")
    args = parser.parse_args()
    BINARY = args.binary.resolve()
    if not BINARY.is_file():
        sys.exit(f"bench_energy: {BINARY} not found; build first: "
                 "cmake -S . -B build && cmake --build build -j2")
    start = time.perf_counter()
    tier = TIERS["quick" if args.quick else "full"]
    print(machine() + "\n")
    rows, notes = [], []
    for case, (_, domain, _, _) in CASES.items():
        rows += bench_case(case, *tier[len(domain)], notes)
    markdown(["case", "scheme", "N", "cells", "\\|E_B - ref\\|", "\\|E_G - ref\\|",
              "wall [ms]", "cells/s"],
             [[r["case"], r["scheme"], str(r["N"]), str(r["cells"]), f"{r['err_E_B']:.2e}",
               f"{r['err_E_G']:.2e}", f"{r['wall_ms']:.4g}", f"{r['cells_per_s']:.3g}"]
              for r in rows])
    print("\nObserved order (log2 of the error ratio / log2 of the spacing ratio):\n")
    markdown(["case", "scheme", "N", "order E_B", "order E_G"], orders(rows))
    print("\nReference = finest spectral run of each case (energies in units of 8 pi k, k_G = -1):")
    for note in notes:
        print(f"- {note}")
    finish(args, rows, start)


if __name__ == "__main__":
    main()
