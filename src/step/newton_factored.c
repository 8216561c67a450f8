/* -newton_pc factored (newton_factored.h). K = sigma + W'' - Lap_2 is self-adjoint in the r-
 * weighted product of the finite-volume Laplacian, so CG runs on y = sqrt(r) x, where it is
 * symmetric in the Euclidean one; its preconditioner likewise: one PFMG cycle on K itself, or
 * (2 - Lap_2)^{-1} = (I - Lap_2/2)^{-1} / 2 (the direct solve on one rank, a PFMG cycle on more);
 * a fixed linear map, unlike a PCG solve to a tolerance. */
#include "step/newton_factored.h"
#include "model/energy.h"

/* the most doublings of sigma in one solve */
#define FACTORED_RAISES 10

/* t = K x in x's variable: (sigma + shift + W'') x - Lap_2 x */
static PetscErrorCode ApplyK(Factored *fp, Vec x, Vec t)
{
  PetscFunctionBeginUser;
  PetscCall(HelmholtzLaplacian(fp->H, x, fp->t2));
  PetscCall(VecPointwiseMult(t, fp->w, x));
  PetscCall(VecAXPY(t, -1.0, fp->t2));
  PetscCall(VecAXPY(t, fp->sigma + fp->shift, x));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode MatMultK(Mat K, Vec y, Vec z)
{
  Factored *fp;

  PetscFunctionBeginUser;
  PetscCall(MatShellGetContext(K, &fp));
  PetscCall(VecPointwiseDivide(fp->t1, y, fp->d));
  PetscCall(ApplyK(fp, fp->t1, z));
  PetscCall(VecPointwiseMult(z, z, fp->d));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode PCApplyPair(PC pc, Vec y, Vec z)
{
  Factored *fp;

  PetscFunctionBeginUser;
  PetscCall(PCShellGetContext(pc, &fp));
  PetscCall(VecPointwiseDivide(fp->t1, y, fp->d));
  PetscCall(HelmholtzPrecondition(fp->mg ? &fp->HK : fp->H, fp->t1, z));
  PetscCall(VecPointwiseMult(z, z, fp->d));
  PetscCall(VecScale(z, fp->H->s));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FactoredCreate(Helmholtz *H, PetscReal m, PetscReal sigma, PetscReal c, PetscBool cycle_on_k, Vec tmpl, Factored *fp)
{
  PetscInt     n, N;
  MPI_Comm     comm;
  PC           pc;
  Grid        *g = H->grid;
  PetscScalar *d;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(fp, sizeof *fp));
  fp->H = H, fp->m = m, fp->sigma = sigma, fp->c = c, fp->mg = cycle_on_k;
  PetscCall(PetscObjectGetComm((PetscObject)tmpl, &comm));
  Vec *v[] = {&fp->w, &fp->d, &fp->t1, &fp->t2, &fp->y, &fp->mid};
  for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) PetscCall(VecDuplicate(tmpl, v[i]));
  PetscCall(VecGetArray(fp->d, &d));
  for (PetscInt l = 0, n0 = g->xm[0]; l < g->nlocal / n0; l++)
    for (PetscInt i = 0; i < n0; i++) d[l * n0 + i] = PetscSqrtReal(H->rowscale[i]);
  PetscCall(VecRestoreArray(fp->d, &d));
  PetscCall(VecGetLocalSize(tmpl, &n));
  PetscCall(VecGetSize(tmpl, &N));
  PetscCall(MatCreateShell(comm, n, n, N, N, fp, &fp->K));
  PetscCall(MatShellSetOperation(fp->K, MATOP_MULT, (void (*)(void))MatMultK));
  PetscCall(KSPCreate(comm, &fp->ksp));
  PetscCall(KSPSetOptionsPrefix(fp->ksp, "newton_factored_"));
  PetscCall(KSPSetOperators(fp->ksp, fp->K, fp->K));
  PetscCall(KSPSetType(fp->ksp, KSPCG));
  PetscCall(KSPSetTolerances(fp->ksp, 1e-2, PETSC_DEFAULT, PETSC_DEFAULT, 2000));
  PetscCall(KSPGetPC(fp->ksp, &pc));
  PetscCall(PCSetType(pc, PCSHELL));
  PetscCall(PCShellSetContext(pc, fp));
  PetscCall(PCShellSetApply(pc, PCApplyPair));
  PetscCall(KSPSetFromOptions(fp->ksp));
  if (fp->mg) { /* its PCG is set up but never run: the cycle alone is the preconditioner */
    PetscCall(HelmholtzCreate(g, H->s, SOLVER_PFMG, 1e-6, 1, &fp->HK));
    PetscCall(VecDuplicate(tmpl, &fp->cdiag));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FactoredDestroy(Factored *fp)
{
  PetscFunctionBeginUser;
  Vec *v[] = {&fp->w, &fp->d, &fp->t1, &fp->t2, &fp->y, &fp->mid};
  for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) PetscCall(VecDestroy(v[i]));
  PetscCall(MatDestroy(&fp->K));
  PetscCall(KSPDestroy(&fp->ksp));
  if (fp->mg) {
    PetscCall(HelmholtzDestroy(&fp->HK));
    PetscCall(VecDestroy(&fp->cdiag));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode AssembleK(Factored *fp)
{
  PetscFunctionBeginUser;
  if (!fp->mg) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(VecCopy(fp->w, fp->cdiag));
  PetscCall(VecShift(fp->cdiag, fp->sigma + fp->shift));
  PetscCall(VecScale(fp->cdiag, fp->H->s));
  PetscCall(HelmholtzSetDiagonal(&fp->HK, fp->cdiag));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FactoredPrepare(Factored *fp, Vec phi, PetscReal shift)
{
  const PetscScalar *f;
  PetscScalar       *w;
  PetscInt           n;

  PetscFunctionBeginUser;
  fp->shift = shift;
  PetscCall(VecGetLocalSize(phi, &n));
  PetscCall(VecGetArrayRead(phi, &f));
  PetscCall(VecGetArray(fp->w, &w));
  for (PetscInt i = 0; i < n; i++) w[i] = ModelWpp(f[i], fp->m);
  PetscCall(VecRestoreArray(fp->w, &w));
  PetscCall(VecRestoreArrayRead(phi, &f));
  PetscCall(AssembleK(fp));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* One K solve in the symmetric variable: x = K^{-1} b. K's lowest eigenvalue is that of the
 * interface's translation, near zero for the compact scheme's operator but below zero for Lap_2's,
 * which errs on the profile by O(h^2) (the R = 20 capsule at h = eps/2: K indefinite at sigma =
 * 0.01, not at 0.03). CG that meets a direction of negative curvature doubles sigma, for this
 * and every later solve, and starts again. */
static PetscErrorCode SolveK(Factored *fp, Vec b, Vec x)
{
  PetscInt           its;
  KSPConvergedReason reason;
  MPI_Comm           comm = PetscObjectComm((PetscObject)fp->ksp);

  PetscFunctionBeginUser;
  PetscCall(VecPointwiseMult(fp->y, b, fp->d));
  for (PetscInt k = 0;; k++) {
    PetscCall(VecSet(x, 0.0));
    PetscCall(KSPSolve(fp->ksp, fp->y, x));
    PetscCall(KSPGetIterationNumber(fp->ksp, &its));
    PetscCall(KSPGetConvergedReason(fp->ksp, &reason));
    fp->its += its;
    if (reason != KSP_DIVERGED_INDEFINITE_MAT && reason != KSP_DIVERGED_INDEFINITE_PC) break;
    PetscCheck(k < FACTORED_RAISES, comm, PETSC_ERR_NOT_CONVERGED, "-newton_pc factored: K = sigma + W'' - Lap_2 is still not positive definite at sigma = %g; raise -newton_factored_shift", (double)fp->sigma);
    fp->sigma *= 2;
    fp->raised++;
    PetscCall(AssembleK(fp));
    PetscCall(PetscInfo(fp->ksp, "newton_factored: K indefinite, sigma raised to %g\n", (double)fp->sigma));
  }
  PetscCall(VecPointwiseDivide(x, x, fp->d));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode FactoredSolve(Factored *fp, Vec b, Vec x, PetscInt *its)
{
  PetscFunctionBeginUser;
  fp->its = 0;
  PetscCall(SolveK(fp, b, fp->mid));
  PetscCall(VecScale(fp->mid, 1 / fp->c));
  PetscCall(SolveK(fp, fp->mid, x));
  *its = fp->its;
  PetscFunctionReturn(PETSC_SUCCESS);
}
