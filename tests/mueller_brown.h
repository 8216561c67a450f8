/* The Mueller-Brown potential (Mueller and Brown 1979), the 2D landscape with three minima and two
 * saddles that string-method tests and benchmarks are measured on: its value, gradient and
 * Hessian, and the published approximate locations of its stationary points. */
#pragma once
#include "base/petsc_compat.h"
#include <petscsys.h>

/* V = sum_k A_k exp(a_k dx^2 + b_k dx dy + c_k dy^2), dx = x - x0_k, dy = y - y0_k */
static const PetscReal MB_A[4] = {-200, -100, -170, 15}, MB_a[4] = {-1, -1, -6.5, 0.7}, MB_b[4] = {0, 0, 11, 0.6}, MB_c[4] = {-10, -10, -6.5, 0.7};
static const PetscReal MB_x0[4] = {1, 0, -0.5, -1}, MB_y0[4] = {0, 0.5, 1.5, 1};

/* V, its gradient g and (if H) its Hessian H = {Vxx, Vxy, Vyy} at (x, y) */
static inline void MuellerBrown(const PetscReal *p, PetscReal *V, PetscReal g[2], PetscReal *H)
{
  *V = g[0] = g[1] = 0;
  if (H) H[0] = H[1] = H[2] = 0;
  for (int k = 0; k < 4; k++) {
    PetscReal dx = p[0] - MB_x0[k], dy = p[1] - MB_y0[k];
    PetscReal e  = MB_A[k] * PetscExpReal(MB_a[k] * dx * dx + MB_b[k] * dx * dy + MB_c[k] * dy * dy);
    PetscReal qx = 2 * MB_a[k] * dx + MB_b[k] * dy, qy = MB_b[k] * dx + 2 * MB_c[k] * dy;
    *V += e, g[0] += e * qx, g[1] += e * qy;
    if (H) H[0] += e * (qx * qx + 2 * MB_a[k]), H[1] += e * (qx * qy + MB_b[k]), H[2] += e * (qy * qy + 2 * MB_c[k]);
  }
}

/* The stationary points, by name, and where the literature puts them (Newton refines them) */
enum { MIN_A, MIN_B, MIN_I, SADDLE_1, SADDLE_2, NPOINTS };
static const PetscReal point_guess[NPOINTS][2] = {{-0.558, 1.442}, {0.623, 0.028}, {-0.050, 0.467}, {-0.822, 0.624}, {0.212, 0.293}};
