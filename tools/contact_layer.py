#!/usr/bin/python3
"""The boundary layer at the contact line of a vesicle bound by the program's finite-range well:
the leading difference between the phase-field energy of an adhered vesicle and the sharp one.

Where the sharp membrane leaves the plate (contact curvature C = sqrt(2 W / k)) the phase field's
well, of width delta of a few eps, still binds it over a strip of width l = sqrt(delta / C). In
that strip, small slopes and k = 1, the membrane's height z(x) above the well's centre minimises
    j[z] = int ( z''^2 / 2 - (C^2 / 2) G(z) ) dx + C^2 x0,    z -> 0 (bound) as x -> -inf,
with z -> C (x - x0)^2 / 2 + b outside, x0 the effective contact line; G(z) is the overlap of
the well, sech^2(d / range), with the area density 3/(4 sqrt 2) (1 - phi^2)^2 of a tanh profile
at height z, G(0) = 1 (model/walls.c). The term C^2 x0 takes away the sharp energy's own, which
the outer shape balances, so j does not change as the layer moves along x: it is solved with x0
held at 0. With x = X / sqrt(C), j = C^(3/2) j1 and j1 a number of the well alone, so
the energy per unit length of contact line is k C^(3/2) j1 and, around the contact circle,
    E_pf - E_sharp = 2 pi r_c C^(3/2) j1 k = r_c C^(3/2) j1 / 4   (8 pi k),
which falls like lambda^(1/2) at fixed w, v (r_c ~ R, C ~ 1/R); what is left is of order lambda.
The sharp membrane, held at z = 0 to its contact line, gives j1_sharp = -I / (2 sqrt 2), I the
integral of G(z) z^(-1/2) over z > 0; the relaxed layer binds more (j1 < j1_sharp).

usage:
  contact_layer.py [--range 1]               # j1 and j1_sharp of the well
  contact_layer.py --profile FILE.csv        # X, Z, Z'' (the curvature over C) of the layer
  contact_layer.py --check                   # its invariant and its grid convergence
"""
import argparse
import functools
import math
import sys

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from scipy.interpolate import CubicSpline

AREA_C = 3 / (4 * math.sqrt(2))  # WALL_AREA_C of model/walls.h
ZMAX = 40.0  # G is below 1e-16 beyond this height for any range up to 2 eps


def well_overlap(rng):
    """G(z), G', G'' as splines over [-20, ZMAX] (zero beyond): the well's overlap with a flat
    tanh profile at height z over its centre, normalised to G(0) = 1."""
    u = np.linspace(-30, 30, 24001)
    du = u[1] - u[0]
    rho = AREA_C * (1 - np.tanh(u / math.sqrt(2)) ** 2) ** 2
    zs = np.linspace(-20, ZMAX, 3001)
    sech2 = lambda x: 1 / np.cosh(np.clip(x, -300, 300)) ** 2
    Gs = np.array([np.sum(sech2((z + u) / rng) * rho) for z in zs]) * du
    Gs /= np.sum(sech2(u / rng) * rho) * du
    G = CubicSpline(zs, Gs)
    dG, d2G = G.derivative(), G.derivative(2)
    cut = lambda f: (lambda z: np.where(z < ZMAX, f(np.clip(z, zs[0], ZMAX)), 0.0))
    return cut(G), cut(dG), cut(d2G)


def sharp_integral(rng):
    """I = int_0^inf G(z) z^(-1/2) dz = 2 int_0^inf G(t^2) dt."""
    G = well_overlap(rng)[0]
    t = np.linspace(0, math.sqrt(ZMAX), 20001)
    return 2 * np.trapz(G(t * t), t)


@functools.lru_cache(maxsize=8)
def solve_layer(rng=1.0, L=40.0, n=4000):
    """The layer at C = 1 on [-L, L] (n cells) by Newton: j1, j1 of the sharp membrane on the
    same grid, and the solution (X, Z). Clamped at -L (Z = Z' = 0); at L, Z' = L - h/2 between
    the last two points holds x0 at 0 (the far field Z = X^2 / 2 + b), and Z itself is free.
    With x0 = 0, j is the integral alone: the sum over the interior points misses h/2 at each
    end, where the integrand is -1/2 (bound) and +1/2 (free), which cancel."""
    G, dG, d2G = well_overlap(rng)
    x = np.linspace(-L, L, n + 1)
    h = x[1] - x[0]
    D2 = sp.diags([1.0, -2.0, 1.0], [0, 1, 2], shape=(n - 1, n + 1)) / h**2
    # z = P y + c: y the points 2 .. n-1, z_n = z_{n-1} + h (L - h/2)
    rows = np.r_[np.arange(2, n), n]
    P = sp.csr_matrix((np.ones(n - 1), (rows, np.r_[np.arange(n - 2), n - 3])), shape=(n + 1, n - 2))
    c = np.zeros(n + 1)
    c[n] = h * (L - h / 2)

    def j(z):
        d = D2 @ z
        return 0.5 * h * d @ d - 0.5 * h * np.sum(G(z[1:-1]))

    def grad(z):
        g = h * (D2.T @ (D2 @ z))
        g[1:-1] -= 0.5 * h * dG(z[1:-1])
        return P.T @ g

    def hess(z):
        w = np.zeros(n + 1)
        w[1:-1] = 0.5 * h * d2G(z[1:-1])
        return (P.T @ (h * (D2.T @ D2) - sp.diags(w)) @ P).tocsc()

    y = np.where(x > 0, 0.5 * x * x, 0.0)[2:n]
    j_sharp = j(P @ y + c)
    for it in range(60):
        z = P @ y + c
        g = grad(z)
        dy = -sla.spsolve(hess(z), g)
        decrement = -(g @ dy)
        if decrement < 1e-15:  # j is within 1e-15 of its minimum: round-off (the Hessian goes as h^-4)
            break
        if decrement < 0:  # not a descent direction: the gradient instead
            dy = -g
        t = 1.0
        while j(P @ (y + t * dy) + c) > j(z) - 1e-4 * t * abs(g @ dy) and t > 1e-8:
            t *= 0.5
        y = y + t * dy
    else:
        raise RuntimeError("contact_layer: Newton did not converge (range %g, n %d)" % (rng, n))
    return j(P @ y + c), j_sharp, x, P @ y + c


