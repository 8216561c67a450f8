#!/usr/bin/python3
"""End-to-end checks of `vesicle relax -step newton`: the steady states of the gradient-flow steps,
the iteration counts, the stop on a failed iteration, restart, and bad input.

usage: check_newton.py VESICLE steady|jacobian|scaling|factored|stop|ranks [--mpiexec "CMD -n"]
Each check prints one line (ok/FAIL) and the run ends with 'N passed, N failed'.
"""
import argparse
import os
import shlex
import subprocess

from checks import Checks
from check_relax import DEFAULT_SCENES, INPUT, Runs, own_lines

QUIET = ["-every", "0", "-progress", "0"]
NEWTON = ["-step", "newton"] + QUIET
# The validation pair (input/two_spheres_rz.opts) at its steady state, measured 2026-12-16 with the
# scene's own linearized step to a residual 1e-10 of its first (-rtol 1e-10 -etol 0: 7035 steps,
# 318 s): E, E_B, E_G. The pair's distance is a soft mode: a residual of 4e-11 leaves it where
# E_B and E_G, each linear in it, are known to ~3e-10, E (stationary in it) to ~4e-11.
PAIR_STEADY = (0.9178902308951924, 1.9407901677064527, -1.0228999368112603)


def capsule(R):
    """The issue's prolate capsule at radius R: L = 1.753 R, k_G = 0, both constraints, h = eps/2,
    the half box with the z = 0 plane, 8 eps of margin beyond the relaxed shape, whose tip lies
    0.08 R beyond the capsule's (tools/bench_newton.py's boxes)."""
    Lr, Lz = R + 8, -(-(196 * R + 800) // 100)
    return ["-domain", "%d,%d" % (Lr, Lz), "-cells", "%d,%d" % (2 * Lr, 2 * Lz), "-symmetry", "z", "-shape0_type", "capsule",
            "-shape0_center", "0,0", "-shape0_radius", str(R), "-shape0_length", "%g" % round(1.753 * R, 4), "-kG", "0"]


def steady(runs, check):
    """Newton lands on the steady states the gradient-flow steps relaxed to (tests/check_relax.py
    DEFAULT_SCENES, measured to a residual 1e-12 of the first; the pair measured here)."""
    for name, args, Einf in DEFAULT_SCENES:
        s, _ = runs.relax(args + NEWTON + ["-rtol", "1e-10"])
        err = s["E"] / Einf - 1
        # measured 2026-12-16: sphere 5 iterations, E 2.3e-14 from the reference; capsule 11, 3.3e-12
        check(s["status"] == "converged" and abs(err) < 1e-10 and s["steps"] <= 20 and abs(s["dA_rel"]) < 1e-12 and abs(s["dV_rel"]) < 1e-12,
              "newton, %s: %s after %d iterations (%.2f s), E = %.13f, %.1e from the gradient flow's steady state (need converged, within 1e-10, "
              "at most 20 iterations), dA/A0 %.1e, dV/V0 %.1e (need < 1e-12)"
              % (name, s["status"], s["steps"], s["wall_s"], s["E"], err, s["dA_rel"], s["dV_rel"]))
    s, _ = runs.relax(["-options_file", os.path.join(INPUT, "two_spheres_rz.opts")] + NEWTON + ["-rtol", "1e-10"])
    errs = [abs(s[k] / ref - 1) for k, ref in zip(("E", "E_B", "E_G"), PAIR_STEADY)]
    check(s["status"] == "converged" and s["components"] == 2 and errs[0] < 1e-10 and max(errs) < 2e-9 and s["steps"] <= 60,
          "newton, the validation pair (two spheres, r-z, k_G = -k): %s after %d iterations (%.2f s; the linearized step: 7035 steps, 318 s), "
          "components %d, rel. differences to the linearized step's E %.1e, E_B %.1e, E_G %.1e (need converged, 2, E within 1e-10, E_B, E_G "
          "within 2e-9: the soft mode, at most 60 iterations)" % (s["status"], s["steps"], s["wall_s"], s["components"], errs[0], errs[1], errs[2]))


OCTANT = ["-geometry", "cartesian", "-domain", "10,10,10", "-cells", "20,20,20", "-symmetry", "x,y,z", "-shape0_type", "sphere",
          "-shape0_center", "0,0,0", "-shape0_radius", "6.5", "-m", "-0.05", "-kG", "-1"]


def jacobian(runs, check):
    """-newton_jacobian analytic (the second variation, tested against differences of mu by
    model_hessian) lands where the finite-difference product does, in as many iterations, in
    r-z and in 3D with k_G and m (measured 2026-12-16: 11 = 11 and 6 = 6 iterations)."""
    for name, args in (("r-z capsule", DEFAULT_SCENES[1][1]), ("3D octant sphere, k_G = -1, m = -0.05", OCTANT)):
        fd, _ = runs.relax(args + NEWTON + ["-rtol", "1e-10"])
        an, _ = runs.relax(args + NEWTON + ["-rtol", "1e-10", "-newton_jacobian", "analytic"])
        gap = max(abs(an[k] / fd[k] - 1) for k in ("E", "E_B", "A", "V"))
        check(fd["status"] == an["status"] == "converged" and gap < 1e-10 and abs(an["steps"] - fd["steps"]) <= 2,
              "newton, %s: analytic Jacobian %d iterations, finite difference %d (need within 2), steady states within %.1e (need < 1e-10)"
              % (name, an["steps"], fd["steps"], gap))


def scaling(runs, check):
    """Newton iterations to a residual 1e-8 of the first on the capsule at R = 10 and 20. From the
    capsule the count still grows with R (README, Newton): each count has the measured count's
    regression bound, and the growth from R = 10 to 20 is bounded too; from the solved R/2 capsule
    scaled up it does not (R = 40 from R = 20 in at most 2 more than R = 20 from R = 10). The
    profile update against the linear one (-newton_update linear -newton_merit residual, the
    defaults before): the same steady state in fewer iterations. Then -newton_deflate 4 (the shape
    modes exact in the preconditioner) and the R = 20 capsule from the solved R = 10 one scaled up
    (tools/rescale_field.py, the R = 20 capsule's own targets): the same steady state within
    1e-10, the latter in fewer Newton iterations."""
    counts, plain = {}, {}
    # measured 2026-12-17: 7 and 11 iterations (the linear update: 11 and 28)
    for R, bound in ((10, 15), (20, 25)):
        s, out = runs.relax(capsule(R) + NEWTON + ["-rtol", "1e-8"])
        counts[R], plain[R] = s["steps"], (s, out)
        check(s["status"] == "converged" and s["steps"] <= bound and abs(s["dA_rel"]) < 1e-10 and abs(s["dV_rel"]) < 1e-10,
              "newton, capsule R = %d (%d cells): %s after %d iterations, %.1f s, %.0f Krylov iterations each (need converged, at most %d)"
              % (R, s["cells"][0] * s["cells"][1], s["status"], s["steps"], s["wall_s"], s["solver_its_per_step"], bound))
    # the growth from the capsule, measured 2026-12-17 and 2026-12-21: 7 -> 11 iterations, 1.57-fold;
    # the margin: 2 is the ratio that one iteration more at R = 20 and one fewer at R = 10 would
    # give (12 / 6), the smallest step a count can take being one iteration
    growth = counts[20] / counts[10]
    check(growth <= 2.0, "newton: iterations grow %.2f-fold from R = 10 to R = 20 (%d -> %d; need at most 2-fold, measured 1.57)"
          % (growth, counts[10], counts[20]))
    ref = plain[20][0]
    s, _ = runs.relax(capsule(20) + NEWTON + ["-rtol", "1e-8", "-newton_update", "linear", "-newton_merit", "residual"])
    gap = abs(s["E"] / ref["E"] - 1)
    check(s["status"] == "converged" and gap < 1e-10 and ref["steps"] <= 0.6 * s["steps"],
          "newton, capsule R = 20, the profile update: %d iterations, the linear one %d (%s; need at most 0.6 as many), E %.1e apart (need < 1e-10)"
          % (ref["steps"], s["steps"], s["status"], gap))
    # measured 2026-12-17: 14 iterations of 139 Krylov iterations each (130 without); in the box
    # 2 eps shorter (28 x 46) 16 of 85: the coarse grid's placement decides (README, Newton)
    s, _ = runs.relax(capsule(20) + NEWTON + ["-rtol", "1e-8", "-newton_deflate", "4"])
    gap = abs(s["E"] / ref["E"] - 1)
    check(s["status"] == "converged" and gap < 1e-10 and s["steps"] <= 40,
          "newton -newton_deflate 4, capsule R = 20: %s after %d iterations of %.0f Krylov iterations each (without: %d of %.0f; need converged, "
          "at most 40 iterations), E %.1e from the undeflated run's (need < 1e-10)"
          % (s["status"], s["steps"], s["solver_its_per_step"], ref["steps"], ref["solver_its_per_step"], gap))
    scene = scaled_up(runs, plain[10][1], capsule(20), ref)
    half, _ = runs.relax(scene + NEWTON + ["-rtol", "1e-8"])
    gap = abs(half["E"] / ref["E"] - 1)
    check(half["status"] == "converged" and gap < 1e-10 and half["steps"] < ref["steps"],
          "newton, capsule R = 20 from the solved R = 10 one scaled up: %s after %d iterations (from the capsule: %d; need converged, fewer), "
          "E %.1e from the capsule start's (need < 1e-10)" % (half["status"], half["steps"], ref["steps"], gap))
    # measured 2026-12-17: R = 20 and R = 40 from R/2 in 6 iterations each (and R = 80, README)
    t, _ = runs.relax(capsule(40) + NEWTON + ["-steps", "0"])
    s, _ = runs.relax(scaled_up(runs, plain[20][1], capsule(40), t) + NEWTON + ["-rtol", "1e-8"])
    check(s["status"] == "converged" and s["steps"] <= half["steps"] + 2,
          "newton, capsule R = 40 from the solved R = 20 one scaled up: %s after %d iterations (R = 20 from R = 10: %d; need converged, "
          "at most 2 more)" % (s["status"], s["steps"], half["steps"]))


def scaled_up(runs, solved, keys, target):
    """The keys of the capsule grid `keys` started from the solved run folder `solved` scaled up
    twofold (tools/rescale_field.py), with the targets A0, V0 of the summary `target`."""
    domain, cells = keys[keys.index("-domain") + 1], keys[keys.index("-cells") + 1]
    init = os.path.join(runs.folder() + ".h5")
    subprocess.run(["/usr/bin/python3", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools", "rescale_field.py"),
                    os.path.join(solved, "final.h5"), init, "--scale", "2", "--cells", cells, "--domain", domain], check=True, capture_output=True)
    return ["-domain", domain, "-cells", cells, "-symmetry", "z", "-init", init, "-A0", repr(target["A0"]), "-V0", repr(target["V0"]), "-kG", "0"]


def factored(runs, check):
    """-newton_pc factored (the default) against the Helmholtz pair on the R = 20 capsule: the same
    steady state with a fraction of the Krylov iterations (its K solves see the interface's shape
    modes the pair charges 4c); and started from a shift below K's lowest eigenvalue, CG finds K
    indefinite, the shift is raised, and the run lands on the same state."""
    ref, _ = runs.relax(capsule(20) + NEWTON + ["-rtol", "1e-8"])
    # measured 2026-12-24: 11 iterations of 25 Krylov iterations each (bulk: 23); the pair 11 of 130
    s, _ = runs.relax(capsule(20) + NEWTON + ["-rtol", "1e-8", "-newton_pc", "helmholtz"])
    gap = abs(s["E"] / ref["E"] - 1)
    check(ref["status"] == s["status"] == "converged" and gap < 1e-10 and ref["solver_its_per_step"] <= 0.3 * s["solver_its_per_step"],
          "newton -newton_pc factored, capsule R = 20: %d iterations of %.0f Krylov iterations each, the Helmholtz pair %d of %.0f "
          "(need converged, at most 0.3 as many Krylov iterations), E %.1e apart (need < 1e-10)"
          % (ref["steps"], ref["solver_its_per_step"], s["steps"], s["solver_its_per_step"], gap))
    # the K solves under the bulk's (2 - Lap_2) instead of the cycle on K: the same state
    s, _ = runs.relax(capsule(20) + NEWTON + ["-rtol", "1e-8", "-newton_factored_cycle", "bulk"])
    gap = abs(s["E"] / ref["E"] - 1)
    check(s["status"] == "converged" and gap < 1e-10,
          "newton -newton_factored_cycle bulk, capsule R = 20: %s after %d iterations of %.0f Krylov iterations each (the cycle on K: %d of %.0f), "
          "E %.1e apart (need converged, < 1e-10)" % (s["status"], s["steps"], s["solver_its_per_step"], ref["steps"], ref["solver_its_per_step"], gap))
    out = runs.folder()
    rc, log, err = runs.raw(capsule(20) + NEWTON + ["-rtol", "1e-8", "-newton_factored_shift", "0.001", "-info", ":ksp", "-out", out])
    raised = (log + err).count("sigma raised")
    s = runs_summary(out)
    gap = abs(s["E"] / ref["E"] - 1)
    check(rc == 0 and raised >= 1 and s["status"] == "converged" and gap < 1e-10,
          "newton -newton_factored_shift 0.001, capsule R = 20: K found indefinite and the shift raised %d times, %s after %d iterations "
          "(need raised, converged), E %.1e from the default's (need < 1e-10)" % (raised, s["status"], s["steps"], gap))


def stop(runs, check):
    """A failed iteration keeps the state: the stop names SNES's reason, the checkpoint is the
    state it failed from (a restart from it converges to the steady state); a restart continues a
    run exactly; and bad input is one line naming the key."""
    name, args, Einf = DEFAULT_SCENES[1]
    out = runs.folder()
    rc, _, err = runs.raw(args + NEWTON + ["-ksp_max_it", "1", "-snes_max_linear_solve_fail", "1", "-out", out])
    lines = [l for l in own_lines(err) if l.startswith("vesicle: error")]
    s = runs_summary(out)
    check(rc != 0 and len(lines) == 1 and "DIVERGED_LINEAR_SOLVE" in lines[0] and s["status"] == "diverged" and os.path.exists(os.path.join(out, "checkpoint.h5")),
          "newton, every linear solve cut at one iteration and refused: exit %d, status %s, checkpoint %s, the error: %s"
          % (rc, s["status"], "kept" if os.path.exists(os.path.join(out, "checkpoint.h5")) else "missing", lines[0] if lines else "(none)"))
    rc, _, err = runs.raw(["-restart", out, "-ksp_max_it", "300", "-rtol", "1e-10"])
    s = runs_summary(out)
    check(rc == 0 and s["status"] == "converged" and abs(s["E"] / Einf - 1) < 1e-10,
          "newton, restarted from that checkpoint: %s after %d iterations, E %.1e from the steady state (need converged, within 1e-10)"
          % (s["status"], s["steps"], s["E"] / Einf - 1))
    # PCG-PFMG, not the direct solve: a process times its own FFTW_MEASURE plans, whose round-off
    # differs from run to run, and Newton's early iterations amplify it (measured 1.6e-5 after 6
    # in the sanitizer build; 0 with PFMG and in the release build)
    pfmg = NEWTON + ["-solver", "pfmg"]
    whole, _ = runs.relax(args + pfmg + ["-steps", "6"])
    part, pout = runs.relax(args + pfmg + ["-steps", "3"])
    rc, _, err = runs.raw(["-restart", pout, "-steps", "6"])
    part = runs_summary(pout)
    gap = max(abs(part[k] / whole[k] - 1) for k in ("E", "A", "V", "residual"))
    check(rc == 0 and part["steps"] == 6 and gap < 1e-12,
          "newton, 3 iterations, then a restart to 6 = 6 iterations: largest rel. difference of E, A, V, residual %.1e (need < 1e-12)" % gap)
    base = args + NEWTON + ["-steps", "2"]
    cases = [
        ("augmented Lagrangian", base + ["-constraint_method", "augmented"], "-constraint_method: -step newton solves for the exact multipliers"),
        ("Anderson", base + ["-anderson", "4"], "-anderson: not with -step newton"),
        ("unknown preconditioner", base + ["-newton_pc", "jacobi"], "-newton_pc: expected helmholtz|linearized|factored"),
        ("dt cap below dt", base + ["-newton_dt_max", "10"], "-newton_dt_max: expected a largest pseudo-time step >= -dt"),
        ("coarse spacing below eps", base + ["-newton_deflate", "0.5"], "-newton_deflate: expected a coarse spacing >= 1 (eps), or 0 for none"),
        ("no shift", base + ["-newton_factored_shift", "0"], "-newton_factored_shift: expected a shift > 0"),
        ("unknown K cycle", base + ["-newton_factored_cycle", "amg"], "-newton_factored_cycle: expected k|bulk"),
    ]
    for what, a, want in cases:
        out = runs.folder()
        rc, _, err = runs.raw(a + ["-out", out])
        got = own_lines(err)
        check(rc == 2 and len(got) == 1 and want in got[0] and not os.path.exists(out),
              "newton bad input, %s: exit %d, %s" % (what, rc, got[0] if got else "(no message)"))
    # forces only evaluates a state: a run's own -step (forces -run DIR reads its run.opts) is
    # read and changes nothing
    outs = [runs.folder(), runs.folder()]
    ps = [subprocess.run([runs.vesicle, "forces"] + args + extra + ["-out", o], capture_output=True, text=True)
          for extra, o in ((["-step", "newton"], outs[0]), ([], outs[1]))]
    same = all(p.returncode == 0 for p in ps) and open(os.path.join(outs[0], "summary.json")).read().split('"wall_s"')[0] == open(os.path.join(outs[1], "summary.json")).read().split('"wall_s"')[0]
    check(same, "forces -step newton: exit %d, the same summary as without it: %s" % (ps[0].returncode, same))


def ranks(runs, check):
    """On 2 ranks (the Helmholtz pair by PCG-PFMG, the multipliers on rank 0) Newton lands on the
    same state as on one (measured 2026-12-16: 13 iterations, E 3.3e-12 from the reference), with
    and without -newton_deflate (its coarse modes are chosen from norms summed over the ranks)."""
    name, args, Einf = DEFAULT_SCENES[1]
    for extra in ([], ["-newton_deflate", "4"]):
        s, _ = runs.relax(args + NEWTON + ["-rtol", "1e-10"] + extra, ranks=2)
        err = s["E"] / Einf - 1
        check(s["status"] == "converged" and s["solver"] == "pfmg" and abs(err) < 1e-10 and abs(s["dA_rel"]) < 1e-12 and abs(s["dV_rel"]) < 1e-12,
              "newton%s, %s on 2 ranks (%s): %s after %d iterations, E %.1e from the steady state (need converged, within 1e-10), dA/A0 %.1e, dV/V0 %.1e"
              % (" " + " ".join(extra) if extra else "", name, s["solver"], s["status"], s["steps"], err, s["dA_rel"], s["dV_rel"]))


def runs_summary(out):
    from check_relax import summary
    try:
        return summary(out)
    except (OSError, ValueError):
        return {"status": "none", "steps": -1, "E": float("nan")}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("vesicle")
    ap.add_argument("what", choices=["steady", "jacobian", "scaling", "factored", "stop", "ranks"])
    ap.add_argument("--mpiexec", default="mpiexec --allow-run-as-root --oversubscribe -n")
    a = ap.parse_args()
    check, runs = Checks(), Runs(a.vesicle, shlex.split(a.mpiexec))
    try:
        {"steady": steady, "jacobian": jacobian, "scaling": scaling, "factored": factored, "stop": stop, "ranks": ranks}[a.what](runs, check)
    finally:
        runs.close()
    check.finish()


if __name__ == "__main__":
    main()
