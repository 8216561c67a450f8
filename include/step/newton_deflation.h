/* The coarse space of -newton_deflate: the interface's shape modes, which the Helmholtz pair
 * misses. A displacement of the interface by a smooth function Y along it changes phi by
 * phi_0'(n) Y, phi_0' proportional to 1 - phi^2 for the tanh profile; such a mode costs the
 * bending energy only through Y's own curvature (c L^2 ~ c q^4 on it, q its wavenumber along the
 * interface), where the pair charges the bulk's 4c: the preconditioned operator has a small
 * eigenvalue per shape mode, and their number grows with the interface's length (R). The modes are
 * (1 - phi^2) times the hats of a coarse grid of spacing H: every smooth Y down to wavelength 2H.
 * The preconditioner is the two-level one, coarse first: c = E^{-1} Y^T r, y = Z c + P^{-1} (r - A Z c),
 * E = Y^T A Z, which is exact on span Z and a fixed linear map (left GMRES keeps it).
 * It speeds up the early linear solves but not the Newton count, and at R = 80 its products
 * cost as much as the solve (tools/report/2026-12-17-newton-steady-states.md): off by default. */
#pragma once
#include "base/grid.h"
#include <petscvec.h>

typedef struct {
  PetscReal     H;        /* the coarse grid's spacing (eps); 0: off */
  PetscInt      k, kmax;  /* modes of the current Jacobian; vectors allocated */
  Vec          *Z, *Y, *AZ; /* bordered: the modes, their test vectors sqrt(w) Z, A Z */
  Vec           t;        /* bordered scratch: r - A Z c */
  PetscScalar  *E, *c;    /* E = Y^T A Z, LU-factored in place (column-major); the coarse solution */
  PetscInt     *piv;
} Deflation;

/* The field modes (1 - phi^2) hat_a of every coarse node whose mode's norm (weighted by sqw, the
 * quadrature weight's square root) is at least 1e-3 of the largest (the rest lie off the
 * interface): *k of them, into modes[0..k) (created here like phi, NULL when k = 0; the caller
 * destroys them with VecDestroyVecs). */
PetscErrorCode DeflationFieldModes(const Grid *g, PetscReal H, Vec phi, Vec sqw, PetscInt *k, Vec **modes);
/* Room for k bordered modes like tmpl (kept when there is already enough). */
PetscErrorCode DeflationReserve(Deflation *d, PetscInt k, Vec tmpl);
/* E = Y^T A Z from the filled Y and AZ of d->k modes, and its LU factors. */
PetscErrorCode DeflationFactor(Deflation *d);
/* c = E^{-1} Y^T r; d->t = r - A Z c. */
PetscErrorCode DeflationPre(Deflation *d, Vec r);
/* y += Z c */
PetscErrorCode DeflationPost(Deflation *d, Vec y);
PetscErrorCode DeflationDestroy(Deflation *d);
