/* The flow steps: derivatives of phi^n, multiplier update, the constrained residual (normal to
 * the path's tangent, or reflected along it), its correction by K^{-1}, and for the projection
 * the multipliers that keep A and V on target. */
#include "step/flow.h"
#include "solve/linearized.h"

/* STEP_LINEARIZED's own: the operator (I + a L^2) with W'' frozen at each step's phi^n */
typedef struct {
  Linearized lin;
} Flow;

/* delta = K^{-1}(-dt M b), the solver work added to the image's count. */
static PetscErrorCode Correction(StepContext *ctx, Image *im, Vec b, Vec delta)
{
  Flow    *fl = (Flow *)ctx->data;
  PetscInt its;
  double   t0 = MPI_Wtime();

  PetscFunctionBeginUser;
  PetscCall(VecAXPBY(ctx->work, -ctx->opt.dt * ctx->opt.M, 0.0, b));
  if (fl->lin.ksp) PetscCall(LinearizedSolve(&fl->lin, ctx->work, delta, &its));
  else PetscCall(HelmholtzSolveP(&ctx->H, ctx->work, delta, &its));
  ctx->t_solve += MPI_Wtime() - t0;
  im->solves += its;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The projected step: the multipliers that put the constraints on target after it. With a
 * tangent, every direction the step moves along (the residual, the constraints' gradients) is
 * taken normal to it first; the Jacobian of the constraints still uses their full gradients,
 * since their change is what it predicts. */
static PetscErrorCode ProjectedStep(StepContext *ctx, Image *im, Vec tau)
{
  Constraints *c  = &im->con;
  Flow        *fl = (Flow *)ctx->data;
  PetscInt     slot[CON_SLOTS], m = ConstraintsOn(c, slot);

  PetscFunctionBeginUser;
  PetscCall(StepResidual(ctx, im, tau));
  PetscCall(Correction(ctx, im, ctx->R, ctx->delta));
  PetscCall(StepCorrections(ctx, c));
  for (PetscInt p = 0; p < m; p++) {
    Vec corr = ctx->corr[slot[p]];
    /* P^{-1} 1 = 1: zero-flux walls */
    if (slot[p] == CON_VOLUME && !fl->lin.ksp && !tau) PetscCall(VecSet(corr, -0.5 * ctx->opt.dt * ctx->opt.M));
    else {
      PetscCall(ConstraintsGradient(c, ctx->em, &ctx->dv, slot[p], ctx->normal));
      if (tau) PetscCall(StepNormal(ctx, tau, ctx->normal, ctx->normal));
      PetscCall(Correction(ctx, im, ctx->normal, corr));
    }
  }
  PetscCall(ConstraintsProject(c, ctx->em, &ctx->dv, im->phi, ctx->delta, ctx->corr, ctx->work, &im->miss));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Step(StepContext *ctx, Image *im, Vec tau)
{
  Flow     *fl      = (Flow *)ctx->data;
  PetscInt  slot[CON_SLOTS];
  PetscBool project = (PetscBool)(im->con.method == CONSTRAINT_PROJECTION && ConstraintsOn(&im->con, slot) > 0);

  PetscFunctionBeginUser;
  PetscCall(AndersonBegin(&im->acc, im->phi));
  PetscCall(StepEvaluate(ctx, im));
  ConstraintsUpdate(&im->con, &im->e);
  im->solves = 0, im->miss = 0;
  if (fl->lin.ksp) PetscCall(LinearizedPrepare(&fl->lin, im->phi));
  if (project) PetscCall(ProjectedStep(ctx, im, tau));
  /* the residual of phi^n with the current multipliers (after the projection found them) */
  im->Eaug = ConstraintsAugmentedEnergy(&im->con, &im->e);
  PetscCall(StepResidual(ctx, im, tau));
  if (!project) {
    PetscCall(Correction(ctx, im, ctx->R, ctx->delta));
    PetscCall(VecAXPY(im->phi, 1.0, ctx->delta));
  }
  PetscCall(AndersonMix(&im->acc, im->phi));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* NORMAL removes the residual's part along tau, CLIMB reflects it: the reflection is invertible,
 * so the climbing image's fixed point is a stationary point of the constrained energy, and
 * resnorm is then the norm of the whole constrained residual. */
static PetscErrorCode Take(StepContext *ctx, Image *im, const StepAsk *ask)
{
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  PetscCheck(ask->role != STEP_SPHERE, ctx->em->grid->comm, PETSC_ERR_SUP, "-step %s: a flow cannot hold an image on a sphere (a traced path's points need -step newton)", ctx->opt.method->name);
  ctx->along = ask->role == STEP_CLIMB ? 2 : 1;
  ierr       = Step(ctx, im, ask->role == STEP_FREE ? NULL : ask->tau);
  ctx->along = 1;
  PetscCall(ierr);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscReal Time(const StepContext *ctx)
{
  return ctx->opt.dt;
}

static PetscErrorCode CreateStabilized(StepContext *ctx)
{
  PetscFunctionBeginUser;
  PetscCall(PetscNew((Flow **)&ctx->data));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode CreateLinearized(StepContext *ctx)
{
  Flow            *fl;
  const StepOptions *o = &ctx->opt;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&fl));
  ctx->data = fl;
  PetscCall(LinearizedCreate(&ctx->H, ctx->em->m, o->beta * o->dt * o->M * MODEL_BENDING_C, o->ksp_rtol, ctx->R, &fl->lin));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Destroy(StepContext *ctx)
{
  Flow *fl = (Flow *)ctx->data;

  PetscFunctionBeginUser;
  PetscCall(LinearizedDestroy(&fl->lin));
  PetscCall(PetscFree(ctx->data));
  PetscFunctionReturn(PETSC_SUCCESS);
}

const StepMethod StepStabilized = {.name = "stabilized", .time_history = PETSC_TRUE, .create = CreateStabilized, .destroy = Destroy, .take = Take, .time = Time};
const StepMethod StepLinearized = {.name = "linearized", .time_history = PETSC_TRUE, .create = CreateLinearized, .destroy = Destroy, .take = Take, .time = Time};
