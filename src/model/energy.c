/* The energy model: E_B = k 3/(4 sqrt 2) eps int Psi_B^2, E_G = k_G 35/(16 sqrt 2) eps^3 int Psi_G,
 * A and V of the paper, integrated with the midpoint rule (2 pi r weight in r-z) or with its
 * end correction in r, and scaled to the whole vesicle when symmetry planes are declared. */
#include "model/energy.h"

/* Midpoint weights along r, times 2 pi; "corrected" adds the h^2/24 (F'(L) - F'(0)) end terms of
 * the Euler-Maclaurin expansion of int r g dr, with g(0) and g(L) extrapolated from the first and
 * last two cells by the evenness of the mirrored integrand: g(0) = (9 g_0 - g_1) / 8. */
static PetscErrorCode RadialWeights(Grid *g, Quadrature q, PetscReal **wr)
{
  PetscReal h = g->h[0], c = h * h / 24;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(g->xm[0], wr));
  for (PetscInt i = 0; i < g->xm[0]; i++) {
    PetscInt  gi = g->xs[0] + i, N = g->N[0];
    PetscReal w  = g->axisymmetric ? h * g->x[0][i] : h;
    if (g->axisymmetric && q == QUAD_CORRECTED) {
      if (gi == 0) w -= c * 9.0 / 8;
      if (gi == 1) w += c / 8;
      if (gi == N - 1) w += c * 9.0 / 8;
      if (gi == N - 2) w -= c / 8;
    }
    (*wr)[i] = g->axisymmetric ? 2 * PETSC_PI * w : w;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode EnergyModelCreate(Grid *g, Diff *D, const Scene *s, EnergyModel *em)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(em, sizeof *em));
  em->grid       = g;
  em->diff       = D;
  em->kG         = s->kG;
  em->m          = s->m;
  em->symfactor  = SceneSymmetryFactor(s);
  em->quadrature = s->quadrature;
  PetscCall(RadialWeights(g, s->quadrature, &em->wr));
  PetscCall(WallFieldCreate(s, g, &em->walls));
  PetscCall(KGFieldCreate(s, g, D, &em->kf));
  for (PetscInt d = 0; d < g->dim; d++) {
    PetscCall(DMCreateGlobalVector(g->da, &em->d1[d]));
    PetscCall(VecDuplicate(em->d1[d], &em->d2[d]));
    PetscCall(VecDuplicate(em->d1[d], &em->mixed[d]));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode EnergyModelDestroy(EnergyModel *em)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(em->wr));
  PetscCall(WallFieldDestroy(&em->walls));
  PetscCall(KGFieldDestroy(&em->kf));
  for (PetscInt d = 0; d < 3; d++) {
    PetscCall(VecDestroy(&em->d1[d]));
    PetscCall(VecDestroy(&em->d2[d]));
    PetscCall(VecDestroy(&em->mixed[d]));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* phi_d, phi_dd and the mixed derivatives as D1 along one direction of D1 along another. */
static PetscErrorCode ComputeDerivatives(EnergyModel *em, Vec phi)
{
  PetscFunctionBeginUser;
  PetscCall(DiffAllDerivatives(em->diff, em->grid->dim, phi, em->d1, em->d2, em->mixed));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode EnergyDerivatives(EnergyModel *em, Vec u)
{
  PetscFunctionBeginUser;
  PetscCall(ComputeDerivatives(em, u));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscReal ReducedVolume(PetscReal A, PetscReal V)
{
  return A > 0 ? 6 * PetscSqrtReal(PETSC_PI) * V / PetscPowReal(A, 1.5) : 0;
}

/* The arrays of phi and its derivatives that the integrands read, for one pass over the cells. */
typedef struct {
  const PetscScalar *f, *g0, *g1, *g2, *h00, *h11, *h22, *h01, *h02, *h12;
} Arrays;

static PetscErrorCode ArraysGet(EnergyModel *em, Vec phi, Arrays *a)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(a, sizeof *a));
  PetscCall(VecGetArrayRead(phi, &a->f));
  PetscCall(VecGetArrayRead(em->d1[0], &a->g0));
  PetscCall(VecGetArrayRead(em->d1[1], &a->g1));
  PetscCall(VecGetArrayRead(em->d2[0], &a->h00));
  PetscCall(VecGetArrayRead(em->d2[1], &a->h11));
  PetscCall(VecGetArrayRead(em->mixed[0], &a->h01));
  if (em->grid->dim == 3) {
    PetscCall(VecGetArrayRead(em->d1[2], &a->g2));
    PetscCall(VecGetArrayRead(em->d2[2], &a->h22));
    PetscCall(VecGetArrayRead(em->mixed[1], &a->h02));
    PetscCall(VecGetArrayRead(em->mixed[2], &a->h12));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode ArraysRestore(EnergyModel *em, Vec phi, Arrays *a)
{
  PetscFunctionBeginUser;
  PetscCall(VecRestoreArrayRead(phi, &a->f));
  PetscCall(VecRestoreArrayRead(em->d1[0], &a->g0));
  PetscCall(VecRestoreArrayRead(em->d1[1], &a->g1));
  PetscCall(VecRestoreArrayRead(em->d2[0], &a->h00));
  PetscCall(VecRestoreArrayRead(em->d2[1], &a->h11));
  PetscCall(VecRestoreArrayRead(em->mixed[0], &a->h01));
  if (em->grid->dim == 3) {
    PetscCall(VecRestoreArrayRead(em->d1[2], &a->g2));
    PetscCall(VecRestoreArrayRead(em->d2[2], &a->h22));
    PetscCall(VecRestoreArrayRead(em->mixed[1], &a->h02));
    PetscCall(VecRestoreArrayRead(em->mixed[2], &a->h12));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* m[d] += u x_d at the owned cell (i, j, k): the first moments (r-z: along z only, the radial
 * moment of a ring being 0; 3D: x, y, z). */
static inline void FirstMoments(const Grid *g, PetscInt i, PetscInt j, PetscInt k, PetscReal u, PetscReal m[3])
{
  if (g->dim == 3) m[0] += u * g->x[0][i], m[2] += u * g->x[2][k];
  m[1] += u * g->x[1][j];
}

/* Psi_G = 2 g^T adj(H) g, the Laplacian and |grad phi|^2 at cell n (r_i: its radius in r-z). */
static inline void PointTerms(const Arrays *a, PetscBool axi, PetscReal r_i, PetscInt n, PetscReal *lap, PetscReal *psiG, PetscReal *grad2)
{
  if (axi) {
    PetscReal g0 = a->g0[n], g1 = a->g1[n], pr = g0 / r_i;
    *lap   = a->h00[n] + pr + a->h11[n];
    *psiG  = 2 * pr * (a->h11[n] * g0 * g0 - 2 * a->h01[n] * g0 * g1 + a->h00[n] * g1 * g1);
    *grad2 = g0 * g0 + g1 * g1;
  } else {
    PetscReal xx = a->h00[n], yy = a->h11[n], zz = a->h22[n], xy = a->h01[n], xz = a->h02[n], yz = a->h12[n];
    PetscReal gx = a->g0[n], gy = a->g1[n], gz = a->g2[n];
    PetscReal axx = yy * zz - yz * yz, ayy = xx * zz - xz * xz, azz = xx * yy - xy * xy;
    PetscReal axy = xz * yz - xy * zz, axz = xy * yz - xz * yy, ayz = xy * xz - xx * yz;
    *lap   = xx + yy + zz;
    *psiG  = 2 * (axx * gx * gx + ayy * gy * gy + azz * gz * gz + 2 * (axy * gx * gy + axz * gx * gz + ayz * gy * gz));
    *grad2 = gx * gx + gy * gy + gz * gz;
  }
}

PetscErrorCode EnergyEvaluate(EnergyModel *em, Vec phi, Energies *e)
{
  Grid           *g = em->grid;
  Arrays          a;
  PetscReal       loc[10] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0}, tot[10];
  const PetscScalar *wh = NULL, *wg = NULL, *kg = NULL; /* the walls' profiles and k_G's field, in the same pass */
  const PetscReal cA = 3 / (4 * PETSC_SQRT2), sm = PETSC_SQRT2 * em->m;
  PetscBool       axi = g->axisymmetric;

  PetscFunctionBeginUser;
  PetscCall(ComputeDerivatives(em, phi));
  PetscCall(ArraysGet(em, phi, &a));
  if (em->walls.h) {
    PetscCall(VecGetArrayRead(em->walls.h, &wh));
    PetscCall(VecGetArrayRead(em->walls.g, &wg));
  }
  if (em->kf.k) PetscCall(VecGetArrayRead(em->kf.k, &kg));
  PetscReal wz = g->dim == 3 ? g->h[1] * g->h[2] : g->h[1];
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscInt  n = i + g->xm[0] * (j + g->xm[1] * k);
        PetscReal p = a.f[n], lap, psiG, grad2, W = em->wr[i] * wz;
        PointTerms(&a, axi, g->x[0][i], n, &lap, &psiG, &grad2);
        PetscReal psiB = lap - (p * p - 1) * (p + sm);
        loc[0] += W * psiB * psiB;
        loc[1] += W * psiG;
        if (kg) loc[9] += W * kg[n] * psiG;
        loc[2] += W * (0.5 * (1 - p * p) * (1 - p * p) + grad2);
        loc[3] += W * 0.5 * (1 + p);
        FirstMoments(g, i, j, k, W * 0.5 * (1 + p), &loc[6]);
        if (wh) {
          PetscReal area;
          loc[4] += W * WallEnergyDensity(&em->walls, wh[n], wg[n], p, &area);
          loc[5] += W * area;
        }
      }
  if (em->walls.h) {
    PetscCall(VecRestoreArrayRead(em->walls.h, &wh));
    PetscCall(VecRestoreArrayRead(em->walls.g, &wg));
  }
  if (kg) PetscCall(VecRestoreArrayRead(em->kf.k, &kg));
  PetscCall(ArraysRestore(em, phi, &a));
  PetscCallMPI(MPI_Allreduce(loc, tot, 10, MPIU_REAL, MPIU_SUM, g->comm));
  const PetscReal unit = 8 * PETSC_PI; /* energies in 8 pi k, k = 1 */
  e->EB     = em->symfactor * cA * tot[0] / unit;
  e->EGunit = em->symfactor * MODEL_GAUSS_C * tot[1];
  e->EG     = em->kf.k ? em->symfactor * MODEL_GAUSS_C * tot[9] : em->kG * e->EGunit;
  e->EW       = em->symfactor * tot[4];
  e->Acontact = em->symfactor * tot[5];
  e->E        = e->EB + e->EG + e->EW;
  e->A      = em->symfactor * cA * tot[2];
  e->V      = em->symfactor * tot[3];
  e->v      = ReducedVolume(e->A, e->V);
  for (PetscInt d = 0; d < 3; d++) e->X[d] = em->symfactor * tot[6 + d];
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode EnergyGaussianDensity(EnergyModel *em, Vec phi, Vec dens)
{
  Grid        *g = em->grid;
  Arrays       a;
  PetscScalar *d;

  PetscFunctionBeginUser;
  PetscCall(ComputeDerivatives(em, phi));
  PetscCall(ArraysGet(em, phi, &a));
  PetscCall(VecGetArray(dens, &d));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscInt  n = i + g->xm[0] * (j + g->xm[1] * k);
        PetscReal lap, psiG, grad2;
        PointTerms(&a, g->axisymmetric, g->x[0][i], n, &lap, &psiG, &grad2);
        d[n] = MODEL_GAUSS_C * psiG;
      }
  PetscCall(VecRestoreArray(dens, &d));
  PetscCall(ArraysRestore(em, phi, &a));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode EnergyAreaVolume(EnergyModel *em, Vec phi, PetscReal *A, PetscReal *V, PetscReal X[3])
{
  Grid              *g = em->grid;
  const PetscInt     even[3] = {1, 1, 1};
  const PetscScalar *f, *gd[3] = {NULL, NULL, NULL};
  PetscReal          loc[5] = {0, 0, 0, 0, 0}, tot[5], wz = g->dim == 3 ? g->h[1] * g->h[2] : g->h[1];
  PetscInt           nsum = X ? 5 : 2;

  PetscFunctionBeginUser;
  PetscCall(DiffSetInput(em->diff, phi, even));
  for (PetscInt d = 0; d < g->dim; d++) PetscCall(DiffCompute(em->diff, d, 1, em->d1[d]));
  PetscCall(VecGetArrayRead(phi, &f));
  for (PetscInt d = 0; d < g->dim; d++) PetscCall(VecGetArrayRead(em->d1[d], &gd[d]));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscInt  n = i + g->xm[0] * (j + g->xm[1] * k);
        PetscReal p = f[n], g2 = 0, W = em->wr[i] * wz;
        for (PetscInt d = 0; d < g->dim; d++) g2 += gd[d][n] * gd[d][n];
        loc[0] += W * (0.5 * (1 - p * p) * (1 - p * p) + g2);
        loc[1] += W * 0.5 * (1 + p);
        if (X) FirstMoments(g, i, j, k, W * 0.5 * (1 + p), &loc[2]);
      }
  for (PetscInt d = 0; d < g->dim; d++) PetscCall(VecRestoreArrayRead(em->d1[d], &gd[d]));
  PetscCall(VecRestoreArrayRead(phi, &f));
  PetscCallMPI(MPI_Allreduce(loc, tot, nsum, MPIU_REAL, MPIU_SUM, g->comm));
  *A = em->symfactor * 3 / (4 * PETSC_SQRT2) * tot[0];
  *V = em->symfactor * tot[1];
  for (PetscInt d = 0; X && d < 3; d++) X[d] = em->symfactor * tot[2 + d];
  PetscFunctionReturn(PETSC_SUCCESS);
}
