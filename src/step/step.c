/* The step interface: the method table and the one call per operation that dispatches to the
 * context's method; the step keys; and what every method shares: evaluating an image, its
 * constrained residual, the least-squares constrained gradient, the penalties' scales. */
#include "step/step.h"
#include "base/dense.h"
#include "step/flow.h"
#include "step/newton_method.h"
#include "step/newton.h"
#include "base/options.h"

/* The methods -step chooses from: adding one is its own file and one line here. */
static const StepMethod *const methods[] = {&StepStabilized, &StepLinearized, &StepNewton};

#define NMETHODS (sizeof methods / sizeof methods[0])
#define USER_CHECK(cond, ...) PetscCheck(cond, comm, PETSC_ERR_USER_INPUT, __VA_ARGS__)

const char *const StepRoleNames[] = {"free", "normal", "climb", "sphere", NULL};

const char *const *StepMethodNames(void)
{
  static const char *names[NMETHODS + 1];
  for (size_t i = 0; i < NMETHODS; i++) names[i] = methods[i]->name;
  names[NMETHODS] = NULL;
  return names;
}

PetscErrorCode StepMethodFind(MPI_Comm comm, const char *name, const StepMethod **m)
{
  PetscFunctionBeginUser;
  *m = NULL;
  for (size_t i = 0; i < NMETHODS; i++)
    if (!strcmp(methods[i]->name, name)) *m = methods[i];
  PetscCheck(*m, comm, PETSC_ERR_ARG_WRONG, "no step method '%s'", name);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepOptionsFromOptions(MPI_Comm comm, StepOptions *o)
{
  PetscInt idx;
  char     name[32];

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(o, sizeof *o));
  PetscCall(OptGetChoice(comm, "-step", &idx, NULL));
  o->method = methods[idx];
  PetscCall(PetscStrncpy(name, o->method->name, sizeof name));
  PetscCall(OptGetReal(comm, "-dt", &o->dt, NULL));
  USER_CHECK(o->dt > 0, "-dt: expected a positive time step, got %g", (double)o->dt);
  PetscCall(OptGetReal(comm, "-mobility", &o->M, NULL));
  USER_CHECK(o->M > 0, "-mobility: expected a positive mobility, got %g", (double)o->M);
  PetscCall(OptGetReal(comm, "-beta", &o->beta, NULL));
  USER_CHECK(o->beta > 0, "-beta: expected a positive stabilization (9/8 or more is stable), got %g", (double)o->beta);
  PetscCall(OptGetChoice(comm, "-solver", &idx, NULL));
  o->solver_auto = (PetscBool)(idx == 0);
  o->solver      = idx ? (HelmholtzSolver)(idx - 1) : SOLVER_PFMG;
  PetscCall(OptGetReal(comm, "-solver_tol", &o->solver_tol, NULL));
  USER_CHECK(o->solver_tol > 0 && o->solver_tol < 1, "-solver_tol: expected a relative tolerance in (0, 1), got %g", (double)o->solver_tol);
  PetscCall(OptGetReal(comm, "-ksp_step_rtol", &o->ksp_rtol, NULL));
  USER_CHECK(o->ksp_rtol > 0 && o->ksp_rtol < 1, "-ksp_step_rtol: expected a relative tolerance in (0, 1), got %g", (double)o->ksp_rtol);
  PetscCall(OptGetInt(comm, "-anderson", &o->anderson, NULL));
  USER_CHECK(o->anderson >= 0 && o->anderson <= 20, "-anderson: expected a mixing depth from 0 (off) to 20, got %d", (int)o->anderson);
  USER_CHECK(o->method->time_history || o->anderson == 0, "-anderson: not with -step %s (its iterates are no time history)", name);
  PetscCall(NewtonOptionsFromOptions(comm, o, &o->newton));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepCheckConstraints(MPI_Comm comm, const StepOptions *o, PetscBool projection)
{
  PetscFunctionBeginUser;
  USER_CHECK(!o->method->exact_multipliers || projection, "-constraint_method: -step %s solves for the exact multipliers; expected projection", o->method->name);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepContextCreate(EnergyModel *em, const StepOptions *o, const char *who, StepContext *ctx)
{
  PetscMPIInt size;
  PetscReal   a;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(ctx, sizeof *ctx));
  ctx->opt = *o, ctx->em = em, ctx->who = who, ctx->along = 1;
  /* one rank needs no multigrid: the cosine-transform solve is exact and 12-17x faster */
  PetscCallMPI(MPI_Comm_size(em->grid->comm, &size));
  if (o->solver_auto) ctx->opt.solver = size == 1 ? SOLVER_FFT : SOLVER_PFMG;
  a = o->beta * o->dt * o->M * MODEL_BENDING_C;
  PetscCall(DerivativesCreate(em, &ctx->dv));
  Vec *v[] = {&ctx->R, &ctx->delta, &ctx->corr[CON_AREA], &ctx->corr[CON_VOLUME], &ctx->work, &ctx->normal};
  for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) PetscCall(VecDuplicate(ctx->dv.muE, v[i]));
  PetscCall(HelmholtzCreate(em->grid, PetscSqrtReal(a), ctx->opt.solver, o->solver_tol, 200, &ctx->H));
  PetscCall(o->method->create(ctx));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepCorrections(StepContext *ctx, const Constraints *c)
{
  PetscFunctionBeginUser;
  for (PetscInt d = 0; d < 3; d++)
    if (c->centroid[d] && !ctx->corr[CON_CENTROID + d]) PetscCall(VecDuplicate(ctx->R, &ctx->corr[CON_CENTROID + d]));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepContextDestroy(StepContext *ctx)
{
  PetscFunctionBeginUser;
  if (ctx->opt.method && ctx->data) PetscCall(ctx->opt.method->destroy(ctx));
  PetscCall(DerivativesDestroy(&ctx->dv));
  Vec *v[] = {&ctx->R, &ctx->delta, &ctx->work, &ctx->normal};
  for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) PetscCall(VecDestroy(v[i]));
  for (PetscInt k = 0; k < CON_SLOTS; k++) PetscCall(VecDestroy(&ctx->corr[k]));
  PetscCall(HelmholtzDestroy(&ctx->H));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepPrepare(StepContext *ctx, const StepProgress *progress)
{
  PetscFunctionBeginUser;
  if (ctx->opt.method->prepare) PetscCall(ctx->opt.method->prepare(ctx, progress));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepTake(StepContext *ctx, Image *im, const StepAsk *ask)
{
  MPI_Comm comm = ctx->em->grid->comm;

  PetscFunctionBeginUser;
  PetscCheck(ask->role == STEP_FREE || ask->role == STEP_SPHERE || ask->tau, comm, PETSC_ERR_ARG_NULL, "a %s step needs the path's tangent", StepRoleNames[ask->role]);
  PetscCheck(ask->role != STEP_SPHERE || (ask->pivot && ask->radius > 0), comm, PETSC_ERR_ARG_NULL, "a sphere step needs its centre and a radius > 0");
  PetscCall(ctx->opt.method->take(ctx, im, ask));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscReal StepTime(const StepContext *ctx)
{
  return ctx->opt.method->time(ctx);
}

PetscBool StepTimeHistory(const StepContext *ctx)
{
  return (PetscBool)(ctx->opt.method->time_history && ctx->opt.anderson == 0);
}

PetscErrorCode StepAttrs(StepContext *ctx, StateAttrs *t)
{
  PetscFunctionBeginUser;
  if (ctx->opt.method->attrs) PetscCall(ctx->opt.method->attrs(ctx, t));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepImageAttrs(StepContext *ctx, Image *im, StateAttrs *t)
{
  PetscFunctionBeginUser;
  if (ctx->opt.method->image_attrs) PetscCall(ctx->opt.method->image_attrs(ctx, im, t));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepEvaluate(StepContext *ctx, Image *im)
{
  double t0 = MPI_Wtime();

  PetscFunctionBeginUser;
  PetscCall(DerivativesEvaluate(ctx->em, im->phi, &ctx->dv, &im->e));
  ctx->t_model += MPI_Wtime() - t0;
  im->Eaug = ConstraintsAugmentedEnergy(&im->con, &im->e);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepNormal(StepContext *ctx, Vec tau, Vec v, Vec out)
{
  PetscReal a;

  PetscFunctionBeginUser;
  PetscCall(ModelInner(ctx->em, v, tau, &a));
  if (out != v) PetscCall(VecCopy(v, out));
  PetscCall(VecAXPY(out, -ctx->along * a, tau));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepMeasureAsk(StepContext *ctx, Image *im, const StepAsk *ask, PetscReal cons[STEP_ROWS])
{
  PetscFunctionBeginUser;
  if (ctx->opt.method->measure) {
    PetscCall(ctx->opt.method->measure(ctx, im, ask, cons));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  PetscCheck(ask->role == STEP_FREE, ctx->em->grid->comm, PETSC_ERR_SUP, "-step %s measures a free image only, not a %s one", ctx->opt.method->name, StepRoleNames[ask->role]);
  PetscCall(StepMeasure(ctx, im));
  PetscInt slot[CON_SLOTS], m = ConstraintsOn(&im->con, slot);
  for (PetscInt k = 0; k < STEP_ROWS; k++) cons[k] = 0;
  for (PetscInt p = 0; p < m; p++) cons[slot[p]] = ConstraintsRelative(&im->con, &im->e, slot[p]);
  im->mu = 0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepResidual(StepContext *ctx, Image *im, Vec tau)
{
  PetscReal rr;

  PetscFunctionBeginUser;
  PetscCall(ConstraintsResidual(&im->con, ctx->em, &im->e, &ctx->dv, ctx->R));
  if (tau) PetscCall(StepNormal(ctx, tau, ctx->R, ctx->R));
  PetscCall(ModelInner(ctx->em, ctx->R, ctx->R, &rr));
  im->resnorm = PetscSqrtReal(rr);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepMeasure(StepContext *ctx, Image *im)
{
  PetscFunctionBeginUser;
  PetscCall(StepEvaluate(ctx, im));
  PetscCall(StepResidual(ctx, im, NULL));
  PetscFunctionReturn(PETSC_SUCCESS);
}
/* Q v with Q = I - tau tau^T (Q v = v without a tangent), into out. */
static PetscErrorCode Project(StepContext *ctx, Vec tau, Vec v, Vec out)
{
  PetscReal along = ctx->along;

  PetscFunctionBeginUser;
  if (!tau) {
    if (out != v) PetscCall(VecCopy(v, out));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  ctx->along = 1;
  PetscCall(StepNormal(ctx, tau, v, out));
  ctx->along = along;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepConstrainedGradient(StepContext *ctx, Image *im, Vec tau, Vec out, PetscReal mult[CON_SLOTS], PetscReal *g)
{
  const Constraints *c = &im->con;
  Vec                r = out ? out : ctx->R, d[CON_SLOTS];
  PetscInt           slot[CON_SLOTS], m = ConstraintsOn(c, slot);
  PetscReal          G[CON_SLOTS * CON_SLOTS], x[CON_SLOTS], rr;

  PetscFunctionBeginUser;
  PetscCall(StepEvaluate(ctx, im));
  PetscCall(Project(ctx, tau, ctx->dv.muE, r));
  PetscCall(StepCorrections(ctx, c)); /* their vectors as scratch: no step is under way */
  for (PetscInt p = 0; p < m; p++) {
    d[p] = ctx->corr[slot[p]];
    PetscCall(ConstraintsGradient(c, ctx->em, &ctx->dv, slot[p], d[p]));
    PetscCall(Project(ctx, tau, d[p], d[p]));
  }
  /* the multipliers that minimise the projected residual: least squares over the directions on */
  for (PetscInt p = 0; p < m; p++) {
    PetscCall(ModelInner(ctx->em, d[p], r, &x[p]));
    for (PetscInt q = 0; q < m; q++) PetscCall(ModelInner(ctx->em, d[p], d[q], &G[p * m + q]));
  }
  PetscCheck(DenseSolve(m, G, x), ctx->em->grid->comm, PETSC_ERR_NOT_CONVERGED, "the constraints' gradients are dependent (no membrane left?)");
  for (PetscInt k = 0; k < CON_SLOTS; k++) mult[k] = 0;
  for (PetscInt p = 0; p < m; p++) {
    PetscCall(VecAXPY(r, -x[p], d[p]));
    mult[slot[p]] = -x[p];
  }
  PetscCall(ModelInner(ctx->em, r, r, &rr));
  *g = PetscSqrtReal(rr);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepNormalGradient(StepContext *ctx, Image *im, Vec tau, PetscReal *g)
{
  PetscReal mult[CON_SLOTS];

  PetscFunctionBeginUser;
  PetscCall(StepConstrainedGradient(ctx, im, tau, NULL, mult, g));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepConstraintScale(StepContext *ctx, Image *im, PetscReal *sA, PetscReal *sV)
{
  PetscInt  its;
  PetscReal vol;

  PetscFunctionBeginUser;
  PetscCall(StepEvaluate(ctx, im));
  PetscCall(HelmholtzSolveP(&ctx->H, ctx->dv.gA, ctx->delta, &its));
  PetscCall(ModelInner(ctx->em, ctx->dv.gA, ctx->delta, sA));
  *sA *= ctx->opt.dt * ctx->opt.M;
  /* P^{-1} leaves constants alone (zero-flux walls), so <1/2, P^{-1} 1/2> = whole volume / 4 */
  PetscCall(VecSet(ctx->delta, 1.0));
  PetscCall(ModelInner(ctx->em, ctx->delta, ctx->delta, &vol));
  *sV = ctx->opt.dt * ctx->opt.M * vol / 4;
  PetscFunctionReturn(PETSC_SUCCESS);
}
