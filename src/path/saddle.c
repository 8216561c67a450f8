/* Minimum-mode following to an index-1 saddle: refresh the unstable mode, climb along it. */
#include "path/saddle.h"
#include "analysis/index.h"

/* the refresh: at most this many LOBPCG steps, to this residual relative to |rho|. Its accuracy
 * matters while the pseudo-time step is small; the end is Newton's (exp-saddle's REPORT: 50 steps
 * cost a tenth of Davidson's refresh for the same Newton iterations) */
#define SADDLE_LOBPCG_ITS  50
#define SADDLE_LOBPCG_RTOL 1e-2
/* the converged saddle's mode: factored LOBPCG in chunks of this many steps, until a chunk moves
 * rho by less than SADDLE_REFINE_RTOL of it, at most SADDLE_REFINE_CHUNKS chunks */
#define SADDLE_REFINE_STEPS  25
#define SADDLE_REFINE_RTOL   1e-3
#define SADDLE_REFINE_CHUNKS 12

PetscErrorCode SaddleContextOptions(const StepOptions *so, PetscReal dt, StepOptions *o)
{
  PetscFunctionBeginUser;
  *o = *so;
  PetscCall(StepMethodFind(PETSC_COMM_SELF, "newton", &o->method));
  o->dt = dt, o->anderson = 0;
  o->newton.ser_both = PETSC_TRUE, o->newton.ser_power = 1;
  o->newton.dt_max   = PetscMax(o->newton.dt_max, dt);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode SaddleSearchCreate(Vec like, SaddleSearch *ss)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(ss, sizeof *ss));
  PetscCall(VecDuplicate(like, &ss->tau));
  PetscCall(VecDuplicate(like, &ss->old));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode SaddleSearchDestroy(SaddleSearch *ss)
{
  PetscFunctionBeginUser;
  PetscCall(VecDestroy(&ss->tau));
  PetscCall(VecDestroy(&ss->old));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode SaddleSearchStep(StepContext *ctx, Image *im, SaddleSearch *ss)
{
  HessianModeResult m;
  PetscReal         dot;

  PetscFunctionBeginUser;
  /* the lowest mode, not the one nearest the last: tracking a mode ended at the dumbbell */
  PetscCall(VecCopy(ss->tau, ss->old)); /* not the context's scratch: the refresh's set-up uses it */
  PetscCall(HessianModeLOBPCG(ctx, im, ss->tau, PETSC_FALSE, SADDLE_LOBPCG_ITS, SADDLE_LOBPCG_RTOL, 0, &m));
  PetscCall(ModelInner(ctx->em, ss->tau, ss->old, &dot));
  if (dot < 0) PetscCall(VecScale(ss->tau, -1));
  ss->rho = m.lambda, ss->residual = m.residual, ss->eig_its += m.its, ss->eig_s += m.wall;
  PetscCall(StepTake(ctx, im, &(StepAsk){.role = STEP_CLIMB, .tau = ss->tau, .rho = ss->rho}));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode SaddleModeRefine(StepContext *ctx, Image *im, SaddleSearch *ss)
{
  HessianModeResult m;
  PetscReal         last = ss->rho;

  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < SADDLE_REFINE_CHUNKS; k++) {
    PetscCall(HessianModeLOBPCG(ctx, im, ss->tau, PETSC_TRUE, SADDLE_REFINE_STEPS, 0, 0, &m));
    ss->rho = m.lambda, ss->residual = m.residual, ss->eig_its += m.its, ss->eig_s += m.wall;
    if (k && PetscAbsReal(m.lambda - last) <= SADDLE_REFINE_RTOL * PetscAbsReal(m.lambda)) break;
    last = m.lambda;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}
