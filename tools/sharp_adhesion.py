#!/usr/bin/python3
"""The sharp-interface shape of an axisymmetric vesicle bound to the plane z = 0 (Seifert and
Lipowsky, Phys. Rev. A 42, 4768 (1990)): the reference the phase-field adhesion is checked against.

The model: F = (k/2) int (C1 + C2)^2 dA - W A* at fixed area A and volume V (or A only), no
spontaneous curvature, A* the bound disc. The paper's convention is the same (bending energy
(k/2)(C1 + C2)^2, w = W R^2 / k, R = sqrt(A / 4 pi)), in which the bound-unbound transition of
a vesicle with free volume is at w_a = 2 and the contact curvature is sqrt(2 W / k); the program's
E_B = 1 for a sphere is the same k (8 pi k). The free meridian, from the contact line (s = 0) to
the pole, in arc length s with the tangent angle psi (r' = cos psi, z' = sin psi), solves the
Euler-Lagrange equations of
    L = (r / 2) (psi' + sin psi / r)^2 + sigma r - (p / 2) r^2 sin psi + gamma (r' - cos psi)
(units k = 1, R = 1), gamma the multiplier of r' = cos psi, sigma the tension, p the pressure.
At the contact line psi = 0 and the free end's transversality with the bound disc's energy
(sigma - W) pi r_c^2 gives gamma = (sigma - W) r_c; the free total length gives H = 0, and the
two together the contact curvature psi' = sqrt(2 W). scipy's solve_bvp solves it in t = s / L.

usage:
  sharp_adhesion.py --v 0.9 --w 6 [--A 5026.5] [--contour FILE.csv] [--plot FILE.png]
  sharp_adhesion.py --w 6 --free-volume           # area held only (p = 0)
  sharp_adhesion.py --v 0.9 --free                # the free (unbound) vesicle
  sharp_adhesion.py --compare RUN_DIR [--plot F]  # a phase-field run against its sharp shape
  sharp_adhesion.py --check                       # the known limits
Printed: E_B (8 pi k), E_W = -W A* (8 pi k), contact radius, height (top of the vesicle), the
contact curvature; with --A in eps^2 the lengths are in eps and W in the program's 8 pi k / eps^2.
"""
import argparse
import json
import math
import pathlib
import sys

import numpy as np
from scipy.integrate import solve_bvp, cumulative_trapezoid
from scipy.optimize import brentq

DELTA = 1e-3  # the pole's offset: the series start r = delta, psi = pi - psi' delta (error delta^3)
TOL = 1e-8


def rhs(t, y, p, pressure=None):
    """d/dt of (psi, u = psi', r, gamma, z, int r ds, int r^2 sin psi ds, E_B) for t = s / L."""
    psi, u, r, gam = y[0], y[1], y[2], y[3]
    L, sig = p[0], p[1]
    pr = p[2] if pressure is None else pressure
    s, c = np.sin(psi), np.cos(psi)
    return L * np.array([
        u,
        -c * u / r + s * c / r**2 - 0.5 * pr * r * c + gam * s / r,
        c,
        0.5 * (u**2 - s**2 / r**2) + sig - pr * r * s,
        s,
        r,
        r**2 * s,
        r * (u + s / r) ** 2 / 8,  # E_B in 8 pi k: (1/8pi)(1/2) int (C1+C2)^2 2 pi r ds
    ])


def pole_end(yb):
    """The top pole at s = L + delta: r -> delta, psi -> pi - u delta."""
    return [yb[2] - DELTA, yb[0] - (math.pi - yb[1] * DELTA)]


def area_volume(ya, yb, bound):
    """Whole-vesicle A and V (R = 1 units), with the caps the offsets leave out."""
    rc = ya[2] if bound else 0.0
    caps = 1 if bound else 2
    A = 2 * math.pi * (yb[5] - ya[5]) + math.pi * rc**2 + caps * math.pi * DELTA**2
    V = math.pi * (yb[6] - ya[6])
    return A, V


