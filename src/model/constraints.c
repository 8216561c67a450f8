/* The augmented Lagrangian terms and the exact projection. Off constraints cost nothing: their
 * terms are not added. */
#include "model/constraints.h"
#include "base/options.h"
#include "base/dense.h"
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
      else if (!strcmp(tok, "centroid")) o->centroid = PETSC_TRUE;
      else SETERRQ(comm, PETSC_ERR_USER_INPUT, "-constrain: expected a list of area, volume, centroid, or none, got '%s'", tok);
    }
  }
  PetscCall(OptGetChoice(comm, "-constraint_method", &idx, NULL));
  o->method = (ConstraintMethod)idx;
  /* the augmented Lagrangian's penalties are for A and V; a centroid is held exactly or not at all */
  USER_CHECK(!o->centroid || o->method == CONSTRAINT_PROJECTION, "-constrain centroid: expected -constraint_method projection, got %s", ConstraintMethodNames[o->method]);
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

PetscErrorCode ConstraintsSetCentroid(MPI_Comm comm, Constraints *c, const ConstraintOptions *o, const Scene *s, const Energies *e)
{
  PetscInt  n = 0, dim = s->dim;
  PetscBool axisymmetric = (PetscBool)(s->geometry == GEOM_AXISYMMETRIC);
  const PetscBool *symmetry = s->symmetry;

  PetscFunctionBeginUser;
  for (PetscInt d = 0; d < 3; d++) {
    /* r-z: the axis holds r; 3D: a symmetry plane holds its direction */
    c->centroid[d] = (PetscBool)(o->centroid && d < dim && !(axisymmetric && d == 0) && !symmetry[d]);
    c->c0[d]       = c->centroid[d] && e->V > 0 ? e->X[d] / e->V : 0;
    n += c->centroid[d];
  }
  USER_CHECK(!o->centroid || n > 0, "-constrain centroid: every direction is held by a symmetry plane or the axis already (see -symmetry)");
  PetscFunctionReturn(PETSC_SUCCESS);
}

static const char *const CentroidForceNames[2][3] = {{"f_x", "f_y", "f_z"}, {"f_r", "f_z", ""}};

void ConstraintsCentroidAttrs(Constraints *c, PetscBool axisymmetric, StateAttrs *t)
{
  static const char *const c0[2][3] = {{"c0_x", "c0_y", "c0_z"}, {"c0_r", "c0_z", ""}}, *const (*f)[3] = CentroidForceNames;

  for (PetscInt d = 0; d < 3; d++)
    if (c->centroid[d]) {
      StateAttrsReal(t, c0[axisymmetric][d], &c->c0[d]);
      StateAttrsReal(t, f[axisymmetric][d], &c->f[d]);
    }
}

PetscInt ConstraintsOn(const Constraints *c, PetscInt slot[CON_SLOTS])
{
  PetscInt n = 0;
  if (c->area) slot[n++] = CON_AREA;
  if (c->volume) slot[n++] = CON_VOLUME;
  for (PetscInt d = 0; d < 3; d++)
    if (c->centroid[d]) slot[n++] = CON_CENTROID + d;
  return n;
}

PetscReal ConstraintsError(const Constraints *c, const Energies *e, PetscInt slot)
{
  if (slot == CON_AREA) return e->A - c->A0;
  if (slot == CON_VOLUME) return e->V - c->V0;
  return e->X[slot - CON_CENTROID] - c->c0[slot - CON_CENTROID] * e->V;
}

/* G_d / V0 is the centroid's offset; over V0^(1/3) it is relative to the vesicle's size */
PetscReal ConstraintsScale(const Constraints *c, PetscInt slot)
{
  if (slot == CON_AREA) return c->A0;
  if (slot == CON_VOLUME) return c->V0;
  return c->V0 * PetscCbrtReal(c->V0);
}

PetscReal ConstraintsRelative(const Constraints *c, const Energies *e, PetscInt slot)
{
  if (slot == CON_AREA) return e->A / c->A0 - 1;
  if (slot == CON_VOLUME) return e->V / c->V0 - 1;
  return ConstraintsError(c, e, slot) / ConstraintsScale(c, slot);
}

PetscReal *ConstraintsMultiplier(Constraints *c, PetscInt slot)
{
  if (slot == CON_AREA) return &c->gamma;
  if (slot == CON_VOLUME) return &c->dp;
  return &c->f[slot - CON_CENTROID];
}

void ConstraintsMultipliersGet(Constraints *c, Multipliers *m)
{
  for (PetscInt k = 0; k < CON_SLOTS; k++) m->m[k] = *ConstraintsMultiplier(c, k);
}

