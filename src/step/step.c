/* One relaxation step: derivatives of phi^n, multiplier update, the constrained residual, its
 * correction by K^{-1}, and for the projection the multipliers that keep A and V on target. */
#include "step/step.h"
#include "base/options.h"

const char *const StepKindNames[] = {"stabilized", "linearized", "newton", NULL};

#define USER_CHECK(cond, ...) PetscCheck(cond, comm, PETSC_ERR_USER_INPUT, __VA_ARGS__)

static PetscErrorCode ReadStepOptions(MPI_Comm comm, PetscBool newton, StepOptions *o)
{
  PetscInt    idx;
  PetscMPIInt size;
  /* auto: one rank needs no multigrid, the cosine-transform solve is exact and 12-17x faster */
  const char *const solvers[] = {"auto", "pfmg", "smg", "jacobi", "fft", NULL};

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(o, sizeof *o));
  PetscCall(OptGetChoice(comm, "-step", StepKindNames, STEP_LINEARIZED, &idx, NULL));
  o->kind = (StepKind)idx;
  USER_CHECK(newton || o->kind != STEP_NEWTON, "-step: newton is for relax and string only; expected linearized or stabilized");
  /* measured over the validation scenes (tools/report/README.md): the linearized step needs the
   * fewest solves per unit time at dt 80 without raising E_aug; the stabilized one is stable to
   * about 1.6 */
  /* newton: the first pseudo-time step, grown by the residual's fall (newton.h); 1e4 took 9
   * iterations on the R = 10 capsule, 80 took 26 */
  PetscCall(OptGetReal(comm, "-dt", o->kind == STEP_STABILIZED ? 1.0 : o->kind == STEP_LINEARIZED ? 80.0 : 1e4, &o->dt, NULL));
  USER_CHECK(o->dt > 0, "-dt: expected a positive time step, got %g", (double)o->dt);
  PetscCall(OptGetReal(comm, "-mobility", 1.0, &o->M, NULL));
  USER_CHECK(o->M > 0, "-mobility: expected a positive mobility, got %g", (double)o->M);
  PetscCall(OptGetReal(comm, "-beta", 1.5, &o->beta, NULL));
  USER_CHECK(o->beta > 0, "-beta: expected a positive stabilization (9/8 or more is stable), got %g", (double)o->beta);
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(OptGetChoice(comm, "-solver", solvers, 0, &idx, NULL));
  o->solver = idx ? (HelmholtzSolver)(idx - 1) : size == 1 ? SOLVER_FFT : SOLVER_PFMG;
  PetscCall(OptGetReal(comm, "-solver_tol", 1e-4, &o->solver_tol, NULL));
  USER_CHECK(o->solver_tol > 0 && o->solver_tol < 1, "-solver_tol: expected a relative tolerance in (0, 1), got %g", (double)o->solver_tol);
  PetscCall(OptGetReal(comm, "-ksp_step_rtol", 1e-3, &o->ksp_rtol, NULL));
  USER_CHECK(o->ksp_rtol > 0 && o->ksp_rtol < 1, "-ksp_step_rtol: expected a relative tolerance in (0, 1), got %g", (double)o->ksp_rtol);
  PetscCall(OptGetInt(comm, "-anderson", 0, &o->anderson, NULL));
  USER_CHECK(o->anderson >= 0 && o->anderson <= 20, "-anderson: expected a mixing depth from 0 (off) to 20, got %d", (int)o->anderson);
  USER_CHECK(o->kind != STEP_NEWTON || o->anderson == 0, "-anderson: not with -step newton (its iterates are Newton's)");
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepOptionsFromOptions(MPI_Comm comm, StepOptions *o)
{
  PetscFunctionBeginUser;
  PetscCall(ReadStepOptions(comm, PETSC_FALSE, o));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepOptionsFromOptionsNewton(MPI_Comm comm, StepOptions *o)
{
  PetscFunctionBeginUser;
  PetscCall(ReadStepOptions(comm, PETSC_TRUE, o));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepContextCreate(EnergyModel *em, const StepOptions *o, StepContext *ctx)
{
  PetscReal a = o->beta * o->dt * o->M * MODEL_BENDING_C;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(ctx, sizeof *ctx));
  ctx->opt = *o, ctx->em = em, ctx->along = 1;
  PetscCall(DerivativesCreate(em, &ctx->dv));
  PetscCall(VecDuplicate(ctx->dv.muE, &ctx->R));
  PetscCall(VecDuplicate(ctx->dv.muE, &ctx->delta));
  PetscCall(VecDuplicate(ctx->dv.muE, &ctx->deltaA));
  PetscCall(VecDuplicate(ctx->dv.muE, &ctx->deltaV));
  PetscCall(VecDuplicate(ctx->dv.muE, &ctx->work));
  PetscCall(VecDuplicate(ctx->dv.muE, &ctx->normal));
  PetscCall(HelmholtzCreate(em->grid, PetscSqrtReal(a), o->solver, o->solver_tol, 200, &ctx->H));
  if (o->kind == STEP_LINEARIZED) PetscCall(LinearizedCreate(&ctx->H, em->m, a, o->ksp_rtol, ctx->R, &ctx->lin));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepContextDestroy(StepContext *ctx)
{
  PetscFunctionBeginUser;
  PetscCall(LinearizedDestroy(&ctx->lin));
  PetscCall(DerivativesDestroy(&ctx->dv));
  PetscCall(VecDestroy(&ctx->R));
  PetscCall(VecDestroy(&ctx->delta));
  PetscCall(VecDestroy(&ctx->deltaA));
  PetscCall(VecDestroy(&ctx->deltaV));
  PetscCall(VecDestroy(&ctx->work));
  PetscCall(VecDestroy(&ctx->normal));
  PetscCall(HelmholtzDestroy(&ctx->H));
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

/* out = v - f <v, tau> tau (out may be v): with f = 1 the part of v L2-normal to the unit tangent
 * tau, with f = 2 v reflected in the plane normal to tau (a climbing image). */
static PetscErrorCode Normal(StepContext *ctx, Vec tau, Vec v, Vec out)
{
  PetscReal a;

  PetscFunctionBeginUser;
  PetscCall(ModelInner(ctx->em, v, tau, &a));
  if (out != v) PetscCall(VecCopy(v, out));
  PetscCall(VecAXPY(out, -ctx->along * a, tau));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* ctx->R = the constrained residual with the current multipliers (its part normal to tau when
 * there is one), and its norm. */
static PetscErrorCode Residual(StepContext *ctx, Image *im, Vec tau)
{
  PetscReal rr;

  PetscFunctionBeginUser;
  PetscCall(ConstraintsResidual(&im->con, &im->e, &ctx->dv, ctx->R));
  if (tau) PetscCall(Normal(ctx, tau, ctx->R, ctx->R));
  PetscCall(ModelInner(ctx->em, ctx->R, ctx->R, &rr));
  im->resnorm = PetscSqrtReal(rr);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepMeasure(StepContext *ctx, Image *im)
{
  PetscFunctionBeginUser;
  PetscCall(StepEvaluate(ctx, im));
  PetscCall(Residual(ctx, im, NULL));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* delta = K^{-1}(-dt M b), the solver work added to the image's count. */
static PetscErrorCode Correction(StepContext *ctx, Image *im, Vec b, Vec delta)
{
  PetscInt its;
  double   t0 = MPI_Wtime();

  PetscFunctionBeginUser;
  PetscCall(VecAXPBY(ctx->work, -ctx->opt.dt * ctx->opt.M, 0.0, b));
  if (ctx->opt.kind == STEP_LINEARIZED) PetscCall(LinearizedSolve(&ctx->lin, ctx->work, delta, &its));
  else PetscCall(HelmholtzSolveP(&ctx->H, ctx->work, delta, &its));
  ctx->t_solve += MPI_Wtime() - t0;
  im->solves += its;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The projected step: the multipliers that put A and V on target after it. With a tangent, every
 * direction the step moves along (the residual, dA/dphi, dV/dphi) is taken normal to it first;
 * the Jacobian of A and V still uses the full dA/dphi, since A's change is what it predicts. */
static PetscErrorCode ProjectedStep(StepContext *ctx, Image *im, Vec tau)
{
  Constraints *c = &im->con;

  PetscFunctionBeginUser;
  PetscCall(Residual(ctx, im, tau));
  PetscCall(Correction(ctx, im, ctx->R, ctx->delta));
  if (c->area && tau) PetscCall(Normal(ctx, tau, ctx->dv.gA, ctx->normal));
  if (c->area) PetscCall(Correction(ctx, im, tau ? ctx->normal : ctx->dv.gA, ctx->deltaA));
  if (c->volume && ctx->opt.kind == STEP_STABILIZED && !tau) PetscCall(VecSet(ctx->deltaV, -0.5 * ctx->opt.dt * ctx->opt.M)); /* P^{-1} 1 = 1: zero-flux walls */
  else if (c->volume) {
    PetscCall(VecSet(ctx->R, 0.5));
    if (tau) PetscCall(Normal(ctx, tau, ctx->R, ctx->R));
    PetscCall(Correction(ctx, im, ctx->R, ctx->deltaV));
  }
  PetscCall(ConstraintsProject(c, ctx->em, &ctx->dv, im->phi, ctx->delta, ctx->deltaA, ctx->deltaV, ctx->work, &im->miss));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Step(StepContext *ctx, Image *im, Vec tau)
{
  PetscBool project = (PetscBool)(im->con.method == CONSTRAINT_PROJECTION && (im->con.area || im->con.volume));

  PetscFunctionBeginUser;
  PetscCheck(ctx->opt.kind != STEP_NEWTON, ctx->em->grid->comm, PETSC_ERR_ARG_WRONGSTATE, "a Newton iteration is NewtonTake's, not a step of the gradient flow");
  PetscCall(AndersonBegin(&im->acc, im->phi));
  PetscCall(StepEvaluate(ctx, im));
  ConstraintsUpdate(&im->con, &im->e);
  im->solves = 0, im->miss = 0;
  if (ctx->opt.kind == STEP_LINEARIZED) PetscCall(LinearizedPrepare(&ctx->lin, im->phi));
  if (project) PetscCall(ProjectedStep(ctx, im, tau));
  /* the residual of phi^n with the current multipliers (after the projection found them) */
  im->Eaug = ConstraintsAugmentedEnergy(&im->con, &im->e);
  PetscCall(Residual(ctx, im, tau));
  if (!project) {
    PetscCall(Correction(ctx, im, ctx->R, ctx->delta));
    PetscCall(VecAXPY(im->phi, 1.0, ctx->delta));
  }
  PetscCall(AndersonMix(&im->acc, im->phi));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepTake(StepContext *ctx, Image *im)
{
  PetscFunctionBeginUser;
  PetscCall(Step(ctx, im, NULL));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepTakeNormal(StepContext *ctx, Image *im, Vec tau)
{
  PetscFunctionBeginUser;
  ctx->along = 1;
  PetscCall(Step(ctx, im, tau));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepTakeClimbing(StepContext *ctx, Image *im, Vec tau)
{
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  ctx->along = 2;
  ierr       = Step(ctx, im, tau);
  ctx->along = 1;
  PetscCall(ierr);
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
  PetscCall(Normal(ctx, tau, v, out));
  ctx->along = along;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepConstrainedGradient(StepContext *ctx, Image *im, Vec tau, Vec out, PetscReal mult[2], PetscReal *g)
{
  const Constraints *c = &im->con;
  Vec                r = out ? out : ctx->R, a = ctx->normal, v = ctx->work;
  PetscReal          G[2][2] = {{0, 0}, {0, 0}}, b[2] = {0, 0}, x[2] = {0, 0}, rr, det;

  PetscFunctionBeginUser;
  PetscCall(StepEvaluate(ctx, im));
  PetscCall(Project(ctx, tau, ctx->dv.muE, r));
  PetscCall(Project(ctx, tau, ctx->dv.gA, a));
  PetscCall(VecSet(v, 0.5));
  PetscCall(Project(ctx, tau, v, v));
  /* the multipliers that minimise the projected residual: least squares over the directions on */
  Vec      d[2] = {a, v};
  PetscInt on[2] = {c->area, c->volume}, k[2], m = 0;
  for (PetscInt j = 0; j < 2; j++)
    if (on[j]) k[m++] = j;
  for (PetscInt p = 0; p < m; p++) {
    PetscCall(ModelInner(ctx->em, d[k[p]], r, &b[p]));
    for (PetscInt q = 0; q < m; q++) PetscCall(ModelInner(ctx->em, d[k[p]], d[k[q]], &G[p][q]));
  }
  if (m == 1) x[0] = b[0] / G[0][0];
  if (m == 2) {
    det  = G[0][0] * G[1][1] - G[0][1] * G[1][0];
    x[0] = (b[0] * G[1][1] - b[1] * G[0][1]) / det;
    x[1] = (G[0][0] * b[1] - G[1][0] * b[0]) / det;
  }
  mult[0] = mult[1] = 0;
  for (PetscInt p = 0; p < m; p++) {
    PetscCall(VecAXPY(r, -x[p], d[k[p]]));
    mult[k[p]] = -x[p]; /* R = dE/dphi + gamma dA/dphi + dp dV/dphi */
  }
  PetscCall(ModelInner(ctx->em, r, r, &rr));
  *g = PetscSqrtReal(rr);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StepNormalGradient(StepContext *ctx, Image *im, Vec tau, PetscReal *g)
{
  PetscReal mult[2];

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
