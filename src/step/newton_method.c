/* Newton as a step method: which solver serves which role, each image's pseudo-time state, and
 * the policy a path's images follow (the flow first, then Newton under a rising cap). */
#include "step/newton_method.h"
#include "step/newton.h"
#include "step/flow.h"

/* a path's step until Newton takes over: the linearized flow at this dt. A first path's images
 * are no steady profiles (interpolated interfaces, phi inside the spinodal), where the Jacobian
 * is indefinite and a Newton step throws an image off. */
#define FLOW_DT 50
/* the interior images' first cap, raised as the path's residual falls below where Newton took
 * over, up to -string_dt_max: far from the path a large step throws the images off; near it the
 * soft shape modes need one (tools/report/2026-12-17-string-newton.md) */
#define DT_FIRST 200

typedef struct {
  Newton       solver[4]; /* by role (StepRole): made on first use */
  StepContext  flow;      /* a path's steps until Newton takes over */
  PetscBool    path;      /* the steps are a path iteration's (StepPrepare with progress) */
  PetscBool    on;        /* the path's images go on by Newton (checkpointed) */
  StepProgress progress;
} NewtonMethod;

/* One image's state: what a checkpoint restores for an exact restart. */
typedef struct {
  NewtonState st;
  PetscReal   climb_res0; /* its residual when it began to climb (0: it has not) */
  PetscReal   res;        /* its residual at its last step, which the climbing cap reads */
} NewtonImage;

