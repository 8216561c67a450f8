#!/usr/bin/python3
"""A full disk, on 1 and 2 ranks: `vesicle relax` writing into a small tmpfs must stop every rank
within seconds, with one line naming the file it could not write and why, leave no truncated file
in place, and keep a checkpoint that restarts once there is room. Two places fill the disk: an
HDF5 snapshot (written by all ranks together) and the CSV log (written by rank 0 alone).

usage: check_disk.py VESICLE --mpiexec "CMD -n"   (as root: it mounts tmpfs file systems)
Each check prints one line (ok/FAIL) and the run ends with 'N passed, N failed'.
"""
import argparse
import csv
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time

from checks import EARLIER_DEFAULTS, Checks

SPHERE = ["-domain", "24,24", "-symmetry", "z", "-shape0_type", "sphere", "-shape0_center", "0,0",
          "-shape0_radius", "10", "-progress", "0", "-solver", "pfmg"]
# An HDF5 snapshot every 2 steps of a 48 x 48 field (about 20 kB each) fills 200 kB after a few
# of them; a 16 x 16 field without snapshots fills 64 kB with log rows (about 250 bytes a step)
# long before its 300 steps end.
FILLS = {
    "snapshot": (SPHERE + ["-cells", "48,48", "-every", "2", "-checkpoint_every", "6", "-steps", "60"], "300k", r"(snap_\d+|checkpoint)\.h5"),
    "log": (SPHERE + ["-cells", "16,16", "-every", "0", "-checkpoint_every", "1000", "-steps", "300"], "64k", r"log\.csv"),
}
TIMEOUT = 120  # a hang shows as this; a stop takes a second or two


def run(cmd, timeout=TIMEOUT):
    t0 = time.time()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        return p.returncode, p.stderr, time.time() - t0
    except subprocess.TimeoutExpired:
        return None, "", time.time() - t0


def mount(path, size):
    os.makedirs(path, exist_ok=True)
    subprocess.run(["mount", "-t", "tmpfs", "-o", "size=" + size, "tmpfs", path], check=True)


def remount(path, size):
    subprocess.run(["mount", "-o", "remount,size=" + size, path], check=True)


def umount(path):
    subprocess.run(["umount", path], check=False)


def intact(vesicle, folder):
    """Every field file in place reads back whole; nothing is left under a temporary name; every
    log row is complete. Returns a list of what is wrong."""
    bad = []
    for name in sorted(os.listdir(folder)):
        path = os.path.join(folder, name)
        if name.endswith(".tmp"):
            bad.append(name + " left behind")
        elif name.endswith(".h5"):
            rc, err, _ = run([vesicle, "energy", "-init", path, "-domain", "24,24", "-cells", ",".join(cells_of(folder)), "-json"], 60)
            if rc != 0:
                bad.append("%s unreadable (%s)" % (name, err.strip()[-200:]))
        elif name == "summary.json":
            try:
                json.load(open(path))
            except ValueError:
                bad.append("summary.json truncated")
    rows = list(csv.reader(open(os.path.join(folder, "log.csv"))))
    width = len(rows[0])
    # the last row may be cut short by the full disk (a restart drops it); no other may
    cut = [i for i, r in enumerate(rows[:-1]) if len(r) != width]
    if cut:
        bad.append("log rows %s incomplete" % cut[:5])
    return bad


def cells_of(folder):
    for line in open(os.path.join(folder, "run.opts")):
        if line.startswith("-cells "):
            return line.split()[1].split(",")
    raise RuntimeError("no -cells in run.opts")


def final_E(folder):
    return json.load(open(os.path.join(folder, "summary.json")))["E"]


def command(vesicle, mpi, ranks, args):
    """A relax run from the earlier defaults (tests/checks.py), so that the disk fills where the
    sizes above say: the stabilized step does not reach a steady state in these runs, while the
    user's linearized step at dt 80 converges on the log's 16 x 16 sphere after 197 steps with 41
    of its 64 kB written (measured 2026-12-21). The configuration is kept for that (what is tested is the full disk, not the step);
    a restart reads its own run.opts."""
    new = "-out" in args and "-restart" not in args
    return (mpi + [str(ranks)] if ranks > 1 else []) + [vesicle, "relax"] + (EARLIER_DEFAULTS + args if new else args)


def one(vesicle, mpi, ranks, what, top, check):
    """Fill the disk, check the stop and what is left, restart with room; the restarted run's
    final E, or None."""
    args, size, where = FILLS[what]
    disk = os.path.join(top, "disk-%s-%d" % (what, ranks))
    out = os.path.join(disk, "run")
    label = "%s fills the disk, %d rank%s" % (what, ranks, "s" if ranks > 1 else "")
    mount(disk, size)
    try:
        rc, err, wall = run(command(vesicle, mpi, ranks, args + ["-out", out]))
        check(rc is not None and rc != 0 and wall < 60,
              "%s: every rank stops, exit %s after %.1f s (need non-zero, no hang)" % (label, rc, wall))
        lines = [l for l in err.splitlines() if l.startswith("vesicle: error:")]
        named = [l for l in lines if re.search(r"cannot write %s/%s: No space left on device" % (re.escape(out), where), l)]
        noise = [l for l in err.splitlines() if "PETSC ERROR" in l or "HDF5-DIAG" in l]
        check(bool(named) and len(lines) <= ranks and not noise,
              "%s: '%s' (need one line per failing rank naming the file and the reason, no traceback; %d PETSc/HDF5 lines)"
              % (label, named[0] if named else err.strip()[-300:], len(noise)))
        bad = intact(vesicle, out)
        check(not bad, "%s: what is left in place is whole: %s" % (label, "; ".join(bad) or "every .h5 reads back, no .tmp, log rows complete"))
        remount(disk, "20m")
        rc, err, _ = run(command(vesicle, mpi, ranks, ["-restart", out]))
        steps = json.load(open(os.path.join(out, "summary.json")))["steps"] if rc == 0 else None
        want = int(args[args.index("-steps") + 1])
        check(rc == 0 and steps == want, "%s: with room again, -restart continues from the kept checkpoint to step %s of %d (rc %s%s)"
              % (label, steps, want, rc, "" if rc == 0 else ": " + err.strip()[-300:]))
        return final_E(out) if rc == 0 else None
    finally:
        umount(disk)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("vesicle")
    ap.add_argument("--mpiexec", required=True)
    a = ap.parse_args()
    check = Checks()
    if os.geteuid() != 0:
        check(False, "this test mounts small tmpfs file systems and needs root (CI runs as root)")
        check.finish()
    mpi = shlex.split(a.mpiexec)
    top = tempfile.mkdtemp(prefix="vesicle-disk-")
    try:
        for what in ("snapshot", "log"):
            for ranks in (1, 2):
                E = one(a.vesicle, mpi, ranks, what, top, check)
                # the same run on a disk with room: PFMG is deterministic, so a restart from the
                # kept checkpoint ends where the uninterrupted run does, bit for bit
                ref = os.path.join(top, "ref-%s-%d" % (what, ranks))
                rc, err, _ = run(command(a.vesicle, mpi, ranks, FILLS[what][0] + ["-out", ref]))
                Eref = final_E(ref) if rc == 0 else None
                check(E is not None and E == Eref, "%s, %d ranks: restarted E = %r, uninterrupted E = %r (need equal)" % (what, ranks, E, Eref))
        check.finish()
    finally:
        shutil.rmtree(top, ignore_errors=True)


if __name__ == "__main__":
    main()