def make_bc(v, w, bound, pressure):
    """Boundary conditions: contact line (bound) or bottom pole (free), top pole, A = 4 pi, and
    V = v 4 pi / 3 unless the pressure is given."""
    C = math.sqrt(2 * w)

    def bc(ya, yb, p):
        sig = p[1]
        if bound:
            start = [ya[0], ya[1] - C, ya[3] - (sig - w) * ya[2]]
        else:
            start = [ya[0] - ya[1] * DELTA, ya[2] - DELTA, ya[3] - sig * DELTA]
        start += [ya[4], ya[5], ya[6], ya[7]]
        A, V = area_volume(ya, yb, bound)
        res = start + pole_end(yb) + [A - 4 * math.pi]
        if pressure is None:
            res.append(V - v * 4 * math.pi / 3)
        return np.array(res)
    return bc


def states_from_curve(psi, rho_of_psi, r0, z0):
    """All states along a curve given by its tangent angle and radius of curvature (a guess)."""
    ds = rho_of_psi * np.gradient(psi)
    s = np.concatenate([[0], np.cumsum(0.5 * (ds[1:] + ds[:-1]))])
    r = r0 + cumulative_trapezoid(np.cos(psi), s, initial=0)
    z = z0 + cumulative_trapezoid(np.sin(psi), s, initial=0)
    r = np.maximum(r, DELTA)
    u = 1 / rho_of_psi
    y = np.zeros((8, len(s)))
    y[0], y[1], y[2], y[4] = psi, u, r, z
    y[5] = cumulative_trapezoid(r, s, initial=0)
    y[6] = cumulative_trapezoid(r**2 * np.sin(psi), s, initial=0)
    y[7] = cumulative_trapezoid(r * (u + np.sin(psi) / r) ** 2 / 8, s, initial=0)
    return s, y