def first_integral(x, z, rng):
    """Z''^2 / 2 - Z' Z''' + G(Z) / 2 at the interior points: 1/2 for a solution (x-invariance)."""
    G = well_overlap(rng)[0]
    h = x[1] - x[0]
    d1 = (z[3:-1] - z[1:-3]) / (2 * h)
    d2 = (z[3:-1] - 2 * z[2:-2] + z[1:-3]) / h**2
    d3 = (z[4:] - 2 * z[3:-1] + 2 * z[1:-3] - z[:-4]) / (2 * h**3)
    return x[2:-2], 0.5 * d2 * d2 - d1 * d3 + 0.5 * G(z[2:-2])


def energy_correction(rc, C, j1):
    """The layer's E_pf - E_sharp in 8 pi k: contact radius rc and curvature C in eps."""
    return rc * C**1.5 * j1 / 4


def composite_curvature(s, s_sharp, k_sharp, sc, C, rng):
    """The meridian's curvature near the contact line to leading order: the sharp one (arc length
    s_sharp from the axis, contact line at sc) plus the layer's C (Z''(X) - H(X)), X = (s - sc)
    sqrt(C), lengths in eps. Its peak tends to C like (C delta)^(1/2) (the layer's width over R1)."""
    X, Zxx = layer_curvature(rng)
    X_s = (s - sc) * math.sqrt(C)
    outer = np.where(X_s > 0, np.interp(s, s_sharp, k_sharp), 0.0)  # the jump at sc exactly
    return outer + C * (np.interp(X_s, X, Zxx, left=0.0, right=1.0) - (X_s > 0))


def layer_curvature(rng):
    """X and Z''(X) at the layer's interior points (Z'' is the curvature over C)."""
    _, _, X, Z = solve_layer(rng)
    h = X[1] - X[0]
    return X[1:-1], (Z[2:] - 2 * Z[1:-1] + Z[:-2]) / h**2


def layer_j1(rng):
    """j1 on two grids and its Richardson value (the scheme is second order)."""
    j_c = solve_layer(rng, n=2000)[0]
    j_f = solve_layer(rng, n=4000)[0]
    return j_f + (j_f - j_c) / 3


def check():
    from sharp_adhesion import Verdicts  # the tools' check lines
    verdict = Verdicts()

    j0 = solve_layer(1.0, n=1000)[0]
    jc, jsc, _, _ = solve_layer(1.0, n=2000)
    jf, jsf, x, z = solve_layer(1.0, n=4000)
    jl = solve_layer(1.0, L=60.0, n=6000)[0]
    exact = -sharp_integral(1.0) / (2 * math.sqrt(2))
    # the sharp membrane's kink at X = 0 makes its grid value first order
    verdict("the sharp membrane's j1 on the grid -> -I / (2 sqrt 2)", abs(jsf - exact) < 5e-3
            and abs(jsf - exact) < 0.6 * abs(jsc - exact), "%.6f, %.6f (h 0.04, 0.02); -I / (2 sqrt 2) %.6f" % (jsc, jsf, exact))
    order = math.log2((j0 - jc) / (jc - jf)) if (j0 - jc) * (jc - jf) > 0 else float("nan")
    verdict("j1 converges at order 2 in h", 1.8 < order < 2.2 and abs(jl - jf) < 1e-7,
            "%.7f, %.7f, %.7f at h 0.08, 0.04, 0.02 (order %.2f); L 60: %.7f" % (j0, jc, jf, order, jl))
    verdict("the relaxed layer binds more than the sharp one", jf < jsf - 0.1, "j1 %.6f < %.6f" % (jf, jsf))
    xs, H = first_integral(x, z, 1.0)
    inner = np.abs(xs) < 30
    dev = float(np.max(np.abs(H[inner] - 0.5)))
    verdict("first integral = 1/2 across the layer", dev < 1e-3, "max |H - 1/2| %.2e over |X| < 30" % dev)
    return verdict.ok


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--range", type=float, default=1.0, help="the well's -adhesion_range (eps)")
    ap.add_argument("--profile", help="write X, Z, Z'' of the layer (CSV)")
    ap.add_argument("--check", action="store_true", help="verify the invariant and the convergence")
    a = ap.parse_args()
    if a.check:
        sys.exit(0 if check() else 1)
    if a.range <= 0:
        sys.exit("contact_layer.py: --range: expected a positive range, got %g" % a.range)
    j1, js, x, z = solve_layer(a.range)
    I = sharp_integral(a.range)
    print("layer: range %g eps, j1 %.6f (Richardson %.6f); the sharp membrane's -I / (2 sqrt 2) %.6f (I %.6f)" % (
        a.range, j1, layer_j1(a.range), -I / (2 * math.sqrt(2)), I))
    if a.profile:
        h = x[1] - x[0]
        d2 = np.gradient(np.gradient(z, h), h)
        np.savetxt(a.profile, np.column_stack([x, z, d2]), delimiter=",", header="X,Z,Zxx", comments="")


if __name__ == "__main__":
    main()