void ConstraintsMultipliersSet(Constraints *c, const Multipliers *m)
{
  for (PetscInt k = 0; k < CON_SLOTS; k++) *ConstraintsMultiplier(c, k) = m->m[k];
}

void ConstraintsMultipliersAttrs(const Constraints *c, PetscBool axisymmetric, Multipliers *m, StateAttrs *t)
{
  StateAttrsReal(t, "gamma", &m->m[CON_AREA]);
  StateAttrsReal(t, "dp", &m->m[CON_VOLUME]);
  for (PetscInt d = 0; d < 3; d++)
    if (c->centroid[d]) StateAttrsReal(t, CentroidForceNames[axisymmetric][d], &m->m[CON_CENTROID + d]);
}

/* out += sum_d a_d (x_d - c_d)/2 over the held directions */
static PetscErrorCode AddCentroidGradients(const Constraints *c, EnergyModel *em, const PetscReal a[3], Vec out)
{
  Grid        *g = em->grid;
  PetscScalar *o;

  PetscFunctionBeginUser;
  PetscCall(VecGetArray(out, &o));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscInt  n = i + g->xm[0] * (j + g->xm[1] * k), idx[3] = {i, j, k};
        PetscReal s = 0;
        for (PetscInt d = 0; d < 3; d++)
          if (c->centroid[d]) s += a[d] * (g->x[d][idx[d]] - c->c0[d]);
        o[n] += 0.5 * s;
      }
  PetscCall(VecRestoreArray(out, &o));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ConstraintsGradient(const Constraints *c, EnergyModel *em, const Derivatives *dv, PetscInt slot, Vec out)
{
  PetscReal a[3] = {0, 0, 0};

  PetscFunctionBeginUser;
  if (slot == CON_AREA) PetscCall(VecCopy(dv->gA, out));
  else if (slot == CON_VOLUME) PetscCall(VecSet(out, 0.5));
  else {
    PetscCall(VecSet(out, 0));
    a[slot - CON_CENTROID] = 1;
    PetscCall(AddCentroidGradients(c, em, a, out));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscReal ConstraintsAugmentedEnergy(const Constraints *c, const Energies *e)
{
  PetscReal E = e->E;
  if (c->area) E += c->gamma * (e->A - c->A0) + 0.5 * c->M1 * (e->A - c->A0) * (e->A - c->A0);
  if (c->volume) E += c->dp * (e->V - c->V0) + 0.5 * c->M2 * (e->V - c->V0) * (e->V - c->V0);
  for (PetscInt d = 0; d < 3; d++)
    if (c->centroid[d]) E += c->f[d] * ConstraintsError(c, e, CON_CENTROID + d);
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
  for (PetscInt d = 0; d < 3; d++)
    if (c->centroid[d] && !(PetscAbsReal(ConstraintsRelative(c, e, CON_CENTROID + d)) <= ctol)) return PETSC_FALSE;
  return PETSC_TRUE;
}

PetscErrorCode ConstraintsResidual(const Constraints *c, EnergyModel *em, const Energies *e, const Derivatives *dv, Vec R)
{
  PetscReal pa = c->method == CONSTRAINT_AUGMENTED ? c->M1 * (e->A - c->A0) : 0;
  PetscReal pv = c->method == CONSTRAINT_AUGMENTED ? c->M2 * (e->V - c->V0) : 0;

  PetscFunctionBeginUser;
  PetscCall(VecCopy(dv->muE, R));
  if (c->area) PetscCall(VecAXPY(R, c->gamma + pa, dv->gA));
  if (c->volume) PetscCall(VecShift(R, 0.5 * (c->dp + pv)));
  if (c->centroid[0] || c->centroid[1] || c->centroid[2]) PetscCall(AddCentroidGradients(c, em, c->f, R));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscReal ConstraintsProjectTolerance(PetscInt64 n)
{
  return 8 * PetscSqrtReal((PetscReal)n) * DBL_EPSILON;
}

/* The frozen Jacobian of the constraints after the step with respect to the multipliers'
 * increments, J[p][q] = <grad_p, corr_q> over the m slots on (the identity where a slot is off). */
static PetscErrorCode ProjectJacobian(const Constraints *c, EnergyModel *em, const Derivatives *dv, PetscInt m, const PetscInt slot[], Vec corr[], Vec work, PetscReal J[])
{
  PetscFunctionBeginUser;
  for (PetscInt p = 0; p < m; p++) {
    PetscCall(ConstraintsGradient(c, em, dv, slot[p], work));
    for (PetscInt q = 0; q < m; q++) PetscCall(ModelInner(em, work, corr[slot[q]], &J[p * m + q]));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

#define PROJECT_MAXIT 30
/* The evaluation noise of A can exceed the tolerance a little (measured: 0.6 of it on 16^3
 * cells): a Newton update that no longer halves the error is at that noise, accepted within
 * this factor of the tolerance. */
#define PROJECT_NOISE 64

/* work = phi + delta0 + sum_p x_p corr_p, the constraint errors F there, the larger relative
 * one (the convergence test) and the sum of their squares (the merit of a backtracking step: it
 * credits a step that fixes the reachable volume while the area cannot improve). */
static PetscErrorCode ProjectEvaluate(const Constraints *c, EnergyModel *em, Vec phi, Vec delta0, PetscInt m, const PetscInt slot[], Vec corr[], Vec work, const PetscReal x[], PetscReal F[], PetscReal *rel, PetscReal *merit)
{
  Energies e;

  PetscFunctionBeginUser;
  PetscCall(VecWAXPY(work, 1.0, phi, delta0));
  for (PetscInt p = 0; p < m; p++) PetscCall(VecAXPY(work, x[p], corr[slot[p]]));
  PetscCall(EnergyAreaVolume(em, work, &e.A, &e.V, e.X));
  *rel = *merit = 0;
  for (PetscInt p = 0; p < m; p++) {
    PetscReal r = PetscAbsReal((F[p] = ConstraintsError(c, &e, slot[p])) / ConstraintsScale(c, slot[p]));
    *rel = PetscMax(*rel, r), *merit += r * r;
  }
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
PetscErrorCode ConstraintsProject(Constraints *c, EnergyModel *em, const Derivatives *dv, Vec phi, Vec delta0, Vec corr[CON_SLOTS], Vec work, PetscReal *miss)
{
  Grid     *g = em->grid;
  PetscInt  slot[CON_SLOTS], m = ConstraintsOn(c, slot);
  PetscReal J[CON_SLOTS * CON_SLOTS], x[CON_SLOTS] = {0}, F[CON_SLOTS], xt[CON_SLOTS], Ft[CON_SLOTS] = {0}; /* x: the multipliers' increments */
  PetscReal tol = ConstraintsProjectTolerance((PetscInt64)g->N[0] * g->N[1] * g->N[2]), rel, merit, relt = PETSC_MAX_REAL, meritt = PETSC_MAX_REAL, prev = PETSC_MAX_REAL;
  PetscBool done = PETSC_FALSE, moved = PETSC_TRUE;

  PetscFunctionBeginUser;
  PetscCall(ProjectJacobian(c, em, dv, m, slot, corr, work, J));
  PetscCall(ProjectEvaluate(c, em, phi, delta0, m, slot, corr, work, x, F, &rel, &merit));
  for (PetscInt it = 0; it < PROJECT_MAXIT && moved; it++) {
    PetscReal a[CON_SLOTS * CON_SLOTS], dx[CON_SLOTS];
    done = ProjectConverged(rel, prev, tol);
    if (done) break; /* work holds the field of x */
    PetscCall(PetscArraycpy(a, J, m * m));
    PetscCall(PetscArraycpy(dx, F, m));
    PetscCheck(DenseSolve(m, a, dx), g->comm, PETSC_ERR_NOT_CONVERGED, "the constraint projection is singular (no membrane left?)");
    moved = PETSC_FALSE;
    for (int half = 0, lambda = 1; half < 20 && !moved; half++, lambda *= 2) {
      for (PetscInt p = 0; p < m; p++) xt[p] = x[p] - dx[p] / lambda;
      PetscCall(ProjectEvaluate(c, em, phi, delta0, m, slot, corr, work, xt, Ft, &relt, &meritt));
      /* at the noise level every step is taken: the error no longer falls reliably there */
      moved = (PetscBool)(!PetscIsInfOrNanReal(meritt) && (meritt < merit || rel <= PROJECT_NOISE * tol));
    }
    if (moved) {
      prev = rel, rel = relt, merit = meritt;
      PetscCall(PetscArraycpy(x, xt, m));
      PetscCall(PetscArraycpy(F, Ft, m));
    }
  }
  done = ProjectConverged(rel, prev, tol);
  *miss = done ? 0 : rel;
  /* out of one step's reach (a start far from the targets): the best iterate, reported */
  if (!moved) PetscCall(ProjectEvaluate(c, em, phi, delta0, m, slot, corr, work, x, F, &rel, &merit));
  PetscCall(VecCopy(work, phi));
  for (PetscInt p = 0; p < m; p++) *ConstraintsMultiplier(c, slot[p]) += x[p];
  PetscFunctionReturn(PETSC_SUCCESS);
}
