/* The augmented Lagrangian terms and the exact projection. Off constraints cost nothing: their
 * terms are not added. */
#include "model/constraints.h"
#include "base/options.h"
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
  PetscCall(OptGetString(comm, "-constrain", buf, sizeof buf, NULL));
  if (strcmp(buf, "none")) {
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
      if (!strcmp(tok, "area")) o->area = PETSC_TRUE;
      else if (!strcmp(tok, "volume")) o->volume = PETSC_TRUE;
      else SETERRQ(comm, PETSC_ERR_USER_INPUT, "-constrain: expected area, volume, area,volume or none, got '%s'", tok);
    }
  }
  PetscCall(OptGetChoice(comm, "-constraint_method", &idx, NULL));
  o->method = (ConstraintMethod)idx;
  PetscCall(OptGetReal(comm, "-A0", &o->A0, &o->setA0));
  PetscCall(OptGetReal(comm, "-V0", &o->V0, &o->setV0));
  USER_CHECK(!o->setA0 || o->A0 > 0, "-A0: expected a positive area, got %g", (double)o->A0);
  USER_CHECK(!o->setV0 || o->V0 > 0, "-V0: expected a positive volume, got %g", (double)o->V0);
  USER_CHECK(!o->setA0 || o->area, "-A0: the area is not constrained (see -constrain)");
  USER_CHECK(!o->setV0 || o->volume, "-V0: the volume is not constrained (see -constrain)");
  PetscCall(OptGetReal(comm, "-M1", &o->M1, &o->setM1));
  PetscCall(OptGetReal(comm, "-M2", &o->M2, &o->setM2));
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
/* The evaluation noise of A can exceed the tolerance a little (measured: 0.6 of it on 16^3
 * cells): a Newton update that no longer halves the error is at that noise, accepted within
 * this factor of the tolerance. */
#define PROJECT_NOISE 64

/* work = phi + delta0 + x0 deltaA + x1 deltaV, the constraint errors F there, the larger relative
 * one (the convergence test) and the sum of their squares (the merit of a backtracking step: it
 * credits a step that fixes the reachable volume while the area cannot improve). */
static PetscErrorCode ProjectEvaluate(const Constraints *c, EnergyModel *em, Vec phi, Vec delta0, Vec deltaA, Vec deltaV, Vec work, const PetscReal x[2], PetscReal F[2], PetscReal *rel, PetscReal *merit)
{
  PetscReal A, V, eA, eV;

  PetscFunctionBeginUser;
  PetscCall(VecWAXPY(work, 1.0, phi, delta0));
  if (c->area) PetscCall(VecAXPY(work, x[0], deltaA));
  if (c->volume) PetscCall(VecAXPY(work, x[1], deltaV));
  PetscCall(EnergyAreaVolume(em, work, &A, &V));
  F[0]   = c->area ? A - c->A0 : 0;
  F[1]   = c->volume ? V - c->V0 : 0;
  eA     = c->area ? PetscAbsReal(F[0] / c->A0) : 0;
  eV     = c->volume ? PetscAbsReal(F[1] / c->V0) : 0;
  *rel   = PetscMax(eA, eV);
  *merit = eA * eA + eV * eV;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Converged: at the tolerance, or stalled at the evaluation noise within PROJECT_NOISE of it. */
static PetscBool ProjectConverged(PetscReal rel, PetscReal prev, PetscReal tol)
{
  return (PetscBool)(rel <= tol || (rel <= PROJECT_NOISE * tol && rel > 0.5 * prev));
}

/* Newton with backtracking: far from a reachable target (A along the corrections is close to a
 * parabola, which may not reach A0) a full Newton step can run away to Inf; halving it until the
 * error falls keeps the iterates bounded. Near the solution the full step is taken, so a
 * converging projection is plain Newton. */
PetscErrorCode ConstraintsProject(Constraints *c, EnergyModel *em, const Derivatives *dv, Vec phi, Vec delta0, Vec deltaA, Vec deltaV, Vec work, PetscReal *miss)
{
  Grid     *g = em->grid;
  PetscReal J[2][2], x[2] = {0, 0}, F[2], xt[2], Ft[2] = {0, 0}; /* x: the increments of gamma and dp */
  PetscReal tol = ConstraintsProjectTolerance((PetscInt64)g->N[0] * g->N[1] * g->N[2]), rel, merit, relt = PETSC_MAX_REAL, meritt = PETSC_MAX_REAL, prev = PETSC_MAX_REAL;
  PetscBool done = PETSC_FALSE, moved = PETSC_TRUE;

  PetscFunctionBeginUser;
  PetscCall(ProjectJacobian(c, em, dv, deltaA, deltaV, work, J));
  PetscReal det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
  PetscCall(ProjectEvaluate(c, em, phi, delta0, deltaA, deltaV, work, x, F, &rel, &merit));
  for (int it = 0; it < PROJECT_MAXIT && moved; it++) {
    done = ProjectConverged(rel, prev, tol);
    if (done) break; /* work holds the field of x */
    PetscCheck(det != 0, g->comm, PETSC_ERR_NOT_CONVERGED, "the constraint projection is singular (no membrane left?)");
    PetscReal dx[2] = {(J[1][1] * F[0] - J[0][1] * F[1]) / det, (J[0][0] * F[1] - J[1][0] * F[0]) / det};
    moved = PETSC_FALSE;
    for (int half = 0, lambda = 1; half < 20 && !moved; half++, lambda *= 2) {
      xt[0] = x[0] - dx[0] / lambda, xt[1] = x[1] - dx[1] / lambda;
      PetscCall(ProjectEvaluate(c, em, phi, delta0, deltaA, deltaV, work, xt, Ft, &relt, &meritt));
      /* at the noise level every step is taken: the error no longer falls reliably there */
      moved = (PetscBool)(!PetscIsInfOrNanReal(meritt) && (meritt < merit || rel <= PROJECT_NOISE * tol));
    }
    if (moved) prev = rel, rel = relt, merit = meritt, x[0] = xt[0], x[1] = xt[1], F[0] = Ft[0], F[1] = Ft[1];
  }
  done = ProjectConverged(rel, prev, tol);
  *miss = done ? 0 : rel;
  /* out of one step's reach (a start far from the targets): the best iterate, reported */
  if (!moved) PetscCall(ProjectEvaluate(c, em, phi, delta0, deltaA, deltaV, work, x, F, &rel, &merit));
  PetscCall(VecCopy(work, phi));
  if (c->area) c->gamma += x[0];
  if (c->volume) c->dp += x[1];
  PetscFunctionReturn(PETSC_SUCCESS);
}
