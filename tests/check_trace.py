#!/usr/bin/python3
"""End-to-end checks of `vesicle string -path trace`: the saddle by continuation in R* and the
path traced down from it.

usage: check_trace.py VESICLE demo|ladder|ladder-field|plane|bad-input [--mpiexec "CMD -n"]
  demo:    the demo's scene traced from its own string's saddle (the ladder's first rung is the
           scene itself): the same saddle and barriers as the string, the string's images on the
           traced path where the string is accurate, the branches' Newton iterations per point;
           a restart of the finished run the same path; the separated pair's energy (-init_apart);
           branches cut short to one minimum refused, and a minimum beyond the largest step;
  ladder:  one stage up the ladder, R* 10 -> 14: the saddle and barriers of the string at R* 14
           (reference values below, measured once: that string takes minutes), the stage's
           unstable mode's curvature against Davidson's;
  plane:   the vesicle and the flat membrane, whose path no merge finds: the edge between the
           basins by tools/edge_state.py, the saddle searched from it (-trace_from) and the path
           traced down; its ends the minima Newton finds alone, its saddle of index 1 (reference
           value below), the same on 2 ranks;
  bad-input: each mistake one line naming the key, exit 2, no folder.
Each check prints one line (ok/FAIL); the run ends with 'N passed, N failed'.
"""
import argparse
import csv
import json
import os
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np

from checks import Checks

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "tools"))
from path_compare import distance_to_polyline  # noqa: E402  (the path norm's distance to a polyline)
INPUT = os.path.join(os.path.dirname(HERE), "input")
DEMO = os.path.join(INPUT, "fusion_demo.opts")
TRACE = ["-options_file", DEMO, "-path", "trace", "-ladder_start", DEMO, "-progress", "0"]
# the demo's scene at R* = 14 on the same cell size (h = 2/3, eps = 1.5 h)
R14 = ["-domain", "20,42", "-cells", "30,63", "-shape0_center", "0,15", "-shape0_radius", "14", "-images", "14"]
# `vesicle string -options_file input/fusion_demo.opts -domain 20,42 -cells 30,63 -shape0_center
# 0,15 -shape0_radius 14 -images 14 -string_dt_max 2000` (exp-saddle, 2026-12-21: 224 iterations,
# converged to -tol 1e-7; its saddle's residual 2e-13, index 1)
STRING14 = {"E_saddle": 1.1771291878168721, "E_start": 0.9437647208435918, "E_end": 1.1064764438405794,
            "barrier_forward": 0.2333644669732804, "barrier_backward": 0.07065274397629273}

# a k_G patch at the contact point, fixed in eps through the ladder (its edge on 1.5 cells: the
# scene is warned of, and both paths below share the grid's error); `vesicle string -options_file
# input/fusion_demo.opts` + R14 + PATCH + `-string_dt_max 2000` (2026-12-24: 176 iterations,
# converged to -tol 1e-7; its saddle's residual 2e-13, index 1)
PATCH = ["-kG_patch0_type", "ball", "-kG_patch0_center", "0,0", "-kG_patch0_radius", "4", "-kG_patch0_width", "1", "-kG_patch0_dkG", "0.25"]
STRING14_PATCH = {"E_saddle": 1.1631976807141067, "E_start": 0.94666166478968, "E_end": 1.1064754810591988,
                  "barrier_forward": 0.21653601592442673, "barrier_backward": 0.05672219965490788}
# the demo's string with the same patch (the first rung), 2026-12-24
STRING10_PATCH = {"barrier_forward": 0.17723758423239544, "barrier_backward": 0.006434153705130674}


def run(vesicle, mpi, args, ranks=None, cwd=None):
    cmd = (mpi + [str(ranks)] if ranks and mpi else []) + [vesicle, "string"] + args
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=cwd)
    return p.returncode, p.stderr


def stat(pid):
    """The fields of /proc/PID/stat after the command's name (state first), or None."""
    try:
        text = open("/proc/%d/stat" % pid).read()
    except OSError:
        return None
    return text[text.rindex(")") + 2:].split()


def descendants(pid):
    """Every process below pid (from /proc): mpiexec's ranks, also under a launcher's proxy."""
    parent = {}
    for d in os.listdir("/proc"):
        f = stat(int(d)) if d.isdigit() else None
        if f:
            parent[int(d)] = int(f[1])
    out, todo = [], [pid]
    while todo:
        kids = [c for c, q in parent.items() if q == todo[-1]]
        todo.pop()
        out += kids
        todo += kids
    return out


