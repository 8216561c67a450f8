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
  if (c->started) {
    if (c->area) c->gamma += c->M1 * (e->A - c->A0);
    if (c->volume) c->dp += c->M2 * (e->V - c->V0);
  }
  c->started = PETSC_TRUE;
}

PetscErrorCode ConstraintsResidual(const Constraints *c, const Energies *e, const Derivatives *dv, Vec R)
{
  PetscFunctionBeginUser;
  PetscCall(VecCopy(dv->muE, R));
  if (c->area) PetscCall(VecAXPY(R, c->gamma + c->M1 * (e->A - c->A0), dv->gA));
  if (c->volume) PetscCall(VecShift(R, 0.5 * (c->dp + c->M2 * (e->V - c->V0))));
  PetscFunctionReturn(PETSC_SUCCESS);
}