def guess_bound(v, w, n=400):
    """A truncated sphere with a fillet of radius 1/sqrt(2w) at the plate (the strong-adhesion
    shape), scaled to A = 4 pi, its contact angle chosen for the volume v."""
    rho1 = 1 / math.sqrt(2 * w)

    def shape(theta):
        rho = 1.0
        zc = -rho * math.cos(theta)
        rf = math.sqrt(max((rho - rho1) ** 2 - (rho1 - zc) ** 2, 1e-12))
        dr, dz = rf / (rho - rho1), (rho1 - zc) / (rho - rho1)
        pt = math.atan2(dr, -dz)
        n1 = max(n // 5, 20)
        psi = np.concatenate([np.linspace(0, pt, n1, endpoint=False), np.linspace(pt, math.pi, n - n1)])
        rho_of = np.where(psi < pt, rho1, rho)
        s, y = states_from_curve(psi, rho_of, rf, 0.0)
        A = 2 * math.pi * y[5, -1] + math.pi * rf**2
        V = math.pi * y[6, -1]
        return s, y, A, V

    def vred(theta):
        _, _, A, V = shape(theta)
        return 6 * math.sqrt(math.pi) * V / A**1.5 - v
    lo, hi = 0.6, math.pi - 1e-3
    theta = brentq(vred, lo, hi) if vred(lo) * vred(hi) < 0 else 2.5
    s, y, A, V = shape(theta)
    k = math.sqrt(4 * math.pi / A)  # rescale to R = 1
    return scale(s, y, k)


def guess_free(v, n=400, oblate=False):
    """A prolate (or oblate) spheroid of reduced volume v, A = 4 pi (the free shape's guess)."""
    def curve(c):
        th = np.linspace(0, math.pi, 4 * n)
        r, z = np.sin(th), c * (1 - np.cos(th))
        A = 2 * math.pi * np.trapz(r * np.hypot(np.gradient(r), np.gradient(z)), )
        V = math.pi * np.trapz(r**2 * np.gradient(z))
        return r, z, A, V
    c = brentq(lambda c: (lambda q: 6 * math.sqrt(math.pi) * q[3] / q[2] ** 1.5)(curve(c)) - v,
               *((0.2, 1.0) if oblate else (1.0, 4.0)))
    r, z, A, V = curve(c)
    psi = np.unwrap(np.arctan2(np.gradient(z), np.gradient(r)))
    psi[0], psi[-1] = 0.0, math.pi
    ds = np.hypot(np.gradient(r), np.gradient(z))
    rho = ds / np.maximum(np.gradient(psi), 1e-9)
    s, y = states_from_curve(psi, rho, DELTA, 0.0)
    return scale(s, y, math.sqrt(4 * math.pi / A))


def scale(s, y, k):
    """Scale lengths by k (E_B is scale free)."""
    y = y.copy()
    y[1] /= k
    y[2] *= k
    y[4] *= k
    y[5] *= k**2
    y[6] *= k**3
    return s * k, y


class Shape:
    """A solved meridian, R = 1 units, and what the program compares."""

    def __init__(self, sol, v, w, bound, pressure):
        self.sol, self.w, self.bound = sol, w, bound
        self.L = sol.p[0]
        self.sigma = sol.p[1]
        self.p = sol.p[2] if pressure is None else pressure
        ya, yb = sol.y[:, 0], sol.y[:, -1]
        self.rc = ya[2] if bound else 0.0
        A, V = area_volume(ya, yb, bound)
        self.vol = 6 * math.sqrt(math.pi) * V / A**1.5
        cap = yb[1] ** 2 * DELTA**2 / 4 * (1 if bound else 2)  # the poles' missing E_B
        self.EB = yb[7] + cap
        self.EW = -w * self.rc**2 / 8  # -W pi rc^2 / (8 pi k), R = 1
        self.height = yb[4]

    def meridian(self, n=2000):
        """(s, r, z, psi, curvature) from the axis at z = 0 through the contact line to the pole."""
        t = np.linspace(0, 1, n)
        y = self.sol.sol(t)
        s = t * self.L + self.rc
        r, z, psi, u = y[2], y[4], y[0], y[1]
        if self.bound and self.rc > 0:
            m = max(int(n * self.rc / (self.rc + self.L)), 2)
            rd = np.linspace(0, self.rc, m, endpoint=False)
            s = np.concatenate([rd, s])
            r = np.concatenate([rd, r])
            z = np.concatenate([0 * rd, z])
            psi = np.concatenate([0 * rd, psi])
            u = np.concatenate([0 * rd, u])
        return s, r, z, psi, u


def solve(v, w, bound=True, pressure=None, guess=None, nodes=400, oblate=False):
    """Solve the shape equation at volume v (or at the given pressure, the volume free) from a
    previous Shape (continuation) or from the built-in guess."""
    if guess is not None:
        t, y, p0 = guess.sol.x, guess.sol.y, list(guess.sol.p[:2]) + [guess.p]
    else:
        s, y = guess_bound(v, w, nodes) if bound else guess_free(v, nodes, oblate)
        t = s / s[-1]
        sig0 = w if bound else 0.5
        p0 = [s[-1], sig0, 2 * sig0]
    if pressure is not None:
        p0 = p0[:2]
    fun = rhs if pressure is None else (lambda t, y, p: rhs(t, y, p, pressure=pressure))
    try:
        sol = solve_bvp(fun, make_bc(v, w, bound, pressure), t, y, p=np.array(p0), tol=TOL,
                        max_nodes=100000, bc_tol=1e-10)
    except ValueError as e:  # a guess that folds over (a fillet wider than the cap)
        raise RuntimeError("solve_bvp: no usable guess (v %g, w %g): %s" % (v, w, e))
    if not sol.success:
        raise RuntimeError("solve_bvp failed (v %g, w %g): %s" % (v, w, sol.message))
    return Shape(sol, v, w, bound, pressure)


def homotopy(sh, v, w, pressure=None, steps=4):
    """From the solved sh to (v, w) (or to the pressure, volume free) in straight steps, halving
    a step that fails."""
    a = (sh.vol, sh.w, sh.p)
    b = (v, w, pressure if pressure is not None else sh.p)
    x, dx = 0.0, 1.0 / steps
    while x < 1:
        step = min(dx, 1 - x)
        q = [a[i] + (x + step) * (b[i] - a[i]) for i in range(3)]
        try:
            sh = solve(q[0], q[1], pressure=None if pressure is None else q[2], guess=sh)
            x += step
        except RuntimeError:
            dx = step / 2
            if dx < 1e-3:
                raise
    return sh


def continue_to(v, w, pressure=None, start=None):
    """Solve at (v, w): directly, else by homotopy from start or from the robust anchor v = 0.9
    at w; with the pressure given (0: the area held only), from a held-volume state at w."""
    try:
        return solve(v, w, pressure=pressure, guess=start)
    except RuntimeError:
        pass
    if start is None or (pressure is not None and start.p == pressure):
        start = solve(0.9, 6.0)
        if w != 6.0:
            start = homotopy(start, 0.9, w)
    if pressure is None:
        return homotopy(start, v, w)
    # release the volume at the held state's pressure, then carry the pressure to its target
    start = solve(start.vol, w, pressure=start.p, guess=start)
    return homotopy(start, v, w, pressure)


def print_shape(sh, A=None):
    R = math.sqrt(A / (4 * math.pi)) if A else 1.0
    unit = "eps" if A else "R"
    W = sh.w / (8 * math.pi * R**2)
    print("sharp: v %.6f, w %.6g%s: E_B %.8f, E_W = -W A* %.8f, E_B + E_W %.8f (8 pi k)"
          % (sh.vol, sh.w, ", W %.6g (8 pi k / eps^2)" % W if A else "", sh.EB, sh.EW, sh.EB + sh.EW))
    print("sharp: contact radius %.5f %s, A* %.5g %s^2, height %.5f %s, contact curvature %.5f / %s (1/R1), "
          "sigma %.6g k/R^2, p %.6g k/R^3, pole curvature %.5f / %s"
          % (sh.rc * R, unit, math.pi * (sh.rc * R) ** 2, unit, sh.height * R, unit,
             math.sqrt(2 * sh.w) / R, unit, sh.sigma, sh.p, sh.sol.y[1, -1] / R, unit))


def write_contour(sh, path, R=1.0, z0=0.0):
    s, r, z, psi, u = sh.meridian()
    np.savetxt(path, np.column_stack([s * R, r * R, z * R + z0, psi, u / R]), delimiter=",",
               header="s,r,z,psi,curvature (lengths in eps or R; z shifted by z0)", comments="")


def write_field(sh, path, grid, R, z0):
    """A phase field phi = tanh(d / sqrt 2) of the sharp shape (d the signed distance in eps),
    on the program's cell-centred r-z grid Lr,Lz,nr,nz: a start for `vesicle relax -init`."""
    import h5py
    from matplotlib.path import Path
    from scipy.spatial import cKDTree
    Lr, Lz, nr, nz = grid
    s, r, z, psi, u = sh.meridian(20000)
    r, z = r * R, z * R + z0
    rr, zz = np.meshgrid((np.arange(int(nr)) + 0.5) * Lr / nr, (np.arange(int(nz)) + 0.5) * Lz / nz)
    pts = np.column_stack([rr.ravel(), zz.ravel()])
    d = cKDTree(np.column_stack([r, z])).query(pts)[0]
    inside = Path(np.column_stack([np.r_[r, 0.0], np.r_[z, z0]])).contains_points(pts)
    phi = np.tanh(np.where(inside, d, -d) / math.sqrt(2)).reshape(rr.shape)
    with h5py.File(path, "w") as f:
        ds = f.create_dataset("phi", data=phi)
        for k, val in (("cells0", int(nr)), ("cells1", int(nz)), ("domain0", float(Lr)),
                       ("domain1", float(Lz))):
            ds.attrs[k] = val
        ds.attrs["geometry"] = np.bytes_("axisymmetric")


# ---------- the phase-field comparison ----------

def adhesion_W(run):
    """The run's -adhesion (0 if not set)."""
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
    import adhesion
    return float(adhesion.run_key(run, "-adhesion") or 0.0)


def read_run(run):
    """A relax run's A, V, W, E terms and its phi = 0 contour from the axis outwards."""
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
    import adhesion  # the contour reader of tools/adhesion.py
    summ = json.loads((run / "summary.json").read_text())
    W = float(adhesion.run_key(run, "-adhesion") or 0.0)
    r, z = adhesion.contour(run / "final.h5")
    i0 = int(np.argmin(z + 1e3 * r))  # the bottom point on the axis
    return summ, W, r[i0:], z[i0:]


def curvature_of(field, r, z, smooth=1e-4, n=4000):
    """(s, r, z, psi, curvature) along a contour: a smoothing spline's points and tangent, the
    field's level-set curvature there (as tools/adhesion.py)."""
    import adhesion
    from scipy.interpolate import splev, splprep
    tck, _ = splprep([r, z], s=len(r) * smooth)
    uu = np.linspace(0, 1, n)
    x, y = splev(uu, tck)
    d1 = splev(uu, tck, der=1)
    kap = adhesion.level_set_curvature(field, x, y)
    s = np.concatenate([[0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    psi = np.unwrap(np.arctan2(d1[1], d1[0]))
    return s, x, y, psi, kap


def distance(r1, z1, r2, z2):
    """Largest distance of the points (r1, z1) from the dense polyline (r2, z2)."""
    from scipy.spatial import cKDTree
    return float(cKDTree(np.column_stack([r2, z2])).query(np.column_stack([r1, z1]))[0].max())


def compare(run, plot=None, band=0.5, quiet=False):
    summ, W, r, z = read_run(run)
    A, V = summ["A"], summ["V"]
    R = math.sqrt(A / (4 * math.pi))
    v = 6 * math.sqrt(math.pi) * V / A**1.5
    w = 8 * math.pi * W * R**2
    held = summ.get("dV_rel") is not None and "volume" in run_constraints(run)
    sh = continue_to(v, w, None if held else 0.0)
    z0 = z[0]  # the bound membrane's height in the well (phi = 0 at the axis)
    s_sh, r_sh, z_sh, psi_sh, k_sh = sh.meridian(20000)
    dmax = distance(r, z, r_sh * R, z_sh * R + z0)
    s_pf, x, y, psi_pf, k_pf = curvature_of(run / "final.h5", r, z)
    bound = np.abs(y - y[0]) < band
    edge = int(np.argmin(bound)) if not bound.all() else len(bound) - 1
    top = edge + int(np.argmax(y[edge:]))
    peak = edge + int(np.argmax(k_pf[edge:top]))
    EW, EB = summ["E_W"], summ["E_B"]
    out = {
        "run": str(run), "R": R, "lambda": 1 / R, "v": v, "w": w, "W": W, "volume_held": held,
        "EB_pf": EB, "EW_pf": EW, "EBW_pf": EB + EW, "EB_sharp": sh.EB, "EW_sharp": sh.EW,
        "EBW_sharp": sh.EB + sh.EW, "dE": EB + EW - sh.EB - sh.EW,
        "rc_sharp": sh.rc * R, "rc_pf_band": float(x[edge]), "rc_pf_energy": math.sqrt(-EW / (math.pi * W)),
        "A_contact_pf": summ["A_contact"], "Astar_sharp": math.pi * (sh.rc * R) ** 2,
        "height_sharp": sh.height * R, "height_pf": float(y.max() - z0),
        "max_dist_over_R": dmax / R, "z0": float(z0),
        "kappa_peak_pf": float(k_pf[peak]), "kappa_contact_sharp": math.sqrt(2 * w) / R,
        "peak_ratio": float(k_pf[peak]) / (math.sqrt(2 * w) / R),
        "residual": summ.get("residual"), "status": summ.get("status"),
    }
    # The contact line's layer (tools/contact_layer.py): the leading, lambda^(1/2) part of dE.
    import adhesion, contact_layer  # on the path since read_run
    rng = float(adhesion.run_key(run, "-adhesion_range") or 1.0)
    out["range"] = rng
    out["j1_layer"] = contact_layer.layer_j1(rng)
    out["dE_layer"] = contact_layer.energy_correction(sh.rc * R, math.sqrt(2 * w) / R, out["j1_layer"])
    out["dE_rest"] = out["dE"] - out["dE_layer"]
    C = math.sqrt(2 * w) / R
    sq = np.linspace(sh.rc * R - 4 / math.sqrt(C), sh.rc * R + 3 / C, 1200)  # the peak is within R1 of it
    k_layer = contact_layer.composite_curvature(sq, s_sh * R, k_sh / R, sh.rc * R, C, rng)
    out["peak_ratio_layer"] = float(k_layer.max() / C)
    # The turning angle, not the curvature, is what a smeared contact keeps: psi at the arc length
    # one R1 past the sharp contact line, phase field against sharp (both from the axis).
    R1 = R / math.sqrt(2 * w)
    for f in (1.0, 2.0):
        sq = sh.rc * R + f * R1
        out["psi_at_rc+%gR1_sharp" % f] = float(np.interp(sq, s_sh * R, psi_sh))
        out["psi_at_rc+%gR1_pf" % f] = float(np.interp(sq, s_pf, psi_pf))
    for k_, val in out.items() if not quiet else ():
        print("compare: %s %s" % (k_, "%.6g" % val if isinstance(val, float) else val))
    if plot:
        draw(plot, (r, z), (s_pf, k_pf, psi_pf), sh, R, z0)
    return out, sh


def run_constraints(run):
    for line in (run / "run.opts").read_text().splitlines():
        parts = line.split()
        if parts and parts[0] == "-constrain":
            return parts[1]
    return "area,volume"


def draw(path, contour, prof, sh, R, z0):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    s_sh, r_sh, z_sh, psi_sh, k_sh = sh.meridian(4000)
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.5))
    if contour is not None:
        ax[0].plot(contour[0], contour[1], "k-", label="phase field phi = 0")
    ax[0].plot(r_sh * R, z_sh * R + z0, "r--", label="sharp")
    ax[0].set_aspect("equal")
    ax[0].set_xlabel("r")
    ax[0].set_ylabel("z")
    ax[0].legend()
    if prof is not None:
        ax[1].plot(prof[0], prof[1], "k-", label="phase field")
        ax[2].plot(prof[0], prof[2], "k-", label="phase field")
    ax[1].plot(s_sh * R, k_sh / R, "r--", label="sharp")
    ax[1].set_xlabel("arc length from the axis")
    ax[1].set_ylabel("meridian curvature")
    ax[1].set_xlim(0, 2.5 * sh.rc * R + 1)
    ax[1].legend()
    ax[2].plot(s_sh * R, psi_sh, "r--", label="sharp")
    ax[2].set_xlabel("arc length from the axis")
    ax[2].set_ylabel("tangent angle psi")
    ax[2].set_xlim(0, 2.5 * sh.rc * R + 1)
    ax[2].legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)


# ---------- the checks ----------

class Verdicts:
    """One line per check (ok or FAIL, its figures); ok: all passed so far."""

    def __init__(self):
        self.ok = True

    def __call__(self, name, cond, text):
        self.ok &= bool(cond)
        print("check: %-52s %s  %s" % (name, "ok" if cond else "FAIL", text))


def check():
    verdict = Verdicts()

    f1 = solve(0.999, 0, bound=False)
    verdict("free v = 0.999 is nearly the sphere (E_B -> 1)", abs(f1.EB - 1) < 5e-3, "E_B %.6f" % f1.EB)
    f9 = solve(0.9, 0, bound=False)
    # Quasi-spherical l = 2 theory: E_B = 1 + 2 (1 - v); the phase field's free v = 0.9: 1.19 (REPORT).
    verdict("free prolate v = 0.9 (E_B about 1.19)", abs(f9.EB - 1.19) < 0.01,
            "E_B %.6f, pole curvature %.5f / R" % (f9.EB, f9.sol.y[1, -1]))
    # The bound shape at w -> w_a(v) = C_pole^2 / 2 is the free shape touching at its pole.
    # The bound branch of w = 6 ends, as w -> w_a(v) = C_pole^2 / 2 of the free oblate (tiny at
    # v = 0.9), on that oblate touching the plate: E_B -> E_B(oblate) as r_c -> 0.
    fo = solve(0.9, 0, bound=False, oblate=True)
    verdict("free oblate v = 0.9 lies above the prolate", fo.EB > f9.EB,
            "E_B %.6f, pole curvature %.5f / R, w_a = %.2g" % (fo.EB, fo.sol.y[1, -1], fo.sol.y[1, -1] ** 2 / 2))
    b = continue_to(0.9, 0.1, start=continue_to(0.9, 0.4))
    verdict("bound v = 0.9, w = 0.1 -> the free oblate", abs(b.EB - fo.EB) < 1e-3,
            "E_B %.6f (oblate %.6f), r_c %.4f R (at w 0.4: larger)" % (b.EB, fo.EB, b.rc))
    # Area held, volume free (p = 0): the bound state's r_c -> 0 and F -> 1 (the sphere) as
    # w -> w_a = 2 from above (r_c^2 falls a little faster than linearly: fit the last two).
    ws, sh, rc2, F = [2.02, 2.01, 2.005], None, [], []
    for wi in [2.1] + ws:
        sh = continue_to(1.0, wi, 0.0, start=sh)
        rc2.append(sh.rc**2)
        F.append(sh.EB + sh.EW)
    wa = ws[-1] - rc2[-1] * (ws[-2] - ws[-1]) / (rc2[-2] - rc2[-1])
    verdict("free volume: the adhesion transition w_a = 2", abs(wa - 2) < 0.005 and max(F) < 1,
            "r_c^2 %s at w %s: extrapolated w_a %.4f; F - 1 %s" % (
                np.round(rc2, 6), [2.1] + ws, wa, ["%.2e" % (f - 1) for f in F]))
    # d(E_B - w A*/8)/dw = -A*/8 (the contact condition makes F stationary in r_c).
    h = 1e-3
    e = [continue_to(0.9, 6 + d) for d in (-h, 0, h)]
    dF = ((e[2].EB + e[2].EW) - (e[0].EB + e[0].EW)) / (2 * h)
    verdict("dF/dw = -r_c^2 / 8 at v = 0.9, w = 6", abs(dF + e[1].rc**2 / 8) < 1e-5 * max(1, e[1].rc**2),
            "dF/dw %.8f, -r_c^2/8 %.8f" % (dF, -e[1].rc**2 / 8))
    m = e[1]
    verdict("H = 0: gamma at the pole = -sigma delta", abs(m.sol.y[3, -1] + m.sigma * DELTA) < 1e-5,
            "gamma(end) %.3g" % m.sol.y[3, -1])
    return verdict.ok


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--v", type=float, default=0.9, help="reduced volume (held unless --free-volume)")
    ap.add_argument("--w", type=float, default=6.0, help="reduced adhesion W R^2 / k")
    ap.add_argument("--A", type=float, help="area in eps^2: lengths printed in eps")
    ap.add_argument("--free-volume", action="store_true", help="hold the area only (p = 0)")
    ap.add_argument("--free", action="store_true", help="the unbound vesicle (no plate)")
    ap.add_argument("--z0", type=float, default=0.0, help="height of the bound disc in the contour")
    ap.add_argument("--contour", type=pathlib.Path, help="write s, r, z, psi, curvature (CSV)")
    ap.add_argument("--plot", type=pathlib.Path, help="draw the shape (and the run's) to FILE.png")
    ap.add_argument("--compare", type=pathlib.Path, metavar="RUN", help="a phase-field relax run")
    ap.add_argument("--json", type=pathlib.Path, help="--compare: write its numbers to FILE.json")
    ap.add_argument("--field", type=pathlib.Path, help="write the shape as a phase field (needs --A, --grid)")
    ap.add_argument("--grid", help="Lr,Lz,nr,nz of --field's grid (eps, cells)")
    ap.add_argument("--check", action="store_true", help="verify the known limits")
    a = ap.parse_args()
    if a.check:
        sys.exit(0 if check() else 1)
    if a.compare:
        out, sh = compare(a.compare, a.plot)
        if a.json:
            a.json.write_text(json.dumps(out, indent=1))
        if a.contour:
            write_contour(sh, a.contour, out["R"], out["z0"])
        return
    sh = solve(a.v, 0, bound=False) if a.free else continue_to(a.v, a.w, 0.0 if a.free_volume else None)
    print_shape(sh, a.A)
    R = math.sqrt(a.A / (4 * math.pi)) if a.A else 1.0
    if a.contour:
        write_contour(sh, a.contour, R, a.z0)
    if a.field:
        write_field(sh, a.field, [float(x) for x in a.grid.split(",")], R, a.z0)
    if a.plot:
        draw(a.plot, None, None, sh, R, a.z0)


if __name__ == "__main__":
    main()
