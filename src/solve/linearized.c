/* Matrix-free I + a L^2 with L from hypre's assembled Helmholtz operator, and the Helmholtz pair
 * as the preconditioner of a flexible GMRES (its inner PCG solves stop at a tolerance, so the
 * preconditioner is not a fixed linear map). */
#include "solve/linearized.h"
#include "model/energy.h"

/* y = L x = Lap_2 x - W'' x */
static PetscErrorCode ApplyL(Linearized *ls, Vec x, Vec y)
{
  PetscFunctionBeginUser;
  PetscCall(HelmholtzLaplacian(ls->H, x, y));
  PetscCall(VecPointwiseMult(ls->t2, ls->w, x));
  PetscCall(VecAXPY(y, -1.0, ls->t2));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode MatMultA(Mat A, Vec x, Vec y)
{
  Linearized *ls;

  PetscFunctionBeginUser;
  PetscCall(MatShellGetContext(A, &ls));
  PetscCall(ApplyL(ls, x, ls->t1));
  PetscCall(ApplyL(ls, ls->t1, y));
  PetscCall(VecAYPX(y, ls->a, x));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode PCApplyP(PC pc, Vec x, Vec y)
{
  Linearized *ls;
  PetscInt    its;

  PetscFunctionBeginUser;
  PetscCall(PCShellGetContext(pc, &ls));
  PetscCall(HelmholtzSolveP(ls->H, x, y, &its));
  ls->pc_its += its;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode LinearizedPrepare(Linearized *ls, Vec phi)
{
  const PetscScalar *f;
  PetscScalar       *w;
  PetscInt           n;

  PetscFunctionBeginUser;
  PetscCall(VecGetLocalSize(phi, &n));
  PetscCall(VecGetArrayRead(phi, &f));
  PetscCall(VecGetArray(ls->w, &w));
  for (PetscInt i = 0; i < n; i++) w[i] = ModelWpp(f[i], ls->m);
  PetscCall(VecRestoreArray(ls->w, &w));
  PetscCall(VecRestoreArrayRead(phi, &f));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode LinearizedSolve(Linearized *ls, Vec b, Vec x, PetscInt *its)
{
  PetscFunctionBeginUser;
  ls->pc_its = 0;
  PetscCall(VecSet(x, 0.0));
  PetscCall(KSPSolve(ls->ksp, b, x));
  PetscCall(KSPGetIterationNumber(ls->ksp, &ls->its));
  *its = ls->pc_its;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode LinearizedCreate(Helmholtz *H, PetscReal m, PetscReal a, PetscReal rtol, Vec tmpl, Linearized *ls)
{
  PetscInt n, N;
  MPI_Comm comm;
  PC       pc;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(ls, sizeof *ls));
  ls->H = H, ls->m = m, ls->a = a;
  PetscCall(PetscObjectGetComm((PetscObject)tmpl, &comm));
  PetscCall(VecDuplicate(tmpl, &ls->w));
  PetscCall(VecDuplicate(tmpl, &ls->t1));
  PetscCall(VecDuplicate(tmpl, &ls->t2));
  PetscCall(VecGetLocalSize(tmpl, &n));
  PetscCall(VecGetSize(tmpl, &N));
  PetscCall(MatCreateShell(comm, n, n, N, N, ls, &ls->A));
  PetscCall(MatShellSetOperation(ls->A, MATOP_MULT, (void (*)(void))MatMultA));
  PetscCall(KSPCreate(comm, &ls->ksp));
  PetscCall(KSPSetOperators(ls->ksp, ls->A, ls->A));
  PetscCall(KSPSetType(ls->ksp, KSPFGMRES));
  PetscCall(KSPSetTolerances(ls->ksp, rtol, PETSC_DEFAULT, PETSC_DEFAULT, 200));
  PetscCall(KSPGetPC(ls->ksp, &pc));
  PetscCall(PCSetType(pc, PCSHELL));
  PetscCall(PCShellSetContext(pc, ls));
  PetscCall(PCShellSetApply(pc, PCApplyP));
  PetscCall(KSPSetPCSide(ls->ksp, PC_RIGHT));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode LinearizedDestroy(Linearized *ls)
{
  PetscFunctionBeginUser;
  PetscCall(VecDestroy(&ls->w));
  PetscCall(VecDestroy(&ls->t1));
  PetscCall(VecDestroy(&ls->t2));
  PetscCall(MatDestroy(&ls->A));
  PetscCall(KSPDestroy(&ls->ksp));
  PetscFunctionReturn(PETSC_SUCCESS);
}
