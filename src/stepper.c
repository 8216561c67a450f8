/* One relaxation step: derivatives of phi^n, multiplier update, R, two Helmholtz solves. */
#include "stepper.h"

PetscErrorCode StepperCreate(EnergyModel *em, Constraints *con, PetscReal dt, PetscReal M, PetscReal beta, HelmholtzSolver solver, PetscReal tol, Stepper *st)
{
  const PetscReal c = 3 / (2 * PETSC_SQRT2) / (8 * PETSC_PI);

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(st, sizeof *st));
  st->dt = dt, st->M = M, st->beta = beta, st->em = em, st->con = con;
  PetscCall(DerivativesCreate(em, &st->dv));
  PetscCall(VecDuplicate(st->dv.muE, &st->R));
  PetscCall(VecDuplicate(st->dv.muE, &st->delta));
  PetscCall(HelmholtzCreate(em->grid, PetscSqrtReal(beta * dt * M * c), solver, tol, 200, &st->H));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepperDestroy(Stepper *st)
{
  PetscFunctionBeginUser;
  PetscCall(DerivativesDestroy(&st->dv));
  PetscCall(VecDestroy(&st->R));
  PetscCall(VecDestroy(&st->delta));
  PetscCall(HelmholtzDestroy(&st->H));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepperEvaluate(Stepper *st, Vec phi)
{
  PetscFunctionBeginUser;
  PetscCall(DerivativesEvaluate(st->em, phi, &st->dv, &st->e));
  st->Eaug = ConstraintsAugmentedEnergy(st->con, &st->e);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* P^{-1} applied to v in place: two solves of (I - s Lap_2). */
static PetscErrorCode ApplyPinv(Stepper *st, Vec v, PetscInt *its)
{
  PetscInt a, b;

  PetscFunctionBeginUser;
  PetscCall(HelmholtzSolve(&st->H, v, v, &a));
  PetscCall(HelmholtzSolve(&st->H, v, v, &b));
  *its = a + b;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepperStep(Stepper *st, Vec phi)
{
  PetscReal rr;

  PetscFunctionBeginUser;
  PetscCall(StepperEvaluate(st, phi));
  ConstraintsUpdate(st->con, &st->e);
  st->Eaug = ConstraintsAugmentedEnergy(st->con, &st->e);
  PetscCall(ConstraintsResidual(st->con, &st->e, &st->dv, st->R));
  PetscCall(ModelInner(st->em, st->R, st->R, &rr));
  st->resnorm = PetscSqrtReal(rr);
  PetscCall(VecAXPBY(st->delta, -st->dt * st->M, 0.0, st->R));
  PetscCall(ApplyPinv(st, st->delta, &st->its));
  PetscCall(VecAXPY(phi, 1.0, st->delta));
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
