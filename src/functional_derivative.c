/* dE_B/dphi = k 3/(2 sqrt 2) eps [Lap Psi_B - Psi_B (3 phi^2 - 1 + 2 sqrt 2 eps m phi)],
 * dE_G/dphi = -k_G 105/(2 sqrt 2) eps^3 det H (r-z: H_thth = phi_r / r), and
 * dA/dphi = 3/(2 sqrt 2) eps [phi (phi^2 - 1) / eps^2 - Lap phi], in code units (k = 1/(8 pi)). */
#include "functional_derivative.h"

PetscErrorCode DerivativesCreate(EnergyModel *em, Derivatives *dv)
{
  PetscFunctionBeginUser;
  PetscCall(DMCreateGlobalVector(em->grid->da, &dv->muE));
  PetscCall(VecDuplicate(dv->muE, &dv->gA));
  for (int i = 0; i < 3; i++) PetscCall(VecDuplicate(dv->muE, &dv->work[i]));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DerivativesDestroy(Derivatives *dv)
{
  PetscFunctionBeginUser;
  PetscCall(VecDestroy(&dv->muE));
  PetscCall(VecDestroy(&dv->gA));
  for (int i = 0; i < 3; i++) PetscCall(VecDestroy(&dv->work[i]));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ModelInner(EnergyModel *em, Vec a, Vec b, PetscReal *ab)
{
  Grid              *g = em->grid;
  const PetscScalar *x, *y;
  PetscReal          loc = 0, wz = g->dim == 3 ? g->h[1] * g->h[2] : g->h[1];

  PetscFunctionBeginUser;
  PetscCall(VecGetArrayRead(a, &x));
  PetscCall(VecGetArrayRead(b, &y));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++) {
      PetscInt o = g->xm[0] * (j + g->xm[1] * k);
      for (PetscInt i = 0; i < g->xm[0]; i++) loc += em->wr[i] * x[o + i] * y[o + i];
    }
  PetscCall(VecRestoreArrayRead(a, &x));
  PetscCall(VecRestoreArrayRead(b, &y));
  PetscCallMPI(MPI_Allreduce(&loc, ab, 1, MPIU_REAL, MPIU_SUM, g->comm));
  *ab *= wz * em->symfactor;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Pointwise: Psi_B into psi, the Gaussian derivative (without k_G) into gG, dA/dphi into gA. */
static PetscErrorCode PointTerms(EnergyModel *em, Vec phi, Vec psi, Vec gG, Vec gA)
{
  Grid              *g = em->grid;
  const PetscScalar *f, *g0, *h00, *h11, *h22 = NULL, *h01, *h02 = NULL, *h12 = NULL;
  PetscScalar       *ps, *gg, *ga;
  const PetscReal    cA = 3 / (2 * PETSC_SQRT2), sm = PETSC_SQRT2 * em->m, cG = 105 / (2 * PETSC_SQRT2) / (8 * PETSC_PI);

  PetscFunctionBeginUser;
  PetscCall(VecGetArrayRead(phi, &f));
  PetscCall(VecGetArrayRead(em->d1[0], &g0));
  PetscCall(VecGetArrayRead(em->d2[0], &h00));
  PetscCall(VecGetArrayRead(em->d2[1], &h11));
  PetscCall(VecGetArrayRead(em->mixed[0], &h01));
  if (g->dim == 3) {
    PetscCall(VecGetArrayRead(em->d2[2], &h22));
    PetscCall(VecGetArrayRead(em->mixed[1], &h02));
    PetscCall(VecGetArrayRead(em->mixed[2], &h12));
  }
  PetscCall(VecGetArray(psi, &ps));
  PetscCall(VecGetArray(gG, &gg));
  PetscCall(VecGetArray(gA, &ga));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscInt  n = i + g->xm[0] * (j + g->xm[1] * k);
        PetscReal p = f[n], lap, detH;
        if (g->axisymmetric) {
          PetscReal pr = g0[n] / g->x[0][i];
          lap          = h00[n] + pr + h11[n];
          detH         = pr * (h00[n] * h11[n] - h01[n] * h01[n]);
        } else {
          PetscReal xx = h00[n], yy = h11[n], zz = h22[n], xy = h01[n], xz = h02[n], yz = h12[n];
          lap          = xx + yy + zz;
          detH         = xx * (yy * zz - yz * yz) - xy * (xy * zz - yz * xz) + xz * (xy * yz - yy * xz);
        }
        ps[n] = lap - (p * p - 1) * (p + sm);
        gg[n] = -cG * detH;
        ga[n] = cA * (p * (p * p - 1) - lap);
      }
  PetscCall(VecRestoreArray(psi, &ps));
  PetscCall(VecRestoreArray(gG, &gg));
  PetscCall(VecRestoreArray(gA, &ga));
  PetscCall(VecRestoreArrayRead(phi, &f));
  PetscCall(VecRestoreArrayRead(em->d1[0], &g0));
  PetscCall(VecRestoreArrayRead(em->d2[0], &h00));
  PetscCall(VecRestoreArrayRead(em->d2[1], &h11));
  PetscCall(VecRestoreArrayRead(em->mixed[0], &h01));
  if (g->dim == 3) {
    PetscCall(VecRestoreArrayRead(em->d2[2], &h22));
    PetscCall(VecRestoreArrayRead(em->mixed[1], &h02));
    PetscCall(VecRestoreArrayRead(em->mixed[2], &h12));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The Laplacian of an even field as the energy takes it: sum of D2, plus D1_r / r in r-z. */
static PetscErrorCode Laplacian(EnergyModel *em, Vec u, Vec lap, Vec tmp)
{
  Grid          *g = em->grid;
  const PetscInt even[3] = {1, 1, 1};

  PetscFunctionBeginUser;
  PetscCall(DiffSetInput(em->diff, u, even));
  PetscCall(DiffCompute(em->diff, 0, 2, lap));
  for (PetscInt d = 1; d < g->dim; d++) {
    PetscCall(DiffCompute(em->diff, d, 2, tmp));
    PetscCall(VecAXPY(lap, 1.0, tmp));
  }
  if (g->axisymmetric) {
    PetscScalar *l;
    const PetscScalar *t;
    PetscCall(DiffCompute(em->diff, 0, 1, tmp));
    PetscCall(VecGetArray(lap, &l));
    PetscCall(VecGetArrayRead(tmp, &t));
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) l[i + g->xm[0] * j] += t[i + g->xm[0] * j] / g->x[0][i];
    PetscCall(VecRestoreArray(lap, &l));
    PetscCall(VecRestoreArrayRead(tmp, &t));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DerivativesEvaluate(EnergyModel *em, Vec phi, Derivatives *dv, Energies *e)
{
  Vec                psi = dv->work[0], gG = dv->work[1], tmp = dv->work[2];
  const PetscReal    cB = MODEL_BENDING_C;
  PetscScalar       *mu;
  const PetscScalar *f, *ps;
  PetscInt           n;

  PetscFunctionBeginUser;
  PetscCall(EnergyEvaluate(em, phi, e)); /* leaves the derivatives of phi in em */
  PetscCall(PointTerms(em, phi, psi, gG, dv->gA));
  PetscCall(Laplacian(em, psi, dv->muE, tmp));
  PetscCall(VecGetLocalSize(phi, &n));
  PetscCall(VecGetArray(dv->muE, &mu));
  PetscCall(VecGetArrayRead(phi, &f));
  PetscCall(VecGetArrayRead(psi, &ps));
  for (PetscInt i = 0; i < n; i++) mu[i] = cB * (mu[i] - ps[i] * ModelWpp(f[i], em->m));
  PetscCall(VecRestoreArray(dv->muE, &mu));
  PetscCall(VecRestoreArrayRead(phi, &f));
  PetscCall(VecRestoreArrayRead(psi, &ps));
  if (em->kG != 0) PetscCall(VecAXPY(dv->muE, em->kG, gG));
  PetscFunctionReturn(PETSC_SUCCESS);
}