def alive(pid):
    """pid runs (a zombie has ended: it only waits to be reaped)."""
    f = stat(pid)
    return f is not None and f[0] != "Z"


def summary(out):
    return json.load(open(os.path.join(out, "summary.json")))


def images(path, prefix="image_"):
    with h5py.File(path, "r") as f:
        names = sorted(k for k in f if k.startswith(prefix))
        attrs = dict(f[names[0]].attrs)
        return [f[k][...] for k in names], attrs


def kept_points(path):
    """The points in a kept branch (0 if none is kept)."""
    if not os.path.exists(path):
        return 0
    with h5py.File(path, "r") as f:
        return sum(1 for k in f if k.startswith("image_"))


def weights(attrs):
    """The model's volume weight of an r-z cell (2 pi r dr dz, times 2 for the plane z = 0)."""
    nr, nz = int(attrs["cells0"]), int(attrs["cells1"])
    hr, hz = float(attrs["domain0"]) / nr, float(attrs["domain1"]) / nz
    r = (np.arange(nr) + 0.5) * hr
    return np.tile(2 * np.pi * r * hr * hz * 2, (nz, 1))


def demo(vesicle, mpi, top, check):
    """The demo's scene: its string is the ladder's first rung, its saddle the traced one's."""
    out = os.path.join(top, "demo")
    # the first rung named by a relative path: run.opts records it absolute (the restart below
    # runs from another directory)
    rel = TRACE[:TRACE.index("-ladder_start")] + ["-ladder_start", os.path.relpath(DEMO)] + TRACE[TRACE.index("-ladder_start") + 2:]
    rc, err = run(vesicle, mpi, rel + ["-init_apart", "10", "-out", out], ranks=2)
    check(rc == 0, "string -path trace on the demo's scene, 2 ranks (a branch each): exit %d %s" % (rc, err.strip().splitlines()[-1][:120] if rc else ""))
    if rc:
        return
    # the separated pair is the scene's spheres drawn 10 eps apart (the centre 5 eps up, its
    # mirror image 5 down): vesicle energy of that scene, 1 rank against the trace's 2
    p = subprocess.run([vesicle, "energy", "-options_file", DEMO, "-shape0_center", "0,16", "-json"], capture_output=True, text=True)
    e, s = json.loads(p.stdout)["E"], summary(out)
    check(abs(s["E_separated"] / e - 1) <= 1e-12 and s["barrier_forward_separated"] == s["E_saddle"] - s["E_separated"],
          "E_separated %.13f against vesicle energy of the pair drawn apart, %.13f (need within 1e-12); barrier_forward_separated %.6f = E_saddle - E_separated"
          % (s["E_separated"], e, s["barrier_forward_separated"]))
    s, ref = summary(out), summary(os.path.join(out, "stage_00"))
    for k, tol in (("E_saddle", 1e-8), ("E_start", 1e-8), ("E_end", 1e-8), ("barrier_forward", 1e-6), ("barrier_backward", 1e-6)):
        check(abs(s[k] - ref[k]) <= tol, "%s %.10f against the string's %.10f (need within %.0e)" % (k, s[k], ref[k], tol))
    check(s["components_start"] == 2 and s["components_end"] == 1 and s["saddle_index"] == 1,
          "the traced path runs from 2 components to 1 through a saddle of index %s" % s["saddle_index"])
    # the string's images against the traced path: where the string is accurate (away from the
    # neck's pinch, whose curvature its 12 images do not resolve: exp-trace measured the string's
    # own error there, 1.56e-2 at 12 images, 3.7e-3 at 24), within 1e-3 of the path's length
    strs, attrs = images(os.path.join(out, "stage_00", "string.h5"))
    w = weights(attrs)
    br = [images(os.path.join(out, "branch_%d.h5" % b))[0] for b in (0, 1)]
    sad = images(os.path.join(out, "saddle.h5"), "phi")[0][0]
    # the start's branch is the one nearer the string's first image
    d0 = [np.sqrt(np.sum(w * (b[-1] - strs[0]) ** 2)) for b in br]
    lo = 0 if d0[0] < d0[1] else 1
    P = br[lo][::-1] + [sad] + br[1 - lo]
    L = sum(np.sqrt(np.sum(w * (b - a) ** 2)) for a, b in zip(P[:-1], P[1:]))
    ialpha = [r["alpha"] for r in csv.DictReader(open(os.path.join(out, "stage_00", "mep.csv")))]
    dist = [distance_to_polyline(y, P, w) / L for y in strs]
    a_s = ref["saddle_alpha"]
    fission = [d for d, a in zip(dist, map(float, ialpha)) if a > a_s]
    check(max(fission) <= 1e-3, "the string's images on the fission side within %.2e of the traced path (need <= 1e-3; all images: %s)"
          % (max(fission), ", ".join("%.1e" % d for d in dist)))
    rows = [r for b in (0, 1) for r in csv.DictReader(open(os.path.join(out, "branch_%d.csv" % b))) if r["end"] == "0"]
    per = np.mean([int(r["newton_its"]) for r in rows])
    check(per <= 4, "%d traced points, %.2f Newton iterations a point (need <= 4: each starts near its answer)" % (len(rows), per))
    # branches cut at 3 points each stop with the limit named, kept for a restart, no summary
    short = os.path.join(top, "short")
    shutil.copytree(out, short)
    for f in os.listdir(short):
        if f.startswith("branch_") or f == "summary.json":
            os.remove(os.path.join(short, f))
    # (kept every 2 points: the third is kept because it is the last)
    rc, err = run(vesicle, mpi, ["-restart", short, "-trace_points", "3", "-checkpoint_every", "2"], ranks=2)
    lines = [l for l in err.splitlines() if l.startswith("vesicle: error:")]
    kept3 = all(kept_points(os.path.join(short, "branch_%d.part.h5" % b)) == 3 for b in (0, 1))
    check(rc == 1 and lines and "-trace_points 3 reached" in lines[0] and kept3 and not os.path.exists(os.path.join(short, "summary.json")),
          "branches cut at 3 points: exit %d, %s, both kept with 3 points: %s, no summary.json: %s" % (rc, lines[0][:100] if lines else repr(err[-200:]), kept3, not os.path.exists(os.path.join(short, "summary.json"))))
    # one branch's file in the other's place: a path from a minimum to itself is refused
    same = os.path.join(top, "same")
    shutil.copytree(out, same)
    os.remove(os.path.join(same, "summary.json"))
    shutil.copy(os.path.join(same, "branch_0.h5"), os.path.join(same, "branch_1.h5"))
    rc, err = run(vesicle, mpi, ["-restart", same], ranks=2)
    lines = [l for l in err.splitlines() if l.startswith("vesicle: error:")]
    check(rc == 1 and len(lines) == 1 and "both branches end at the same minimum" in lines[0] and not os.path.exists(os.path.join(same, "summary.json")),
          "both branches at one minimum: exit %d, %s, no summary.json: %s" % (rc, lines[0][:100] if lines else repr(err[-200:]), not os.path.exists(os.path.join(same, "summary.json"))))
    # the same branches, kept, joined under a largest step of 1: branch 0's minimum lies 1.32 from
    # its last point (its free Newton's jump), so its last stretch counts as untraced and is refused
    far = os.path.join(top, "far")
    shutil.copytree(out, far)
    os.remove(os.path.join(far, "summary.json"))
    rc, err = run(vesicle, mpi, ["-restart", far, "-trace_ell", "1"], ranks=2)
    lines = [l for l in err.splitlines() if l.startswith("vesicle: error:")]
    check(rc == 1 and len(lines) == 1 and "from its last traced point, beyond the largest step 1" in lines[0] and not os.path.exists(os.path.join(far, "summary.json")),
          "a minimum beyond the largest step from its branch's last point: exit %d, %s" % (rc, lines[0][:130] if lines else repr(err[-200:])))
    # a run stopped while its branches are traced (kept every 3 points) goes on from the points
    # kept and traces the same branches, bit for bit
    kept = os.path.join(top, "kept")
    shutil.copytree(out, kept)
    for f in os.listdir(kept):
        if f.startswith("branch_") or f == "summary.json":
            os.remove(os.path.join(kept, f))
    parts = [os.path.join(kept, "branch_%d.part.h5" % b) for b in (0, 1)]
    p = subprocess.Popen((mpi + ["2"] if mpi else []) + [vesicle, "string", "-restart", kept, "-checkpoint_every", "2"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 600
    while p.poll() is None and not any(map(os.path.exists, parts)) and time.time() < deadline:
        time.sleep(0.002)
    # the ranks killed as a crash would (mpiexec's descendants: each has a process group of its
    # own), gone before the restart; then mpiexec, which a rank's death ends
    ranks = descendants(p.pid)
    for pid in ranks:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    while any(alive(pid) for pid in ranks) and time.time() < deadline + 60:
        time.sleep(0.01)
    try:
        p.wait(timeout=30)
    except subprocess.TimeoutExpired:
        p.kill()
        p.wait()
    rc, err = run(vesicle, mpi, ["-restart", kept], ranks=2)
    on = [l for l in err.splitlines() if " goes on from point " in l]
    same = []
    for b in (0, 1):
        a, c = images(os.path.join(out, "branch_%d.h5" % b))[0], images(os.path.join(kept, "branch_%d.h5" % b))[0] if rc == 0 else []
        same.append(len(a) == len(c) and all(np.array_equal(x, y) for x, y in zip(a, c)))
    left = [f for f in os.listdir(kept) if ".part." in f]
    check(rc == 0 and on and all(same) and not left,
          "a traced run killed with its branches kept goes on from them: exit %d, %s; both branches bit for bit: %s; kept files left: %s"
          % (rc, on[0][len("string: trace: "):] if on else "nothing kept was taken up", same, left or "none"))
    # a restart of the finished run, from another directory, reads every stage's and branch's files
    # back, the first rung's scene from its run.opts (which must hold the scene's keys), and finds
    # the same path
    rc, err = run(vesicle, mpi, ["-restart", out], ranks=2, cwd=top)
    s2 = summary(out) if rc == 0 else {}
    same = [k for k in ("E_saddle", "barrier_forward", "barrier_backward") if s2.get(k) == s[k]]
    check(rc == 0 and len(same) == 3, "string -restart of the finished traced run: exit %d %s, the same saddle and barriers: %s"
          % (rc, err.strip().splitlines()[-1][:120] if rc else "", ", ".join(same) or "none"))


def ladder(vesicle, mpi, top, check):
    """One stage of the saddle's continuation, R* 10 -> 14, then the path traced at R* 14."""
    out = os.path.join(top, "ladder")
    rc, err = run(vesicle, mpi, TRACE + R14 + ["-out", out])
    check(rc == 0, "string -path trace at R* 14 from the demo's string: exit %d %s" % (rc, err.strip().splitlines()[-1][:120] if rc else ""))
    if rc:
        return
    st, s = summary(os.path.join(out, "stage_01")), summary(out)
    check(st["status"] == "converged" and st["iterations"] <= 15, "the stage 10 -> 14: %s in %d iterations (need <= 15), residual %.1e"
          % (st["status"], st["iterations"], st["residual"]))
    for k, tol in (("E_saddle", 1e-8), ("E_start", 1e-8), ("E_end", 1e-8), ("barrier_forward", 1e-6), ("barrier_backward", 1e-6)):
        check(abs(s[k] - STRING14[k]) <= tol, "%s %.10f against the string at R* 14, %.10f (need within %.0e)" % (k, s[k], STRING14[k], tol))
    check(s["saddle_index"] == 1, "the continued saddle's index %s (need 1)" % s["saddle_index"])
    # the stage's unstable mode, refined under the factored preconditioner once the saddle
    # converged, against Davidson's lowest eigenvalue at the traced saddle (measured 1.1e-4; the
    # refresh under the Helmholtz pair alone left 1.7e-3, and at R* = 87.5 the wrong sign)
    lam = s["saddle_eigenvalues"][0]
    check(abs(st["rho"] / lam - 1) <= 5e-4, "the stage's rho %.6e against Davidson's lowest eigenvalue %.6e (need within 5e-4 of it)" % (st["rho"], lam))


def ladder_field(vesicle, mpi, top, check):
    """The same stage with a k_G patch: the first rung runs with the scene's patch in place of its
    file's own (one that would change its barriers), the stage keeps it fixed in eps, and the
    traced path at R* 14 is the string's with the patch."""
    out, rung_file = os.path.join(top, "ladder-field"), os.path.join(top, "rung.opts")
    with open(DEMO) as f, open(rung_file, "w") as g:
        g.write(f.read() + "\n-kG_patch1_type ball\n-kG_patch1_center 0,20\n-kG_patch1_radius 2\n-kG_patch1_width 1\n-kG_patch1_dkG 0.9\n")
    at = TRACE.index("-ladder_start") + 1
    rc, err = run(vesicle, mpi, TRACE[:at] + [rung_file] + TRACE[at + 1:] + R14 + PATCH + ["-out", out])
    check(rc == 0, "string -path trace at R* 14 with a k_G patch: exit %d %s" % (rc, err.strip().splitlines()[-1][:120] if rc else ""))
    if rc:
        return
    rung, st, s = summary(os.path.join(out, "stage_00")), summary(os.path.join(out, "stage_01")), summary(out)
    said = [l for l in err.splitlines() if "first rung's string" in l]
    dropped = [l for l in err.splitlines() if "are replaced by the scene's" in l]
    check(rung["kG_field"] == "patches" and said and "with the scene's k_G patches" in said[0] and len(dropped) == 1,
          "the first rung ran with the scene's patch: kG_field %s, '%s'; its file's patch dropped with a warning: %s"
          % (rung["kG_field"], said[0][len("string: ladder: "):] if said else "no line", "yes" if dropped else "no"))
    for k in ("barrier_forward", "barrier_backward"):
        check(abs(rung[k] - STRING10_PATCH[k]) <= 1e-6, "the first rung's %s %.10f against the demo's string with the patch, %.10f (need within 1e-6)" % (k, rung[k], STRING10_PATCH[k]))
    check(st["status"] == "converged" and st["iterations"] <= 15, "the stage 10 -> 14 with the patch: %s in %d iterations (need <= 15)" % (st["status"], st["iterations"]))
    for k, tol in (("E_saddle", 1e-8), ("E_start", 1e-8), ("E_end", 1e-8), ("barrier_forward", 1e-6), ("barrier_backward", 1e-6)):
        check(abs(s[k] - STRING14_PATCH[k]) <= tol, "%s %.10f against the string at R* 14 with the patch, %.10f (need within %.0e)" % (k, s[k], STRING14_PATCH[k], tol))
    check(s["saddle_index"] == 1 and s["kG_field"] == "patches", "the traced saddle's index %s (need 1), kG_field %s" % (s["saddle_index"], s["kG_field"]))


# `vesicle string -options_file input/fusion_plane.opts -path trace -trace_from EDGE.h5` from the
# edge of `tools/edge_state.py --blend 11,12 --tol 0.02` (2026-12-25, 1 rank; 20 iterations of the
# saddle search, residual 1.7e-13, index 1)
PLANE = os.path.join(INPUT, "fusion_plane.opts")
PLANE_SADDLE = 0.7612867612


def relax_min(vesicle, top, name, run_dir):
    """The minimum Newton finds alone from a relax run's final state, at that run's targets (its
    -A0, -V0): its summary, or None."""
    out = os.path.join(top, name)
    p = subprocess.run([vesicle, "relax", "-run", run_dir, "-step", "newton", "-rtol", "1e-10", "-steps", "200", "-every", "0",
                        "-index", "1", "-out", out], capture_output=True, text=True)
    return summary(out) if p.returncode == 0 else None


def plane(vesicle, mpi, top, check):
    """The vesicle and the flat membrane: edge, saddle search, traced path, and its ends."""
    edge = os.path.join(top, "edge")
    p = subprocess.run([sys.executable, os.path.join(os.path.dirname(HERE), "tools", "edge_state.py"), "--binary", vesicle,
                        "--scene", PLANE, "--blend", "11.4,11.5", "--tol", "0.05", "--steps", "2000", "--out", edge], capture_output=True, text=True)
    said = (p.stdout + p.stderr).strip().splitlines() or ["(nothing printed)"]
    check(p.returncode == 0 and os.path.exists(os.path.join(edge, "edge.h5")), "tools/edge_state.py: exit %d %s" % (p.returncode, said[-1][:140]))
    if p.returncode:
        return
    e = json.load(open(os.path.join(edge, "edge.json")))
    out = os.path.join(top, "plane")
    # the file named relative to the run's folder: run.opts must keep it from anywhere
    rc, err = run(vesicle, mpi, ["-options_file", PLANE, "-path", "trace", "-trace_from", "edge/edge.h5", "-progress", "0", "-out", out], cwd=top)
    check(rc == 0, "string -path trace -trace_from the edge: exit %d %s" % (rc, err.strip().splitlines()[-1][:120] if rc else ""))
    if rc:
        return
    st, s = summary(os.path.join(out, "stage_01")), summary(out)
    check(st["status"] == "converged" and st["iterations"] <= 40, "the saddle search from the edge (blend %.4f to %.4f): %s in %d iterations (need <= 40), residual %.1e"
          % (e["bracket"][0], e["bracket"][1], st["status"], st["iterations"], st["residual"]))
    check(abs(s["E_saddle"] - PLANE_SADDLE) <= 1e-8 and s["saddle_index"] == 1, "the saddle E %.10f against %.10f (need within 1e-8), index %s (need 1)"
          % (s["E_saddle"], PLANE_SADDLE, s["saddle_index"]))
    check(s["components_start"] == 2 and s["components_end"] == 1, "the path joins the vesicle to the plane: components %d to %d (need 2 to 1)" % (s["components_start"], s["components_end"]))
    # each end against the minimum Newton finds alone from that side's flow
    for end, side, name in (("E_start", e["runs"][0], "apart"), ("E_end", e["runs"][1], "joined")):
        m = relax_min(vesicle, top, "min_" + name, side)
        check(m is not None and abs(s[end] - m["E"]) <= 1e-8 and m["index"] == 0, "%s %.10f against the %s minimum by Newton alone, %s, index %s (need within 1e-8, index 0)"
              % (end, s[end], name, "%.10f" % m["E"] if m else "failed", m["index"] if m else "-"))
    # a restart from another folder, the edge's file gone: the run's stage holds what it needs
    # (run.opts names the file by its absolute path; a restart does not read it)
    elsewhere = os.path.join(top, "elsewhere")
    os.makedirs(elsewhere)
    os.rename(os.path.join(edge, "edge.h5"), os.path.join(edge, "edge.moved.h5"))
    p = subprocess.run([vesicle, "string", "-restart", out], capture_output=True, text=True, cwd=elsewhere)
    os.rename(os.path.join(edge, "edge.moved.h5"), os.path.join(edge, "edge.h5"))
    r = summary(out) if p.returncode == 0 else {}
    check(p.returncode == 0 and r.get("E_saddle") == s["E_saddle"] and r.get("barrier_forward") == s["barrier_forward"],
          "a restart of the finished run from another folder without the edge's file: exit %d, the same saddle and barriers: %s"
          % (p.returncode, "yes" if r.get("E_saddle") == s["E_saddle"] else (p.stderr.strip().splitlines() or ["no"])[-1][:100]))
    out2 = os.path.join(top, "plane2")
    rc, err = run(vesicle, mpi, ["-options_file", PLANE, "-path", "trace", "-trace_from", os.path.join(edge, "edge.h5"), "-progress", "0", "-out", out2], ranks=2)
    s2 = summary(out2) if rc == 0 else {}
    worst = max(abs(s2[k] - s[k]) for k in ("E_saddle", "E_start", "E_end")) if s2 else float("nan")
    check(rc == 0 and worst <= 1e-9, "2 ranks: the saddle and the ends within %.1e of 1 rank's (need 1e-9)" % worst)


def bad_input(vesicle, mpi, top, check):
    """Each mistake: one line naming the key, exit 2, and no output folder."""
    # the demo's scene with k_G from a file (a constant -0.8 on its grid): refused as a first rung
    # or as the scene, before anything runs
    kg, plain, filed = (os.path.join(top, n) for n in ("kG.h5", "no_kG.opts", "kG_file.opts"))
    with h5py.File(kg, "w") as f:
        d = f.create_dataset("kG", data=-0.8 * np.ones((45, 21)))
        for k, v in (("cells0", 21), ("cells1", 45), ("domain0", 14.0), ("domain1", 30.0), ("geometry", np.bytes_("axisymmetric"))):
            d.attrs[k] = v
    with open(DEMO) as f:
        text = "\n".join(l for l in f.read().splitlines() if not l.startswith("-kG "))
    open(plain, "w").write(text + "\n")
    open(filed, "w").write(text + "\n-kG_file %s\n" % kg)
    wide = os.path.join(top, "wide.opts")  # the demo in a box 24 eps wide: room for a patch of r 4, w 2
    open(wide, "w").write(text + "\n-kG -1\n-domain 24,30\n-cells 36,45\n")
    nomode = os.path.join(top, "no_mode.h5")  # a field on the demo's grid without its mode
    with h5py.File(nomode, "w") as f:
        d = f.create_dataset("phi", data=-np.ones((45, 21)))
        for k, v in (("cells0", 21), ("cells1", 45), ("domain0", 14.0), ("domain1", 30.0), ("geometry", np.bytes_("axisymmetric"))):
            d.attrs[k] = v
    FROM = ["-options_file", DEMO, "-path", "trace", "-trace_from"]
    nested = os.path.join(top, "nested.opts")  # names a file relative to its own folder, not the cwd
    open(nested, "w").write("-options_file fusion_demo.opts\n")
    at = TRACE.index("-ladder_start") + 1
    patch42 = PATCH[:4] + ["-kG_patch0_radius", "4", "-kG_patch0_width", "2", "-kG_patch0_dkG", "0.5"]
    cases = [
        ("a first rung with a k_G file", TRACE[:TRACE.index("-ladder_start") + 1] + [filed] + TRACE[TRACE.index("-ladder_start") + 2:],
         "-ladder_start: its scene gives k_G from a file"),
        ("a k_G file", ["-options_file", filed] + TRACE[2:], "-kG_file: not with -path trace"),
        ("a patch the first rung's box cuts", TRACE + R14 + patch42, "in the first rung's box (-ladder_start)"),
        ("a patch a stage's box cuts", TRACE[:at] + [wide] + TRACE[at + 1:] + R14 + ["-ladder", "12"] + patch42, "in the ladder's box at R* = 12"),
        ("no first rung", ["-options_file", DEMO, "-path", "trace"], "-ladder_start: expected the scene file"),
        ("a first rung naming a file it cannot reach", TRACE[:at] + [nested] + TRACE[at + 1:], "which its options name"),
        ("a saddle's field and a ladder", FROM + [nomode, "-ladder_start", DEMO], "-trace_from: the saddle search starts from this file"),
        ("a saddle's field and rungs", FROM + [nomode, "-ladder", "8"], "-trace_from: the saddle search starts from this file"),
        ("a saddle's field and a ladder's box", FROM + [nomode, "-ladder_box", "1.4,3"], "-trace_from: the saddle search starts from this file"),
        ("a missing saddle's field", FROM + ["/no/such.h5"], "-trace_from: cannot read"),
        ("a saddle's field without its mode", FROM + [nomode], "has no field /mode"),
        ("a missing start", ["-options_file", DEMO, "-path", "trace", "-ladder_start", "/no/such.opts"], "-ladder_start: cannot read"),
        ("a rung above the scene", TRACE + ["-ladder", "12"], "-ladder: expected radii below the scene's"),
        ("rungs out of order", TRACE + R14 + ["-ladder", "13,12"], "-ladder: expected increasing radii"),
        ("a box of one number", TRACE + ["-ladder_box", "1.4"], "-ladder_box: expected 2 multiples"),
        ("a turn too large", TRACE + ["-trace_theta", "2"], "-trace_theta: expected a turn per step in (0, 1)"),
        ("penalties", TRACE + ["-constraint_method", "augmented"], "-constraint_method: -step newton solves for the exact multipliers"),
        ("a step of no length", TRACE + ["-trace_ell", "0"], "-trace_ell: expected a largest arc step > 0"),
        ("a held centroid up a ladder", TRACE + ["-constrain", "area,volume,centroid"], "-constrain centroid: with -path trace only from -trace_from"),
    ]
    for name, args, want in cases:
        out = os.path.join(top, "bad")
        rc, err = run(vesicle, mpi, args + ["-out", out])
        lines = [l for l in err.splitlines() if l.strip()]
        check(rc == 2 and len(lines) == 1 and want in lines[0] and not os.path.exists(out),
              "%s: exit %d, %d line(s), '%s'" % (name, rc, len(lines), lines[0][:110] if lines else ""))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("vesicle")
    ap.add_argument("what", choices=["demo", "ladder", "ladder-field", "plane", "bad-input"])
    ap.add_argument("--mpiexec", default="")
    a = ap.parse_args()
    mpi = shlex.split(a.mpiexec)
    top = tempfile.mkdtemp(prefix="vesicle-trace-")
    check = Checks()
    try:
        {"demo": demo, "ladder": ladder, "ladder-field": ladder_field, "plane": plane, "bad-input": bad_input}[a.what](a.vesicle, mpi, top, check)
    finally:
        shutil.rmtree(top, ignore_errors=True)
    check.finish()


if __name__ == "__main__":
    sys.exit(main())
