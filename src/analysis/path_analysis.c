/* The analysis of a path after its last iteration: every image's neck (cheap: one pass of
 * derivatives and a gather) and, where the fields are written, its force field. */
#include "analysis/path_analysis.h"
#include <math.h>

PetscErrorCode PathAnalyse(StepContext *ctx, const Scene *s, PetscInt n, Image *im, PetscBool forces, PetscInt saddle, ProteinUnits u, PathAnalysis *pa)
{
  Grid      *g = ctx->em->grid;
  PetscReal *E, *rn;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(pa, sizeof *pa));
  pa->n = n;
  PetscCall(PetscCalloc4(n, &pa->neck, n, &pa->fmax, n, &pa->gamma, n, &pa->dp));
  PetscCall(ForceFieldCreate(g, s, &pa->ff));
  if (forces) PetscCall(PetscCalloc2(n, &pa->f, n, &pa->fn));
  if (forces && pa->ff.fw) PetscCall(PetscCalloc1(n, &pa->fw));
  pa->EGneck_max = (PetscReal)NAN;
  for (PetscInt i = 0; i < n; i++) {
    if (forces) {
      PetscCall(ForceFieldCompute(ctx, &im[i], &pa->ff));
      PetscCall(VecDuplicate(pa->ff.f, &pa->f[i]));
      PetscCall(VecDuplicate(pa->ff.fn, &pa->fn[i]));
      PetscCall(VecCopy(pa->ff.f, pa->f[i]));
      PetscCall(VecCopy(pa->ff.fn, pa->fn[i]));
      if (pa->fw) PetscCall(VecDuplicate(pa->ff.fw, &pa->fw[i]));
      if (pa->fw) PetscCall(VecCopy(pa->ff.fw, pa->fw[i]));
      pa->fmax[i] = pa->ff.fmax, pa->gamma[i] = pa->ff.gamma, pa->dp[i] = pa->ff.dp;
    } else {
      PetscCall(EnergyGaussianDensity(ctx->em, im[i].phi, pa->ff.dens));
      pa->fmax[i] = pa->gamma[i] = pa->dp[i] = (PetscReal)NAN;
    }
    PetscCall(NeckMeasure(ctx->em, s, im[i].phi, pa->ff.dens, &pa->neck[i]));
    if (pa->neck[i].found && !(pa->neck[i].EG <= pa->EGneck_max)) pa->EGneck_max = pa->neck[i].EG;
  }
  PetscCall(PetscMalloc2(n, &E, n, &rn));
  for (PetscInt i = 0; i < n; i++) E[i] = im[i].e.E, rn[i] = pa->neck[i].found ? pa->neck[i].r : (PetscReal)NAN;
  PetscCall(ProteinForceCurve(n, E, rn, saddle, u, &pa->pc));
  PetscCall(PetscFree2(E, rn));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode PathAnalysisDestroy(PathAnalysis *pa)
{
  PetscFunctionBeginUser;
  for (PetscInt i = 0; pa->f && i < pa->n; i++) {
    PetscCall(VecDestroy(&pa->f[i]));
    PetscCall(VecDestroy(&pa->fn[i]));
    if (pa->fw) PetscCall(VecDestroy(&pa->fw[i]));
  }
  PetscCall(PetscFree(pa->fw));
  if (pa->f) PetscCall(PetscFree2(pa->f, pa->fn));
  if (pa->neck) PetscCall(PetscFree4(pa->neck, pa->fmax, pa->gamma, pa->dp));
  PetscCall(ForceFieldDestroy(&pa->ff));
  PetscCall(ProteinCurveDestroy(&pa->pc));
  PetscFunctionReturn(PETSC_SUCCESS);
}
