/* One relaxation step: derivatives of phi^n, multiplier update, R, two Helmholtz solves. */
#include "stepper.h"

/* x = P^{-1} b: two solves of (I - s Lap_2). */
static PetscErrorCode SolveP(void *ctx, Vec b, Vec x, PetscInt *its)
{
  Stepper *st = (Stepper *)ctx;
  PetscInt i1, i2;

  PetscFunctionBeginUser;
  PetscCall(HelmholtzSolve(&st->H, b, x, &i1));
  PetscCall(HelmholtzSolve(&st->H, x, x, &i2));
  *its = i1 + i2;
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode ApplyPinv(Stepper *st, Vec v, PetscInt *its)
{
  PetscFunctionBeginUser;
  PetscCall(SolveP(st, v, v, its));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepperCreate(EnergyModel *em, Constraints *con, PetscReal dt, PetscReal M, PetscReal beta, HelmholtzSolver solver, PetscReal tol, Stepper *st)
{
  const PetscReal c = 3 / (2 * PETSC_SQRT2) / (8 * PETSC_PI);

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(st, sizeof *st));
  st->dt = dt, st->M = M, st->beta = beta, st->em = em, st->con = con;
  PetscCall(DerivativesCreate(em, &st->dv));
  PetscCall(VecDuplicate(st->dv.muE, &st->R));
  PetscCall(VecDuplicate(st->dv.muE, &st->delta));
  PetscCall(VecDuplicate(st->dv.muE, &st->deltaA));
  PetscCall(VecDuplicate(st->dv.muE, &st->deltaV));
  PetscCall(VecDuplicate(st->dv.muE, &st->work));
  st->solve = SolveP, st->ctx = st;
  PetscCall(HelmholtzCreate(em->grid, PetscSqrtReal(beta * dt * M * c), solver, tol, 200, &st->H));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepperDestroy(Stepper *st)
{
  PetscFunctionBeginUser;
  PetscCall(DerivativesDestroy(&st->dv));
  PetscCall(VecDestroy(&st->R));
  PetscCall(VecDestroy(&st->delta));
  PetscCall(VecDestroy(&st->deltaA));
  PetscCall(VecDestroy(&st->deltaV));
  PetscCall(VecDestroy(&st->work));
  PetscCall(HelmholtzDestroy(&st->H));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepperEvaluate(Stepper *st, Vec phi)
{
  double t0 = MPI_Wtime();

  PetscFunctionBeginUser;
  PetscCall(DerivativesEvaluate(st->em, phi, &st->dv, &st->e));
  st->t_model += MPI_Wtime() - t0;
  st->Eaug = ConstraintsAugmentedEnergy(st->con, &st->e);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* delta = K^{-1}(-dt M b), its accumulated. */
static PetscErrorCode Correction(Stepper *st, Vec b, Vec delta)
{
  PetscInt its;

  PetscFunctionBeginUser;
  double t0 = MPI_Wtime();
  PetscCall(VecAXPBY(st->work, -st->dt * st->M, 0.0, b));
  PetscCall(st->solve(st->ctx, st->work, delta, &its));
  st->t_solve += MPI_Wtime() - t0;
  st->its += its;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The projected step: the multipliers that put A and V on target after it. */
static PetscErrorCode ProjectedStep(Stepper *st, Vec phi)
{
  Constraints *c = st->con;

  PetscFunctionBeginUser;
  PetscCall(ConstraintsResidual(c, &st->e, &st->dv, st->R));
  PetscCall(Correction(st, st->R, st->delta));
  if (c->area) PetscCall(Correction(st, st->dv.gA, st->deltaA));
  if (c->volume && !st->prepare) PetscCall(VecSet(st->deltaV, -0.5 * st->dt * st->M)); /* P^{-1} 1 = 1: zero-flux walls */
  else if (c->volume) {
    PetscCall(VecSet(st->R, 0.5));
    PetscCall(Correction(st, st->R, st->deltaV));
  }
  PetscCall(ConstraintsProject(c, st->em, &st->dv, phi, st->delta, st->deltaA, st->deltaV, st->work));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepperStep(Stepper *st, Vec phi)
{
  PetscReal rr;
  PetscBool project = (PetscBool)(st->con->method == CONSTRAINT_PROJECTION && (st->con->area || st->con->volume));

  PetscFunctionBeginUser;
  PetscCall(StepperEvaluate(st, phi));
  ConstraintsUpdate(st->con, &st->e);
  st->its = 0;
  if (st->prepare) PetscCall(st->prepare(st->ctx, phi));
  if (project) PetscCall(ProjectedStep(st, phi));
  /* the residual of phi^n with the current multipliers (after the projection found them) */
  st->Eaug = ConstraintsAugmentedEnergy(st->con, &st->e);
  PetscCall(ConstraintsResidual(st->con, &st->e, &st->dv, st->R));
  PetscCall(ModelInner(st->em, st->R, st->R, &rr));
  st->resnorm = PetscSqrtReal(rr);
  if (!project) {
    PetscCall(Correction(st, st->R, st->delta));
    PetscCall(VecAXPY(phi, 1.0, st->delta));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepperConstraintScale(Stepper *st, Vec phi, PetscReal *sA, PetscReal *sV)
{
  PetscInt  its;
  PetscReal vol;

  PetscFunctionBeginUser;
  PetscCall(StepperEvaluate(st, phi));
  PetscCall(VecCopy(st->dv.gA, st->delta));
  PetscCall(ApplyPinv(st, st->delta, &its));
  PetscCall(ModelInner(st->em, st->dv.gA, st->delta, sA));
  *sA *= st->dt * st->M;
  /* P^{-1} leaves constants alone (zero-flux walls), so <1/2, P^{-1} 1/2> = whole volume / 4 */
  PetscCall(VecSet(st->delta, 1.0));
  PetscCall(ModelInner(st->em, st->delta, st->delta, &vol));
  *sV = st->dt * st->M * vol / 4;
  PetscFunctionReturn(PETSC_SUCCESS);
}
