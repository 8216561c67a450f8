/* Anderson acceleration of the relaxation: the step is a fixed-point map phi -> G(phi) whose fixed
 * point is R_h = 0, and mixing the last few steps (Walker & Ni's form) moves the slow modes a
 * plain step crawls along. The fixed point, hence the steady state, is the step's own. */
#pragma once
#include "base/petsc_compat.h"
#include <petscvec.h>

typedef struct {
  PetscInt   depth;    /* differences kept (0: off) */
  PetscInt   count;    /* differences stored so far, at most depth */
  PetscInt   head;     /* ring-buffer slot of the next difference */
  PetscInt   restarts; /* history dropped because the mixing did not reduce the update */
  Vec        x, f, fprev, gprev;
  Vec       *dF, *dG;
  PetscReal *gram, *rhs, *gamma;
  PetscReal  fbest;    /* smallest |f| since the last restart */
} Anderson;

PetscErrorCode AndersonCreate(Vec tmpl, PetscInt depth, Anderson *a);
PetscErrorCode AndersonDestroy(Anderson *a);
/* Forget the history: the next step is a plain one. */
PetscErrorCode AndersonReset(Anderson *a);
/* Before a step: remember x = phi. */
PetscErrorCode AndersonBegin(Anderson *a, Vec phi);
/* After a step (phi = G(x)): replace phi by the mixed iterate. */
PetscErrorCode AndersonMix(Anderson *a, Vec phi);
/* The SPD n x n solve A x = b in place (x into b, A overwritten); PETSC_FALSE on a pivot <= 0. */
PetscBool AndersonSolveSmall(PetscInt n, PetscReal *A, PetscReal *b);
