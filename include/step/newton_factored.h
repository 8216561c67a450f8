/* -newton_pc factored: the phi block of Newton's preconditioner as c K^2, K = sigma + W''(phi) -
 * Lap_2 with W'' frozen at the iterate: the principal part of the bending Jacobian c L^2 factored,
 * so that the interface's shape modes, which the Helmholtz pair charges 4c where the operator has
 * c q^4, are charged c (sigma + q^2)^2. Each K solve is CG preconditioned by a multigrid cycle
 * on K itself (-newton_factored_cycle k), which sees the interface's bound states (W'' < 0 there),
 * or by (2 - Lap_2), exact only in the bulk (bulk). */
#pragma once
#include "solve/helmholtz.h"
#include <petscksp.h>

typedef struct {
  Helmholtz *H;     /* (I - Lap_2/2): its operator gives Lap_2, its solve K's preconditioner */
  PetscReal  m;     /* spontaneous curvature, for W'' */
  PetscReal  sigma; /* -newton_factored_shift: K's shift, which keeps it positive definite;
                     * doubled whenever CG finds K indefinite (SolveK) */
  PetscReal  shift; /* the pseudo-time term's share, per Jacobian (FactoredPrepare) */
  PetscInt   raised; /* how often sigma was doubled */
  PetscReal  c;     /* the scale of c K^2 (MODEL_BENDING_C) */
  Mat        K;     /* K in the variable y = sqrt(r) x, r the Helmholtz operator's row scale */
  KSP        ksp;
  Vec        w, d, t1, t2, y, mid; /* W''(phi), sqrt(r), scratch */
  PetscInt   its;             /* CG iterations of the last FactoredSolve */
  PetscBool  mg;              /* CG under a PFMG cycle on K itself, not on (2 - Lap_2) */
  Helmholtz  HK;              /* mg: r (s K) assembled, s = H->s, set up again per Prepare */
  Vec        cdiag;           /* mg: s (sigma + shift + W''), HK's diagonal over r */
} Factored;

/* tmpl gives the layout; the inner KSP takes -newton_factored_ksp_* options. */
PetscErrorCode FactoredCreate(Helmholtz *H, PetscReal m, PetscReal sigma, PetscReal c, PetscBool cycle_on_k, Vec tmpl, Factored *fp);
PetscErrorCode FactoredDestroy(Factored *fp);
/* Freeze W''(phi); shift >= 0 is added to sigma (the pseudo-time term's share). */
PetscErrorCode FactoredPrepare(Factored *fp, Vec phi, PetscReal shift);
/* x = (c K^2)^{-1} b (two K solves); *its: their CG iterations. b and x may not be the same. */
PetscErrorCode FactoredSolve(Factored *fp, Vec b, Vec x, PetscInt *its);
