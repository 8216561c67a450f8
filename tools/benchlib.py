"""What every benchmark script of tools/ shares: the command line (--quick, --out, --binary), the
machine line, Markdown tables, summary.json with non-finite values, and the CSV plus total time
at the end."""
import argparse
import csv
import json
import pathlib
import re
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent


def parse_args(doc, name, quick_help):
    """--quick, --out FILE.csv and --binary (default build/vesicle), which must exist."""
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help=quick_help)
    parser.add_argument("--out", metavar="FILE.csv", help="also write the rows as CSV")
    parser.add_argument("--binary", type=pathlib.Path, default=ROOT / "build" / "vesicle",
                        help="vesicle executable (default: build/vesicle of this repository)")
    args = parser.parse_args()
    if not args.binary.is_file():
        sys.exit(f"{name}: {args.binary} not found; build first: bash tools/build.sh")
    return args


def finish(args, rows, start):
    """Write the rows as CSV if --out was given, then the total run time."""
    if args.out:
        with open(args.out, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
    print(f"\ntotal run time: {time.perf_counter() - start:.1f} s")


def load_summary(path):
    """summary.json; a diverged run prints inf / nan, which JSON spells Infinity / NaN."""
    text = re.sub(r'(?<![\w."])(-?)inf\b', r"\1Infinity", path.read_text())
    return json.loads(re.sub(r'(?<![\w."])-?nan\b', "NaN", text))


def markdown(header, rows):
    """Print a Markdown table."""
    print("| " + " | ".join(header) + " |")
    print("|" + "|".join("---" for _ in header) + "|")
    for row in rows:
        print("| " + " | ".join(map(str, row)) + " |")


def machine():
    """Date and the CPU model from /proc/cpuinfo."""
    with open("/proc/cpuinfo") as f:
        cpu = next((l.split(":", 1)[1].strip() for l in f if l.startswith("model name")), "unknown")
    return f"date: {time.strftime('%Y-%m-%d %H:%M:%S %Z')}, cpu: {cpu}"



# The relax defaults the report was measured with (the stabilized step, the augmented Lagrangian,
# dt 1, the local steady test), put before each run's own options so that a re-run measures the
# same thing: the tests' own list, so the two cannot drift apart.
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "tests"))
from checks import EARLIER_DEFAULTS  # noqa: E402,F401
