/* Anderson mixing with a ring buffer of update differences; the least-squares problem is tiny
 * (depth <= 20, -anderson's limit), so it is solved through its Gram matrix with a relative diagonal shift. */
#include "solve/anderson.h"

/* Drop the history once the update grows this much over the best one: mixing then extrapolates
 * from a stale subspace, and a plain step is the safe restart. */
#define ANDERSON_GROWTH 10.0
#define ANDERSON_SHIFT  1e-12

PetscErrorCode AndersonCreate(Vec tmpl, PetscInt depth, Anderson *a)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(a, sizeof *a));
  a->depth = depth;
  if (!depth) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(VecDuplicate(tmpl, &a->x));
  PetscCall(VecDuplicate(tmpl, &a->f));
  PetscCall(VecDuplicate(tmpl, &a->fprev));
  PetscCall(VecDuplicate(tmpl, &a->gprev));
  PetscCall(VecDuplicateVecs(tmpl, depth, &a->dF));
  PetscCall(VecDuplicateVecs(tmpl, depth, &a->dG));
  PetscCall(PetscMalloc3(depth * depth, &a->gram, depth, &a->rhs, depth, &a->gamma));
  a->head = -1; /* no previous iterate yet */
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode AndersonDestroy(Anderson *a)
{
  PetscFunctionBeginUser;
  if (!a->depth) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(VecDestroy(&a->x));
  PetscCall(VecDestroy(&a->f));
  PetscCall(VecDestroy(&a->fprev));
  PetscCall(VecDestroy(&a->gprev));
  PetscCall(VecDestroyVecs(a->depth, &a->dF));
  PetscCall(VecDestroyVecs(a->depth, &a->dG));
  PetscCall(PetscFree3(a->gram, a->rhs, a->gamma));
  a->depth = 0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode AndersonReset(Anderson *a)
{
  PetscFunctionBeginUser;
  if (a->depth && a->count) a->restarts++;
  a->count = 0, a->head = -1;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode AndersonBegin(Anderson *a, Vec phi)
{
  PetscFunctionBeginUser;
  if (a->depth) PetscCall(VecCopy(phi, a->x));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Gaussian elimination without pivoting: the shifted Gram matrix is positive definite, so a pivot
 * that is not positive means it is not, and the mixing is skipped rather than trusted. */
PetscBool AndersonSolveSmall(PetscInt n, PetscReal *A, PetscReal *b)
{
  for (PetscInt k = 0; k < n; k++) {
    if (!(A[k * n + k] > 0)) return PETSC_FALSE;
    for (PetscInt i = k + 1; i < n; i++) {
      PetscReal l = A[i * n + k] / A[k * n + k];
      for (PetscInt j = k; j < n; j++) A[i * n + j] -= l * A[k * n + j];
      b[i] -= l * b[k];
    }
  }
  for (PetscInt k = n - 1; k >= 0; k--) {
    for (PetscInt j = k + 1; j < n; j++) b[k] -= A[k * n + j] * b[j];
    b[k] /= A[k * n + k];
  }
  return PETSC_TRUE;
}

/* gamma = argmin |f - dF gamma| over the stored differences; PETSC_FALSE if degenerate. */
static PetscErrorCode LeastSquares(Anderson *a, PetscBool *ok)
{
  PetscInt n = a->count;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < n; i++) PetscCall(VecMDot(a->dF[i], n, a->dF, a->gram + i * n));
  PetscCall(VecMDot(a->f, n, a->dF, a->rhs));
  PetscReal trace = 0;
  for (PetscInt i = 0; i < n; i++) trace += a->gram[i * n + i];
  for (PetscInt i = 0; i < n; i++) a->gram[i * n + i] += ANDERSON_SHIFT * trace, a->gamma[i] = a->rhs[i];
  *ok = AndersonSolveSmall(n, a->gram, a->gamma);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Store f - fprev and g - gprev in the ring buffer, then remember f and g. */
static PetscErrorCode Push(Anderson *a, Vec g)
{
  PetscFunctionBeginUser;
  if (a->head >= 0) {
    PetscCall(VecWAXPY(a->dF[a->head], -1.0, a->fprev, a->f));
    PetscCall(VecWAXPY(a->dG[a->head], -1.0, a->gprev, g));
    a->head  = (a->head + 1) % a->depth;
    a->count = PetscMin(a->count + 1, a->depth);
  } else a->head = 0;
  PetscCall(VecCopy(a->f, a->fprev));
  PetscCall(VecCopy(g, a->gprev));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode AndersonMix(Anderson *a, Vec phi)
{
  PetscReal fnorm;
  PetscBool ok = PETSC_FALSE;

  PetscFunctionBeginUser;
  if (!a->depth) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(VecWAXPY(a->f, -1.0, a->x, phi));
  PetscCall(VecNorm(a->f, NORM_2, &fnorm));
  if (a->count && fnorm > ANDERSON_GROWTH * a->fbest) PetscCall(AndersonReset(a));
  if (!a->count || fnorm < a->fbest) a->fbest = fnorm;
  PetscCall(Push(a, phi));
  if (!a->count) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(LeastSquares(a, &ok));
  if (!ok) PetscFunctionReturn(PETSC_SUCCESS); /* a plain step this time */
  for (PetscInt i = 0; i < a->count; i++) a->gamma[i] = -a->gamma[i];
  PetscCall(VecMAXPY(phi, a->count, a->gamma, a->dG));
  PetscFunctionReturn(PETSC_SUCCESS);
}
