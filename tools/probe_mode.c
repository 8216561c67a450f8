/* How fast the saddle search's mode refresh (HessianModeLOBPCG) converges at a saddle, under the
 * preconditioner -newton_pc names: from the saddle's own mode mixed with a smooth shape
 * perturbation carried by the membrane, in chunks of -chunk steps, printing rho and the residual.
 *   probe_mode SCENE-KEYS -probe saddle.h5 [-mix 1] [-chunk 25] [-its 1000] [-rtol 1e-3] */
#include "model/model.h"
#include "model/field_io.h"
#include "analysis/index.h"
#include "commands/keys.h"
#include "base/options.h"
#include <slepcsys.h>

/* v += a (1 - phi^2)^2 cos(3 pi r / L_r) cos(5 pi z / L_z), the part added unit in ModelInner's norm */
static PetscErrorCode Mix(EnergyModel *em, const Grid *g, Vec phi, PetscReal a, Vec v, Vec t)
{
  PetscScalar       *p;
  const PetscScalar *f;
  PetscReal          nn;

  PetscFunctionBeginUser;
  PetscCall(VecGetArray(t, &p));
  PetscCall(VecGetArrayRead(phi, &f));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscInt  n = i + g->xm[0] * (j + g->xm[1] * k);
        PetscReal b = 1 - f[n] * f[n];
        p[n]        = b * b * PetscCosReal(3 * PETSC_PI * g->x[0][i] / g->L[0]) * PetscCosReal(5 * PETSC_PI * g->x[1][j] / g->L[1]);
      }
  PetscCall(VecRestoreArrayRead(phi, &f));
  PetscCall(VecRestoreArray(t, &p));
  PetscCall(ModelInner(em, t, t, &nn));
  PetscCall(VecAXPY(v, a / PetscSqrtReal(nn), t));
  PetscFunctionReturn(PETSC_SUCCESS);
}

int main(int argc, char **argv)
{
  Scene       s;
  Model       m;
  StepOptions so;
  StepContext ctx;
  Image       im;
  Vec         mode, t;
  char        file[PETSC_MAX_PATH_LEN] = "";
  PetscReal   mix = 1, rtol = 1e-3;
  PetscInt    chunk = 25, its = 1000, done = 0;
  double      wall = 0;
  MPI_Comm    comm;

  PetscCall(SlepcInitialize(&argc, &argv, NULL, NULL));
  comm = PETSC_COMM_WORLD;
  OptionsSetTable(VesicleKeys, VesicleKeyCount, "string", NULL);
  PetscCall(PetscOptionsGetString(NULL, NULL, "-probe", file, sizeof file, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-mix", &mix, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-rtol", &rtol, NULL));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-chunk", &chunk, NULL));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-its", &its, NULL));
  PetscCheck(file[0], comm, PETSC_ERR_USER_INPUT, "-probe: expected a saddle.h5 with phi and mode");
  PetscCall(SceneFromOptions(comm, &s));
  PetscCall(ModelCreate(comm, &s, &m));
  PetscCall(StepOptionsFromOptions(comm, &so));
  PetscCall(StepContextCreate(&m.em, &so, "string", &ctx));
  PetscCall(ImageCreate(ctx.R, 0, &im));
  im.con.area = im.con.volume = PETSC_TRUE;
  PetscCall(VecDuplicate(im.phi, &mode));
  PetscCall(VecDuplicate(im.phi, &t));
  PetscCall(FieldRead(&m.g, file, "phi", im.phi));
  PetscCall(FieldRead(&m.g, file, "mode", mode));
  PetscCall(Mix(&m.em, &m.g, im.phi, mix, mode, t));
  PetscCall(PetscPrintf(comm, "probe_mode: %s, -newton_pc %s, start the mode + %g of a shape wave\n", file, NewtonPCNames[so.newton.pc], (double)mix));
  for (;;) {
    HessianModeResult r;
    PetscCall(HessianModeLOBPCG(&ctx, &im, mode, (PetscBool)(so.newton.pc == NEWTON_PC_FACTORED), chunk, rtol, 0, &r));
    done += r.its, wall += r.wall;
    PetscCall(PetscPrintf(comm, "  %5d steps  rho %+.6e  residual %.3e  %.1f s\n", (int)done, (double)r.lambda, (double)r.residual, wall));
    if (r.residual <= rtol * PetscAbsReal(r.lambda) || done >= its) break;
  }
  /* then the index's Davidson from that mode, as the string's -index runs it */
  IndexResult ix;
  PetscInt    k = 2;
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-index", &k, NULL));
  PetscCall(HessianIndexSolve(&ctx, &im, k, &(IndexSolveOptions){mode, INDEX_MARGIN, 1e-8, 2000, NULL, PETSC_FALSE}, &ix));
  PetscCall(PetscPrintf(comm, "  Davidson (%s): %d converged%s in %d iterations, %d products, %.1f s:", ix.method, (int)ix.nconv, ix.complete ? "" : " (incomplete)", (int)ix.its, (int)ix.applies, ix.wall));
  for (PetscInt i = 0; i < ix.nconv; i++) PetscCall(PetscPrintf(comm, " %.4e (res %.1e)", (double)ix.lambda[i], (double)ix.residual[i]));
  PetscCall(PetscPrintf(comm, "\n"));
  if (ix.nconv) {
    PetscReal a, b, c;
    PetscCall(ModelInner(&m.em, mode, ix.modes[0], &a));
    PetscCall(ModelInner(&m.em, mode, mode, &b));
    PetscCall(ModelInner(&m.em, ix.modes[0], ix.modes[0], &c));
    PetscCall(PetscPrintf(comm, "  the refreshed mode against Davidson's lowest: cos %.8f\n", (double)(PetscAbsReal(a) / PetscSqrtReal(b * c))));
  }
  PetscCall(IndexResultDestroy(&ix));
  PetscCall(VecDestroy(&mode));
  PetscCall(VecDestroy(&t));
  PetscCall(ImageDestroy(&im));
  PetscCall(StepContextDestroy(&ctx));
  PetscCall(ModelDestroy(&m));
  PetscCall(SlepcFinalize());
  return 0;
}
