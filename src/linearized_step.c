/* Matrix-free I + a L^2 with L from hypre's assembled Helmholtz operator, and the Helmholtz pair
 * as the preconditioner of a flexible GMRES (its inner PCG solves stop at a tolerance, so the
 * preconditioner is not a fixed linear map). */
#include "linearized_step.h"

/* y = L x = Lap_2 x - W'' x, with Lap_2 x = (x - (I - s Lap_2) x) / s. */
static PetscErrorCode ApplyL(Linearized *ls, Vec x, Vec y)
{
  Helmholtz *H = &ls->st->H;

  PetscFunctionBeginUser;
  PetscCall(HelmholtzApply(H, x, y));
  PetscCall(VecAYPX(y, -1.0, x));
  PetscCall(VecScale(y, 1.0 / H->s));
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
  PetscInt    a, b;

  PetscFunctionBeginUser;
  PetscCall(PCShellGetContext(pc, &ls));
  PetscCall(HelmholtzSolve(&ls->st->H, x, y, &a));
  PetscCall(HelmholtzSolve(&ls->st->H, y, y, &b));
  ls->st->its += a + b;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* W''(phi^n) for the step about to be taken. */
static PetscErrorCode Prepare(void *ctx, Vec phi)
{
  Linearized        *ls = (Linearized *)ctx;
  const PetscScalar *f;
  PetscScalar       *w;
  PetscInt           n;
  PetscReal          sm2 = 2 * PETSC_SQRT2 * ls->st->em->m;

  PetscFunctionBeginUser;
  PetscCall(VecGetLocalSize(phi, &n));
  PetscCall(VecGetArrayRead(phi, &f));
  PetscCall(VecGetArray(ls->w, &w));
  for (PetscInt i = 0; i < n; i++) w[i] = 3 * f[i] * f[i] - 1 + sm2 * f[i];
  PetscCall(VecRestoreArray(ls->w, &w));
  PetscCall(VecRestoreArrayRead(phi, &f));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Solve(void *ctx, Vec b, Vec x, PetscInt *its)
{
  Linearized *ls = (Linearized *)ctx;
  PetscInt    before = ls->st->its;

  PetscFunctionBeginUser;
  PetscCall(VecSet(x, 0.0));
  PetscCall(KSPSolve(ls->ksp, b, x));
  PetscCall(KSPGetIterationNumber(ls->ksp, &ls->its));
  /* the preconditioner added its PCG iterations to st->its; report them through *its instead */
  *its         = ls->st->its - before;
  ls->st->its  = before;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode LinearizedCreate(Stepper *st, PetscReal rtol, Linearized *ls)
{
  const PetscReal c = 3 / (2 * PETSC_SQRT2) / (8 * PETSC_PI);
  PetscInt        n, N;
  PC              pc;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(ls, sizeof *ls));
  ls->st = st;
  ls->a  = st->beta * st->dt * st->M * c;
  PetscCall(VecDuplicate(st->R, &ls->w));
  PetscCall(VecDuplicate(st->R, &ls->t1));
  PetscCall(VecDuplicate(st->R, &ls->t2));
  PetscCall(VecGetLocalSize(st->R, &n));
  PetscCall(VecGetSize(st->R, &N));
  PetscCall(MatCreateShell(st->em->grid->comm, n, n, N, N, ls, &ls->A));
  PetscCall(MatShellSetOperation(ls->A, MATOP_MULT, (void (*)(void))MatMultA));
  PetscCall(KSPCreate(st->em->grid->comm, &ls->ksp));
  PetscCall(KSPSetOperators(ls->ksp, ls->A, ls->A));
  PetscCall(KSPSetType(ls->ksp, KSPFGMRES));
  PetscCall(KSPSetTolerances(ls->ksp, rtol, PETSC_DEFAULT, PETSC_DEFAULT, 200));
  PetscCall(KSPGetPC(ls->ksp, &pc));
  PetscCall(PCSetType(pc, PCSHELL));
  PetscCall(PCShellSetContext(pc, ls));
  PetscCall(PCShellSetApply(pc, PCApplyP));
  PetscCall(KSPSetPCSide(ls->ksp, PC_RIGHT));
  st->solve = Solve, st->prepare = Prepare, st->ctx = ls;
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
