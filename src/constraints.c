/* The augmented Lagrangian terms. Off constraints cost nothing: their terms are not added. */
#include "constraints.h"

PetscReal ConstraintsAugmentedEnergy(const Constraints *c, const Energies *e)
{
  PetscReal E = e->E;
  if (c->area) E += c->gamma * (e->A - c->A0) + 0.5 * c->M1 * (e->A - c->A0) * (e->A - c->A0);
  if (c->volume) E += c->dp * (e->V - c->V0) + 0.5 * c->M2 * (e->V - c->V0) * (e->V - c->V0);
  return E;
}

void ConstraintsUpdate(Constraints *c, const Energies *e)
{
  if (c->started && c->method == CONSTRAINT_AUGMENTED) {
    if (c->area) c->gamma += c->M1 * (e->A - c->A0);
    if (c->volume) c->dp += c->M2 * (e->V - c->V0);
  }
  c->started = PETSC_TRUE;
}

PetscErrorCode ConstraintsResidual(const Constraints *c, const Energies *e, const Derivatives *dv, Vec R)
{
  PetscReal pa = c->method == CONSTRAINT_AUGMENTED ? c->M1 * (e->A - c->A0) : 0;
  PetscReal pv = c->method == CONSTRAINT_AUGMENTED ? c->M2 * (e->V - c->V0) : 0;

  PetscFunctionBeginUser;
  PetscCall(VecCopy(dv->muE, R));
  if (c->area) PetscCall(VecAXPY(R, c->gamma + pa, dv->gA));
  if (c->volume) PetscCall(VecShift(R, 0.5 * (c->dp + pv)));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ConstraintsProject(Constraints *c, EnergyModel *em, const Derivatives *dv, Vec phi, Vec delta0, Vec deltaA, Vec deltaV, Vec work)
{
  PetscReal J[2][2] = {{1, 0}, {0, 1}};
  PetscReal x[2]    = {0, 0}; /* the increments of gamma and dp */

  PetscFunctionBeginUser;
  /* frozen Jacobian of (A, V) after the step with respect to the multipliers */
  PetscCall(VecSet(work, 0.5));
  if (c->area) {
    PetscCall(ModelInner(em, dv->gA, deltaA, &J[0][0]));
    if (c->volume) PetscCall(ModelInner(em, dv->gA, deltaV, &J[0][1]));
  }
  if (c->volume) {
    PetscCall(ModelInner(em, work, deltaV, &J[1][1]));
    if (c->area) PetscCall(ModelInner(em, work, deltaA, &J[1][0]));
  }
  for (int it = 0; it < 30; it++) {
    PetscReal A, V, F[2], det, dx[2];
    PetscCall(VecWAXPY(work, 1.0, phi, delta0));
    if (c->area) PetscCall(VecAXPY(work, x[0], deltaA));
    if (c->volume) PetscCall(VecAXPY(work, x[1], deltaV));
    PetscCall(EnergyAreaVolume(em, work, &A, &V));
    F[0] = c->area ? A - c->A0 : 0;
    F[1] = c->volume ? V - c->V0 : 0;
    if (PetscAbsReal(F[0]) <= 1e-14 * c->A0 && PetscAbsReal(F[1]) <= 1e-14 * c->V0) break;
    det   = J[0][0] * J[1][1] - J[0][1] * J[1][0];
    PetscCheck(det != 0, em->grid->comm, PETSC_ERR_NOT_CONVERGED, "the constraint projection is singular (no membrane left?)");
    dx[0] = (J[1][1] * F[0] - J[0][1] * F[1]) / det;
    dx[1] = (J[0][0] * F[1] - J[1][0] * F[0]) / det;
    x[0] -= dx[0], x[1] -= dx[1];
  }
  PetscCall(VecCopy(work, phi));
  if (c->area) c->gamma += x[0];
  if (c->volume) c->dp += x[1];
  PetscFunctionReturn(PETSC_SUCCESS);
}
