/* The augmented Lagrangian terms and the exact projection. Off constraints cost nothing: their
 * terms are not added. */
#include "constraints.h"
#include "options.h"
#include <float.h>
#include <string.h>

const char *const ConstraintMethodNames[] = {"augmented", "projection", NULL};

#define USER_CHECK(cond, ...) PetscCheck(cond, comm, PETSC_ERR_USER_INPUT, __VA_ARGS__)

PetscErrorCode ConstraintOptionsFromOptions(MPI_Comm comm, ConstraintOptions *o)
{
  char     buf[256];
  PetscInt idx;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(o, sizeof *o));
  PetscCall(OptGetString(comm, "-constrain", "area,volume", buf, sizeof buf, NULL));
  if (strcmp(buf, "none")) {
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
      if (!strcmp(tok, "area")) o->area = PETSC_TRUE;
      else if (!strcmp(tok, "volume")) o->volume = PETSC_TRUE;
      else SETERRQ(comm, PETSC_ERR_USER_INPUT, "-constrain: expected area, volume, area,volume or none, got '%s'", tok);
    }
  }
  PetscCall(OptGetChoice(comm, "-constraint_method", ConstraintMethodNames, CONSTRAINT_AUGMENTED, &idx, NULL));
  o->method = (ConstraintMethod)idx;
  PetscCall(OptGetReal(comm, "-A0", 0, &o->A0, &o->setA0));
  PetscCall(OptGetReal(comm, "-V0", 0, &o->V0, &o->setV0));
  USER_CHECK(!o->setA0 || o->A0 > 0, "-A0: expected a positive area, got %g", (double)o->A0);
  USER_CHECK(!o->setV0 || o->V0 > 0, "-V0: expected a positive volume, got %g", (double)o->V0);
  USER_CHECK(!o->setA0 || o->area, "-A0: the area is not constrained (see -constrain)");
  USER_CHECK(!o->setV0 || o->volume, "-V0: the volume is not constrained (see -constrain)");
  PetscCall(OptGetReal(comm, "-M1", 0, &o->M1, &o->setM1));
  PetscCall(OptGetReal(comm, "-M2", 0, &o->M2, &o->setM2));
  USER_CHECK(!o->setM1 || o->M1 > 0, "-M1: expected a positive penalty, got %g", (double)o->M1);
  USER_CHECK(!o->setM2 || o->M2 > 0, "-M2: expected a positive penalty, got %g", (double)o->M2);
  PetscFunctionReturn(PETSC_SUCCESS);
}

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

PetscBool ConstraintsMet(const Constraints *c, const Energies *e, PetscReal ctol)
{
  if (c->area && !(PetscAbsReal(e->A / c->A0 - 1) <= ctol)) return PETSC_FALSE;
  if (c->volume && !(PetscAbsReal(e->V / c->V0 - 1) <= ctol)) return PETSC_FALSE;
  return PETSC_TRUE;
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

PetscReal ConstraintsProjectTolerance(PetscInt64 n)
{
  return 8 * PetscSqrtReal((PetscReal)n) * DBL_EPSILON;
}

/* The frozen Jacobian of (A, V) after the step with respect to the multipliers' increments. */
static PetscErrorCode ProjectJacobian(const Constraints *c, EnergyModel *em, const Derivatives *dv, Vec deltaA, Vec deltaV, Vec work, PetscReal J[2][2])
{
  PetscFunctionBeginUser;
  J[0][0] = J[1][1] = 1, J[0][1] = J[1][0] = 0;
  PetscCall(VecSet(work, 0.5));
  if (c->area) {
    PetscCall(ModelInner(em, dv->gA, deltaA, &J[0][0]));
    if (c->volume) PetscCall(ModelInner(em, dv->gA, deltaV, &J[0][1]));
  }
  if (c->volume) {
    PetscCall(ModelInner(em, work, deltaV, &J[1][1]));
    if (c->area) PetscCall(ModelInner(em, work, deltaA, &J[1][0]));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

#define PROJECT_MAXIT 30

PetscErrorCode ConstraintsProject(Constraints *c, EnergyModel *em, const Derivatives *dv, Vec phi, Vec delta0, Vec deltaA, Vec deltaV, Vec work)
{
  Grid     *g = em->grid;
  PetscReal J[2][2], x[2] = {0, 0}, F[2] = {0, 0}; /* x: the increments of gamma and dp */
  PetscReal tol = ConstraintsProjectTolerance((PetscInt64)g->N[0] * g->N[1] * g->N[2]);
  PetscBool done = PETSC_FALSE;

  PetscFunctionBeginUser;
  PetscCall(ProjectJacobian(c, em, dv, deltaA, deltaV, work, J));
  for (int it = 0; it <= PROJECT_MAXIT && !done; it++) {
    PetscReal A, V, det, dx[2];
    PetscCall(VecWAXPY(work, 1.0, phi, delta0));
    if (c->area) PetscCall(VecAXPY(work, x[0], deltaA));
    if (c->volume) PetscCall(VecAXPY(work, x[1], deltaV));
    PetscCall(EnergyAreaVolume(em, work, &A, &V));
    F[0] = c->area ? A - c->A0 : 0;
    F[1] = c->volume ? V - c->V0 : 0;
    done = (PetscBool)(PetscAbsReal(F[0]) <= tol * c->A0 && PetscAbsReal(F[1]) <= tol * c->V0);
    if (done || it == PROJECT_MAXIT) break; /* work holds the field of the current x */
    det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
    PetscCheck(det != 0, g->comm, PETSC_ERR_NOT_CONVERGED, "the constraint projection is singular (no membrane left?)");
    dx[0] = (J[1][1] * F[0] - J[0][1] * F[1]) / det;
    dx[1] = (J[0][0] * F[1] - J[1][0] * F[0]) / det;
    x[0] -= dx[0], x[1] -= dx[1];
  }
  PetscCheck(done, g->comm, PETSC_ERR_NOT_CONVERGED, "the constraint projection did not converge in %d iterations: |A/A0 - 1| = %.2e, |V/V0 - 1| = %.2e, tolerance %.2e (a step too large for the constraints? try a smaller -dt)", PROJECT_MAXIT,
             c->area ? (double)PetscAbsReal(F[0] / c->A0) : 0.0, c->volume ? (double)PetscAbsReal(F[1] / c->V0) : 0.0, (double)tol);
  PetscCall(VecCopy(work, phi));
  if (c->area) c->gamma += x[0];
  if (c->volume) c->dp += x[1];
  PetscFunctionReturn(PETSC_SUCCESS);
}
