/* f = -(dEbar/dphi) grad phi with the compact-FD gradient of phi: the virtual work of a
 * displacement dx of the isolines (dphi = -grad phi . dx) is dEbar = int f . dx dV, which the
 * tests check against finite differences of the energy of dilated and translated shapes. */
#include "analysis/forces.h"

PetscErrorCode ForceFieldCreate(Grid *g, const Scene *s, ForceField *ff)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(ff, sizeof *ff));
  PetscCall(DMDACreateCompatibleDMDA(g->da, 3, &ff->da3));
  PetscCall(DMCreateGlobalVector(ff->da3, &ff->f));
  if (s->walls.on) PetscCall(VecDuplicate(ff->f, &ff->fw));
  for (int d = 0; d < 3; d++) ff->symmetry[d] = s->symmetry[d];
  PetscCall(DMCreateGlobalVector(g->da, &ff->fn));
  PetscCall(VecDuplicate(ff->fn, &ff->R));
  PetscCall(VecDuplicate(ff->fn, &ff->dens));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ForceFieldDestroy(ForceField *ff)
{
  PetscFunctionBeginUser;
  PetscCall(VecDestroy(&ff->f));
  PetscCall(VecDestroy(&ff->fw));
  PetscCall(VecDestroy(&ff->fn));
  PetscCall(VecDestroy(&ff->R));
  PetscCall(VecDestroy(&ff->dens));
  PetscCall(DMDestroy(&ff->da3));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The walls' force (dE_W/dphi) grad phi, -dE_W/dx of a displacement of the isolines, with grad
 * phi in em->d1, and its integral; mu_W goes through ff->fn, which the caller overwrites next. */
static PetscErrorCode WallForce(EnergyModel *em, Vec phi, ForceField *ff)
{
  Grid              *g = em->grid;
  const PetscScalar *mw, *gd[3] = {NULL, NULL, NULL};
  PetscScalar       *fw;
  PetscReal          loc[3] = {0, 0, 0}, wz = g->dim == 3 ? g->h[1] * g->h[2] : g->h[1];

  PetscFunctionBeginUser;
  PetscCall(DerivativesWalls(em, phi, ff->fn));
  PetscCall(VecGetArrayRead(ff->fn, &mw));
  for (PetscInt d = 0; d < g->dim; d++) PetscCall(VecGetArrayRead(em->d1[d], &gd[d]));
  PetscCall(VecGetArray(ff->fw, &fw));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscInt n = i + g->xm[0] * (j + g->xm[1] * k);
        for (PetscInt d = 0; d < 3; d++) {
          fw[3 * n + d] = d < g->dim ? mw[n] * gd[d][n] : 0;
          loc[d] += em->wr[i] * wz * fw[3 * n + d];
        }
      }
  PetscCall(VecRestoreArray(ff->fw, &fw));
  for (PetscInt d = 0; d < g->dim; d++) PetscCall(VecRestoreArrayRead(em->d1[d], &gd[d]));
  PetscCall(VecRestoreArrayRead(ff->fn, &mw));
  PetscCallMPI(MPI_Allreduce(loc, ff->Fw, 3, MPIU_REAL, MPIU_SUM, g->comm));
  /* r-z: the radial force of a ring sums to 0; a symmetry plane cancels the force across it */
  for (PetscInt d = 0; d < 3; d++) ff->Fw[d] = (g->axisymmetric && d == 0) || ff->symmetry[d] ? 0 : ff->Fw[d] * em->symfactor;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ForceFieldCompute(StepContext *ctx, Image *im, ForceField *ff)
{
  EnergyModel       *em = ctx->em;
  Grid              *g  = em->grid;
  const PetscScalar *r, *gd[3] = {NULL, NULL, NULL};
  PetscScalar       *f, *fn;
  PetscReal          mult[CON_SLOTS], loc[2] = {0, 0}, tot[2], wz = g->dim == 3 ? g->h[1] * g->h[2] : g->h[1];

  PetscFunctionBeginUser;
  PetscCall(StepConstrainedGradient(ctx, im, NULL, ff->R, mult, &ff->resnorm));
  ff->gamma = mult[CON_AREA], ff->dp = mult[CON_VOLUME];
  for (PetscInt d = 0; d < 3; d++) ff->hold[d] = mult[CON_CENTROID + d];
  PetscCall(EnergyGaussianDensity(em, im->phi, ff->dens)); /* and grad phi in em->d1 */
  if (ff->fw) PetscCall(WallForce(em, im->phi, ff));
  PetscCall(VecGetArrayRead(ff->R, &r));
  for (PetscInt d = 0; d < g->dim; d++) PetscCall(VecGetArrayRead(em->d1[d], &gd[d]));
  PetscCall(VecGetArray(ff->f, &f));
  PetscCall(VecGetArray(ff->fn, &fn));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscInt  n = i + g->xm[0] * (j + g->xm[1] * k);
        PetscReal g2 = 0, f2 = 0;
        for (PetscInt d = 0; d < 3; d++) {
          f[3 * n + d] = d < g->dim ? -r[n] * gd[d][n] : 0;
          f2 += f[3 * n + d] * f[3 * n + d];
          if (d < g->dim) g2 += gd[d][n] * gd[d][n];
        }
        fn[n] = -r[n] * PetscSqrtReal(g2);
        loc[0] = PetscMax(loc[0], PetscSqrtReal(f2));
        loc[1] += em->wr[i] * wz * f2;
      }
  PetscCall(VecRestoreArray(ff->fn, &fn));
  PetscCall(VecRestoreArray(ff->f, &f));
  for (PetscInt d = 0; d < g->dim; d++) PetscCall(VecRestoreArrayRead(em->d1[d], &gd[d]));
  PetscCall(VecRestoreArrayRead(ff->R, &r));
  PetscCallMPI(MPI_Allreduce(&loc[0], &tot[0], 1, MPIU_REAL, MPIU_MAX, g->comm));
  PetscCallMPI(MPI_Allreduce(&loc[1], &tot[1], 1, MPIU_REAL, MPIU_SUM, g->comm));
  ff->fmax  = tot[0];
  ff->fnorm = PetscSqrtReal(tot[1] * em->symfactor);
  PetscFunctionReturn(PETSC_SUCCESS);
}