static PetscErrorCode FreeImage(void **state)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(*state));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode ImageState(StepContext *ctx, Image *im, NewtonImage **ni)
{
  NewtonMethod *m = (NewtonMethod *)ctx->data;

  PetscFunctionBeginUser;
  if (!im->state) {
    NewtonImage *s;
    PetscCall(ImageResetState(im));
    PetscCall(PetscNew(&s));
    s->st.dt      = m->path ? PetscMin(ctx->opt.dt, ctx->opt.newton.path_dt_max) : ctx->opt.dt;
    im->state      = s;
    im->state_free = FreeImage;
  }
  *ni = (NewtonImage *)im->state;
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Solver(StepContext *ctx, Image *im, StepRole role, Newton **nt)
{
  NewtonMethod *m = (NewtonMethod *)ctx->data;

  PetscFunctionBeginUser;
  *nt = &m->solver[role];
  if ((*nt)->snes) PetscFunctionReturn(PETSC_SUCCESS);
  if (role == STEP_NORMAL || role == STEP_SPHERE) PetscCall(NewtonCreateHyperplane(ctx, im, &ctx->opt.newton, *nt)); /* the third slot */
  else PetscCall(NewtonCreate(ctx, im, &ctx->opt.newton, *nt));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The interior images' cap: DT_FIRST times the fall of the path's largest residual below where
 * Newton took over (-string_newton_rtol of the first), up to -string_dt_max. */
static PetscReal InteriorCap(const StepContext *ctx)
{
  const NewtonMethod  *m = (const NewtonMethod *)ctx->data;
  const NewtonOptions *o = &ctx->opt.newton;
  PetscReal            on = o->path_rtol * m->progress.res0, r = m->progress.res;
  PetscReal            first = PetscMin(DT_FIRST, o->path_dt_max);

  return PetscMin(o->path_dt_max, first * (r > 0 && r < on ? on / r : 1));
}

/* Alone (progress NULL) each image's relaxation starts with a fresh free solver, and so does a
 * path's first iteration: the factored preconditioner's shift only rises within one solver. */
static PetscErrorCode Prepare(StepContext *ctx, const StepProgress *p)
{
  NewtonMethod *m = (NewtonMethod *)ctx->data;

  PetscFunctionBeginUser;
  if (!p || !m->path) PetscCall(NewtonDestroy(&m->solver[STEP_FREE]));
  m->path = (PetscBool)(p != NULL);
  if (!p) PetscFunctionReturn(PETSC_SUCCESS);
  m->progress = *p;
  if (!m->flow.em) {
    StepOptions fo = ctx->opt;
    fo.method = &StepLinearized, fo.dt = FLOW_DT, fo.anderson = 0;
    PetscCall(StepContextCreate(ctx->em, &fo, ctx->who, &m->flow));
  }
  if (!m->on && p->iteration > 0 && p->res <= ctx->opt.newton.path_rtol * p->res0) {
    m->on = PETSC_TRUE;
    /* every rank group switches at once: one line from the world's first rank */
    PetscCall(PetscFPrintf(PETSC_COMM_WORLD, stderr, "%s: iteration %d: the images go on by Newton (largest residual %.3e, %.2g of its first)\n", ctx->who, (int)p->iteration, (double)p->res, (double)(p->res / p->res0)));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode FlowTake(StepContext *ctx, Image *im, const StepAsk *ask)
{
  NewtonMethod *m = (NewtonMethod *)ctx->data;
  double        tm = m->flow.t_model, ts = m->flow.t_solve;

  PetscFunctionBeginUser;
  PetscCall(StepTake(&m->flow, im, ask));
  ctx->t_model += m->flow.t_model - tm, ctx->t_solve += m->flow.t_solve - ts;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The role's solver, bound to the image and to what the role needs. */
static PetscErrorCode Bind(StepContext *ctx, Image *im, const StepAsk *ask, Newton **nt)
{
  const NewtonMode modes[] = {NEWTON_FREE, NEWTON_HYPERPLANE, NEWTON_CLIMB, NEWTON_SPHERE};

  PetscFunctionBeginUser;
  PetscCall(Solver(ctx, im, ask->role, nt));
  (*nt)->im = im, (*nt)->mode = modes[ask->role], (*nt)->tau = ask->tau;
  (*nt)->climb_flip = ask->role == STEP_CLIMB ? 2 * PetscMax(ask->rho, 0) : 0;
  (*nt)->target     = ask->target;
  if (ask->role == STEP_SPHERE) (*nt)->pivot = ask->pivot, (*nt)->radius = ask->radius, (*nt)->tau = (*nt)->nsph;
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Take(StepContext *ctx, Image *im, const StepAsk *ask)
{
  NewtonMethod  *m      = (NewtonMethod *)ctx->data;
  PetscReal      dt_max = ctx->opt.newton.dt_max;
  StepRole       role   = ask->role;
  NewtonImage   *ni     = NULL;
  Newton        *nt;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  if (m->path && !m->on) {
    PetscCall(FlowTake(ctx, im, ask));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  PetscCall(ImageState(ctx, im, &ni));
  PetscCall(Bind(ctx, im, ask, &nt));
  if (m->path && role == STEP_NORMAL) {
    nt->opt.dt_max = PetscMin(dt_max, InteriorCap(ctx));
    ni->st.dt      = PetscMin(ni->st.dt, nt->opt.dt_max); /* a cap that fell binds at once */
  }
  if (m->path && role == STEP_CLIMB) {
    /* the climber's cap also grows as its own residual falls below where it began to climb:
     * uncapped, Newton lands on the stationary point nearest to it, which need not be the path's
     * saddle (input/fusion_small.opts: the climber fell below its neighbour) */
    if (ni->climb_res0 == 0) ni->climb_res0 = ni->res;
    nt->opt.dt_max = PetscMin(dt_max, InteriorCap(ctx) * PetscMax(1, ni->res > 0 ? ni->climb_res0 / ni->res : 1));
  }
  ierr    = NewtonTakeImage(nt, im, nt->mode, nt->tau, &ni->st);
  ni->res = im->resnorm, im->mu = nt->mu;
  PetscCall(ierr);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Measure(StepContext *ctx, Image *im, const StepAsk *ask, PetscReal cons[STEP_ROWS])
{
  Newton *nt;

  PetscFunctionBeginUser;
  PetscCall(Bind(ctx, im, ask, &nt));
  PetscCall(NewtonMeasure(nt, &im->resnorm, cons, &im->mu));
  im->e = nt->e, im->Eaug = ConstraintsAugmentedEnergy(&im->con, &im->e);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* A Newton iteration has no time step: a path's motion is per iteration once Newton is on. */
static PetscReal Time(const StepContext *ctx)
{
  const NewtonMethod *m = (const NewtonMethod *)ctx->data;
  return m->path && !m->on ? (PetscReal)FLOW_DT : 1;
}

static PetscErrorCode Attrs(StepContext *ctx, StateAttrs *t)
{
  NewtonMethod *m = (NewtonMethod *)ctx->data;

  PetscFunctionBeginUser;
  StateAttrsBool(t, "newton_on", &m->on);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode ImageAttrs(StepContext *ctx, Image *im, StateAttrs *t)
{
  NewtonImage *ni = NULL;

  PetscFunctionBeginUser;
  PetscCall(ImageState(ctx, im, &ni));
  StateAttrsReal(t, "newton_dt", &ni->st.dt);
  StateAttrsReal(t, "newton_fprev", &ni->st.fprev);
  StateAttrsReal(t, "newton_climb_res0", &ni->climb_res0);
  StateAttrsReal(t, "newton_res", &ni->res);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Create(StepContext *ctx)
{
  PetscFunctionBeginUser;
  PetscCall(PetscNew((NewtonMethod **)&ctx->data));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Destroy(StepContext *ctx)
{
  NewtonMethod *m = (NewtonMethod *)ctx->data;

  PetscFunctionBeginUser;
  for (int r = 0; r < 4; r++) PetscCall(NewtonDestroy(&m->solver[r]));
  if (m->flow.em) PetscCall(StepContextDestroy(&m->flow));
  PetscCall(PetscFree(ctx->data));
  PetscFunctionReturn(PETSC_SUCCESS);
}

const StepMethod StepNewton = {.name                = "newton",
                               .exact_multipliers   = PETSC_TRUE,
                               .failure_keeps_state = PETSC_TRUE,
                               .create              = Create,
                               .destroy             = Destroy,
                               .prepare             = Prepare,
                               .take                = Take,
                               .measure             = Measure,
                               .time                = Time,
                               .attrs               = Attrs,
                               .image_attrs         = ImageAttrs};
