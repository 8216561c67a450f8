/* The linearly implicit step: (I + beta dt M c L^2) delta = -dt M R_h(phi^n), L = Lap_2 - W''(phi^n),
 * W'' = 3 phi^2 - 1 + 2 sqrt 2 m phi, solved by FGMRES preconditioned with the stabilized step's
 * P^{-1} = (I - s Lap_2)^{-2}. The frozen bending Jacobian lets the slow modes (translation, neck
 * growth, shape) move at large dt; the correction form keeps the steady state R_h = 0 exact. */
#pragma once
#include "solve/helmholtz.h"
#include <petscksp.h>

typedef struct {
  Helmholtz *H;     /* the step context's solve: its operator gives Lap_2, its solves P^{-1} */
  PetscReal  m;     /* spontaneous curvature, for W'' */
  PetscReal  a;     /* beta dt M c */
  Mat        A;
  KSP        ksp;
  Vec        w, t1, t2;
  PetscInt   pc_its;  /* Helmholtz iterations of the preconditioner during the current solve */
  PetscInt   its;     /* Krylov iterations of the last solve */
} Linearized;

/* a = beta dt M c; tmpl gives the vector layout; rtol is FGMRES's relative tolerance. */
PetscErrorCode LinearizedCreate(Helmholtz *H, PetscReal m, PetscReal a, PetscReal rtol, Vec tmpl, Linearized *ls);
PetscErrorCode LinearizedDestroy(Linearized *ls);
/* Freeze W''(phi^n) for the solves of the step about to be taken. */
PetscErrorCode LinearizedPrepare(Linearized *ls, Vec phi);
/* x = K^{-1} b with the frozen operator; *its = the Helmholtz solves' iterations it took. */
PetscErrorCode LinearizedSolve(Linearized *ls, Vec b, Vec x, PetscInt *its);
