/* The simplified string method's iteration: step every image this group owns, share the images
 * between the groups, re-place them at equal arc length, and measure the stop test's figures. The
 * re-placement runs on every group on the same images, so every group holds the same string. */
#include "path/string_method.h"
#include <stdio.h>

const char *const StringTangentNames[] = {"central", "spline", NULL};

static PetscInt BlockStart(PetscInt n, PetscMPIInt ngroups, PetscMPIInt g)
{
  return (PetscInt)((PetscInt64)g * n / ngroups); /* group g owns [g n / G, (g + 1) n / G) */
}

PetscMPIInt StringOwner(PetscInt n, PetscMPIInt ngroups, PetscInt i)
{
  PetscMPIInt g = ngroups - 1;
  while (g > 0 && BlockStart(n, ngroups, g) > i) g--;
  return g;
}

PetscErrorCode StringMethodCreate(PetscInt n, Vec *phi, const Metric *pm, PathInterp interp, PetscBool fix_ends, PetscReal dt, StringStepFn step, void *ctx, MPI_Comm cross, PetscMPIInt group, PetscMPIInt ngroups, StringMethod *sm)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(sm, sizeof *sm));
  PetscCheck(n >= 3, pm->comm, PETSC_ERR_USER_INPUT, "-images: a string needs at least 3 images, got %" PetscInt_FMT, n);
  PetscCheck(ngroups >= 1 && ngroups <= n, pm->comm, PETSC_ERR_ARG_OUTOFRANGE, "%d rank groups for %" PetscInt_FMT " images: every group needs an image", (int)ngroups, n);
  sm->n = n, sm->phi = phi, sm->pm = *pm, sm->interp = interp, sm->fix_ends = fix_ends, sm->dt = dt;
  sm->step = step, sm->ctx = ctx, sm->cross = cross, sm->group = group, sm->ngroups = ngroups;
  sm->lo = BlockStart(n, ngroups, group), sm->hi = BlockStart(n, ngroups, group + 1);
  sm->climber = -1;
  PetscCall(PetscCalloc4(n, &sm->E, n, &sm->res, n, &sm->disp, n, &sm->s));
  PetscCall(VecDuplicateVecs(phi[0], sm->hi - sm->lo, &sm->old));
  PetscCall(VecDuplicateVecs(phi[0], n - 2, &sm->work));
  PetscCall(VecDuplicate(phi[0], &sm->tau));
  PetscCall(VecDuplicate(phi[0], &sm->hold));
  PetscCall(PetscMalloc1(n, &sm->pre));
  PetscCall(PathArcLength(&sm->pm, n, phi, sm->tau, sm->s));
  sm->length = sm->s[n - 1];
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StringMethodDestroy(StringMethod *sm)
{
  PetscFunctionBeginUser;
  if (sm->old) PetscCall(VecDestroyVecs(sm->hi - sm->lo, &sm->old));
  if (sm->work) PetscCall(VecDestroyVecs(sm->n - 2, &sm->work));
  PetscCall(VecDestroy(&sm->tau));
  PetscCall(VecDestroy(&sm->hold));
  PetscCall(PetscFree(sm->pre));
  PetscCall(PetscFree4(sm->E, sm->res, sm->disp, sm->s));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StringShare(StringMethod *sm)
{
  PetscFunctionBeginUser;
  if (sm->ngroups == 1) PetscFunctionReturn(PETSC_SUCCESS);
  for (PetscInt i = 0; i < sm->n; i++) {
    PetscScalar *a;
    PetscInt     nl;
    PetscCall(VecGetLocalSize(sm->phi[i], &nl));
    PetscCall(VecGetArray(sm->phi[i], &a));
    PetscCallMPI(MPI_Bcast(a, (PetscMPIInt)nl, MPIU_SCALAR, StringOwner(sm->n, sm->ngroups, i), sm->cross));
    PetscCall(VecRestoreArray(sm->phi[i], &a));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StringGather(StringMethod *sm, PetscInt k, PetscReal *x)
{
  PetscFunctionBeginUser;
  if (sm->ngroups > 1) PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, x, (PetscMPIInt)(sm->n * k), MPIU_REAL, MPIU_SUM, sm->cross));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static StringMode ModeOf(const StringMethod *sm, PetscInt i)
{
  if (i == 0 || i == sm->n - 1) return sm->fix_ends ? STRING_MEASURE : STRING_FREE;
  return i == sm->climber ? STRING_CLIMB : STRING_NORMAL;
}

/* The tangent at image i from the string as it was before this iteration's steps (the images
 * this group owns below i have been stepped already, so their old copies are read): central, or
 * from the spline's slope weights W of that string. */
static PetscErrorCode Tangent(StringMethod *sm, const PetscScalar *W, PetscInt i)
{
  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < sm->n; k++) sm->pre[k] = k >= sm->lo && k < i ? sm->old[k - sm->lo] : sm->phi[k];
  if (W) PetscCall(PathSplineTangent(&sm->pm, sm->n, sm->pre, W + i * sm->n, sm->tau));
  else PetscCall(PathTangent(&sm->pm, 3, sm->pre + i - 1, 1, sm->tau));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The mobility image i's normal step showed, mu = |d - <d, tau> tau| / res (d its displacement,
 * tau still the tangent it was given): what a sideways move of the tangent is multiplied by. The
 * tangential part of d is left out, since the re-placement discards it and a preconditioner's
 * anisotropy would put it there. */
static PetscErrorCode Mobility(StringMethod *sm, PetscInt i, PetscReal res, PetscReal *mu)
{
  PetscReal dd, dtau;

  PetscFunctionBeginUser;
  PetscCall(VecWAXPY(sm->hold, -1.0, sm->old[i - sm->lo], sm->phi[i]));
  PetscCall(sm->pm.inner(sm->pm.ctx, sm->hold, sm->hold, &dd));
  PetscCall(sm->pm.inner(sm->pm.ctx, sm->hold, sm->tau, &dtau));
  *mu = res > 0 ? PetscSqrtReal(PetscMax(dd - dtau * dtau, 0)) / res : 0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Steps this group's images; buf holds E, res and (upwind) the mobility of each image (zeros for
 * the others'). */
static PetscErrorCode StepImages(StringMethod *sm, PetscReal *buf)
{
  PetscInt     n = sm->n;
  PetscScalar *W = NULL;

  PetscFunctionBeginUser;
  /* sm->s: the arc lengths of the string before the steps */
  if (sm->tangent == STRING_TANGENT_SPLINE) {
    PetscCall(PetscMalloc1(n * n, &W));
    PetscCall(PathSplineSlopeWeights(n, sm->s, W));
  }
  for (PetscInt i = sm->lo; i < sm->hi; i++) PetscCall(VecCopy(sm->phi[i], sm->old[i - sm->lo]));
  for (PetscInt i = sm->lo; i < sm->hi; i++) {
    StringMode mode = ModeOf(sm, i);
    PetscReal  E = sm->E[i], res = sm->res[i];
    if (mode == STRING_NORMAL || mode == STRING_CLIMB) PetscCall(Tangent(sm, W, i));
    if (mode != STRING_MEASURE || !sm->ends_measured) PetscCall(sm->step(sm->ctx, i, mode, mode == STRING_NORMAL || mode == STRING_CLIMB ? sm->tau : NULL, &E, &res));
    buf[i] = E, buf[n + i] = res;
    if (sm->upwind && mode == STRING_NORMAL) PetscCall(Mobility(sm, i, res, &buf[2 * n + i]));
  }
  PetscCall(PetscFree(W));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* +1 or -1: the neighbour of image i that E rises towards through i; 0 at an extremum. */
static int Uphill(const PetscReal *E, PetscInt i)
{
  if (E[i - 1] < E[i] && E[i] < E[i + 1]) return 1;
  if (E[i - 1] > E[i] && E[i] > E[i + 1]) return -1;
  return 0;
}

/* The upwind correction of the steps (see StringMethod.upwind), on every group alike: the stepped
 * images shared, the string before the steps in work, E and mu gathered. D_i = d_i + w (D_u - d_i),
 * w = sigma / (1 + sigma). The images go in falling energy, so an uphill neighbour's D is final
 * when read. An end is never read: it is a minimum once converged, and the string before the
 * steps is kept for the interior only. */
static PetscErrorCode UpwindSteps(StringMethod *sm, const PetscReal *E, const PetscReal *mu)
{
  PetscInt   n = sm->n, *order;
  PetscReal *s = sm->s;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(n, &order));
  for (PetscInt k = 0; k < n; k++) order[k] = k;
  for (PetscInt k = 1; k < n; k++)
    for (PetscInt j = k; j > 0 && E[order[j]] > E[order[j - 1]]; j--) {
      PetscInt t   = order[j];
      order[j]     = order[j - 1];
      order[j - 1] = t;
    }
  for (PetscInt k = 0; k < n; k++) {
    PetscInt  i = order[k], u;
    PetscReal sigma, w;
    if (i == 0 || i == n - 1 || ModeOf(sm, i) != STRING_NORMAL) continue;
    u = i + Uphill(E, i);
    if (u == i || u == 0 || u == n - 1) continue;
    sigma = mu[i] * PetscAbsReal(E[i + 1] - E[i - 1]) / (s[i + 1] - s[i - 1]) / PetscAbsReal(s[u] - s[i]);
    w     = sigma / (1 + sigma);
    /* phi_i <- (1 - w) phi_i + w (phi_u - pre_u + pre_i) */
    PetscCall(VecWAXPY(sm->hold, -1.0, sm->work[u - 1], sm->phi[u]));
    PetscCall(VecAXPY(sm->hold, 1.0, sm->work[i - 1]));
    PetscCall(VecAXPBY(sm->phi[i], w, 1 - w, sm->hold));
  }
  PetscCall(PetscFree(order));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Equal arc length over the whole string, or on each side of the climbing image. s (n entries)
 * is scratch for the stepped string's arc lengths: not sm->s, which Saddle still reads (and which
 * two calls on the halves would leave holding neither string's). */
static PetscErrorCode Reparametrize(StringMethod *sm, PetscReal *s)
{
  PetscInt n = sm->n, c = sm->climber;

  PetscFunctionBeginUser;
  if (c < 0) PetscCall(PathReparametrize(&sm->pm, sm->interp, n, sm->phi, sm->work, s));
  else {
    PetscCall(PathReparametrize(&sm->pm, sm->interp, c + 1, sm->phi, sm->work, s));
    PetscCall(PathReparametrize(&sm->pm, sm->interp, n - c, sm->phi + c, sm->work, s));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The saddle estimate from the energies the steps started from, at the arc lengths of that
 * string (sm->s before it is updated): the climbing image's own energy once there is one. */
static PetscErrorCode Saddle(StringMethod *sm)
{
  PetscInt   n = sm->n;
  PetscReal *a;

  PetscFunctionBeginUser;
  sm->highest = 0;
  for (PetscInt i = 1; i < n; i++)
    if (sm->E[i] > sm->E[sm->highest]) sm->highest = i;
  if (sm->climber >= 0) {
    sm->E_saddle = sm->E[sm->climber], sm->a_saddle = sm->s[sm->climber] / sm->s[n - 1];
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  PetscCall(PetscMalloc1(n, &a));
  for (PetscInt i = 0; i < n; i++) a[i] = sm->s[i] / sm->s[n - 1];
  PetscCall(PathSplineMax(n, a, sm->E, &sm->a_saddle, &sm->E_saddle));
  PetscCall(PetscFree(a));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* A step that gave a non-finite energy or residual stops every rank with one message (group 0's):
 * the re-placement would otherwise fail on a meaningless string. buf: E, res of every image. */
static PetscErrorCode CheckFinite(StringMethod *sm, const PetscReal *buf)
{
  PetscInt bad = -1;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < sm->n && bad < 0; i++)
    if (PetscIsInfOrNanReal(buf[i]) || PetscIsInfOrNanReal(buf[sm->n + i])) bad = i;
  if (bad < 0) PetscFunctionReturn(PETSC_SUCCESS);
  if (sm->group) PetscFunctionReturn(PETSC_ERR_NOT_CONVERGED); /* the same stop, told once */
  char dt[32];
  snprintf(dt, sizeof dt, "%g", (double)sm->dt); /* PETSc writes %g of 40 as "40." */
  SETERRQ(sm->pm.comm, PETSC_ERR_NOT_CONVERGED, "image %" PetscInt_FMT " became NaN or Inf (dt = %s too large?); the last good string is the run's checkpoint.h5", bad, dt);
}

PetscErrorCode StringIterate(StringMethod *sm)
{
  PetscInt   n = sm->n;
  PetscReal *buf, dmax = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscCalloc1(5 * n, &buf)); /* E, res, mu gathered; disp gathered; the scratch arc lengths */
  /* the upwind correction reads every image's step, so every group keeps the string before them */
  if (sm->upwind)
    for (PetscInt i = 1; i < n - 1; i++) PetscCall(VecCopy(sm->phi[i], sm->work[i - 1]));
  PetscCall(StepImages(sm, buf));
  PetscCall(StringShare(sm));
  PetscCall(StringGather(sm, 3, buf));
  PetscCall(CheckFinite(sm, buf));
  if (sm->upwind) PetscCall(UpwindSteps(sm, buf, buf + 2 * n));
  PetscCall(Reparametrize(sm, buf + 4 * n));
  for (PetscInt i = sm->lo; i < sm->hi; i++) {
    PetscReal d2;
    PetscCall(VecWAXPY(sm->tau, -1.0, sm->old[i - sm->lo], sm->phi[i]));
    PetscCall(sm->pm.inner(sm->pm.ctx, sm->tau, sm->tau, &d2));
    buf[3 * n + i] = PetscSqrtReal(d2);
  }
  PetscCall(StringGather(sm, 1, buf + 3 * n));
  sm->res_max = 0;
  for (PetscInt i = 0; i < n; i++) {
    sm->E[i] = buf[i], sm->res[i] = buf[n + i], sm->disp[i] = buf[3 * n + i];
    if (ModeOf(sm, i) != STRING_MEASURE) sm->res_max = PetscMax(sm->res_max, sm->res[i]);
    dmax = PetscMax(dmax, sm->disp[i]);
  }
  sm->ends_measured = sm->fix_ends;
  PetscCall(Saddle(sm));
  PetscCall(PathArcLength(&sm->pm, n, sm->phi, sm->tau, sm->s));
  sm->length = sm->s[n - 1];
  sm->motion   = dmax / (sm->dt * sm->length);
  sm->measured = PETSC_TRUE;
  PetscCall(PetscFree(buf));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StringStartClimbing(StringMethod *sm)
{
  PetscInt c = 1;

  PetscFunctionBeginUser;
  for (PetscInt i = 2; i < sm->n - 1; i++)
    if (sm->E[i] > sm->E[c]) c = i;
  sm->climber = c;
  PetscFunctionReturn(PETSC_SUCCESS);
}
