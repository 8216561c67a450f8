/* The neck, read on rank 0 from the gathered field: the contour's radius r(z) on every row whose
 * axis cell is inside, the z-resolved Gaussian density e(z) = int 2 pi r psi_G dr, the narrowest
 * waist where e < 0 (k_G < 0: energy density > 0), and the chunk of rows around it where e stays
 * negative. Every wall is a mirror, so a waist on a wall row is a waist of the mirrored field. */
#include "analysis/neck.h"
#include <math.h>

typedef struct {
  PetscInt           N0, N1;
  PetscReal          h0, h1;
  const PetscScalar *phi, *g0, *g1;
  PetscReal         *r, *e; /* per row: contour radius (NAN: none), Gaussian density per unit z */
  PetscReal         *ek;    /* the same times k_G's field, or NULL (a constant) */
} Rows;

/* The first crossing of phi = 0 going out from the axis, if the axis cell is inside. */
static PetscReal ContourRadius(const Rows *w, PetscInt j)
{
  const PetscScalar *p = w->phi + j * w->N0;

  if (!(p[0] > 0)) return (PetscReal)NAN;
  for (PetscInt i = 0; i + 1 < w->N0; i++)
    if (p[i] > 0 && p[i + 1] <= 0) return (i + 0.5) * w->h0 + w->h0 * p[i] / (p[i] - p[i + 1]);
  return (PetscReal)NAN;
}

static PetscInt Mirror(PetscInt j, PetscInt n)
{
  return j < 0 ? -1 - j : j >= n ? 2 * n - 1 - j : j;
}

/* The row of the narrowest waist with negative Gaussian density, or -1. */
static PetscInt Waist(const Rows *w)
{
  PetscInt best = -1;

  for (PetscInt j = 0; j < w->N1; j++) {
    PetscReal r = w->r[j], rm = w->r[Mirror(j - 1, w->N1)], rp = w->r[Mirror(j + 1, w->N1)];
    if (!isfinite(r) || !isfinite(rm) || !isfinite(rp) || !(w->e[j] < 0)) continue;
    if (r <= rm && r <= rp && (best < 0 || r < w->r[best])) best = j;
  }
  return best;
}

/* Bilinear interpolation of the cell-centred v at (r, z), clamped to the cell centres. */
static PetscReal Bilinear(const Rows *w, const PetscScalar *v, PetscReal r, PetscReal z)
{
  PetscReal x = r / w->h0 - 0.5, y = z / w->h1 - 0.5;
  PetscInt  i = (PetscInt)PetscFloorReal(x), j = (PetscInt)PetscFloorReal(y);

  i = PetscMin(PetscMax(i, 0), w->N0 - 2), j = PetscMin(PetscMax(j, 0), w->N1 - 2);
  PetscReal a = PetscMin(PetscMax(x - i, 0), 1), b = PetscMin(PetscMax(y - j, 0), 1);
  const PetscScalar *v0 = v + j * w->N0, *v1 = v0 + w->N0;
  return (1 - b) * ((1 - a) * v0[i] + a * v0[i + 1]) + b * ((1 - a) * v1[i] + a * v1[i + 1]);
}

/* dr/ds = phi_z / |grad phi| where the contour crosses height Z (arclength s going up the
 * contour), NAN where there is no contour. By Meusnier, |dr/ds| = sqrt(1 - (r/R_n)^2) with R_n
 * the normal curvature radius along the parallel circle: the paper's sharp neck formula. */
static PetscReal Slope(const Rows *w, PetscReal Z)
{
  PetscReal y = Z / w->h1 - 0.5;
  PetscInt  j = PetscMin(PetscMax((PetscInt)PetscFloorReal(y), 0), w->N1 - 2);
  PetscReal b = PetscMin(PetscMax(y - j, 0), 1), r = (1 - b) * w->r[j] + b * w->r[j + 1];
  if (!isfinite(r)) return (PetscReal)NAN;
  PetscReal gr = Bilinear(w, w->g0, r, Z), gz = Bilinear(w, w->g1, r, Z);
  return gz / PetscSqrtReal(gr * gr + gz * gz);
}

static void Analyse(Rows *w, PetscReal kG, PetscBool plane, Neck *nk)
{
  PetscInt jc, lo, hi, N = w->N1;
  PetscReal h = w->h1, sum = 0;

  for (PetscInt j = 0; j < N; j++) w->r[j] = ContourRadius(w, j);
  nk->found = PETSC_FALSE;
  if ((jc = Waist(w)) < 0) return;
  for (lo = jc; lo > 0 && w->e[lo - 1] < 0; lo--) {}
  for (hi = jc; hi + 1 < N && w->e[hi + 1] < 0; hi++) {}
  for (PetscInt j = lo; j <= hi; j++) sum += (w->ek ? w->ek[j] : w->e[j]) * h;
  /* the waist's vertex: the parabola through the row and its (mirrored) neighbours */
  PetscReal ym = w->r[Mirror(jc - 1, N)], y0 = w->r[jc], yp = w->r[Mirror(jc + 1, N)], den = ym - 2 * y0 + yp, dz = 0;
  nk->r = y0;
  if (den > 0) dz = PetscMin(PetscMax(0.5 * h * (ym - yp) / den, -h), h), nk->r = y0 - (ym - yp) * (ym - yp) / (8 * den);
  nk->z = (jc + 0.5) * h + dz;
  PetscBool mirrored = (PetscBool)(lo == 0 && plane);
  nk->Z[1] = hi + 1 < N ? (hi + 0.5) * h + h * w->e[hi] / (w->e[hi] - w->e[hi + 1]) : N * h;
  nk->Z[0] = mirrored ? -nk->Z[1] : lo > 0 ? (lo + 0.5) * h - h * w->e[lo] / (w->e[lo] - w->e[lo - 1]) : 0;
  PetscReal top = Slope(w, nk->Z[1]), bottom = mirrored ? -top : Slope(w, nk->Z[0]);
  nk->EG      = (w->ek ? 1 : kG) * (mirrored ? 2 : 1) * sum;
  /* k_G int G dA = -2 pi k_G [dr/ds], in 8 pi k; a field of k_G has no such boundary form */
  nk->EGsharp = w->ek ? (PetscReal)NAN : -kG / 4 * (top - bottom);
  nk->found   = PETSC_TRUE;
}

/* v in natural order, all of it on rank 0 (a vector of length 0 elsewhere). */
static PetscErrorCode Gather(DM da, Vec v, Vec *nat, Vec *all, VecScatter *sc)
{
  PetscFunctionBeginUser;
  PetscCall(DMDACreateNaturalVector(da, nat));
  PetscCall(DMDAGlobalToNaturalBegin(da, v, INSERT_VALUES, *nat));
  PetscCall(DMDAGlobalToNaturalEnd(da, v, INSERT_VALUES, *nat));
  PetscCall(VecScatterCreateToZero(*nat, sc, all));
  PetscCall(VecScatterBegin(*sc, *nat, *all, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecScatterEnd(*sc, *nat, *all, INSERT_VALUES, SCATTER_FORWARD));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode NeckMeasure(EnergyModel *em, const Scene *s, Vec phi, Vec dens, Neck *nk)
{
  Grid       *g = em->grid;
  Vec         in[5], nat[5], all[5], wd, wk = NULL;
  VecScatter  sc[5];
  PetscMPIInt rank;
  PetscReal   res[7] = {0, 0, 0, 0, 0, 0, 0};

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(nk, sizeof *nk));
  if (!g->axisymmetric) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCallMPI(MPI_Comm_rank(g->comm, &rank));
  /* the density times the model's radial weights: its row sums are int 2 pi r psi dr */
  PetscCall(VecDuplicate(dens, &wd));
  if (em->kf.k) PetscCall(VecDuplicate(dens, &wk));
  {
    const PetscScalar *d, *k = NULL;
    PetscScalar       *o, *ok = NULL;
    PetscCall(VecGetArrayRead(dens, &d));
    PetscCall(VecGetArray(wd, &o));
    if (wk) PetscCall(VecGetArrayRead(em->kf.k, &k));
    if (wk) PetscCall(VecGetArray(wk, &ok));
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscInt n = i + g->xm[0] * j;
        o[n]       = em->wr[i] * d[n];
        if (wk) ok[n] = k[n] * o[n];
      }
    if (wk) PetscCall(VecRestoreArray(wk, &ok));
    if (wk) PetscCall(VecRestoreArrayRead(em->kf.k, &k));
    PetscCall(VecRestoreArray(wd, &o));
    PetscCall(VecRestoreArrayRead(dens, &d));
  }
  PetscInt nin = wk ? 5 : 4;
  in[0] = phi, in[1] = wd, in[2] = em->d1[0], in[3] = em->d1[1], in[4] = wk;
  for (int k = 0; k < nin; k++) PetscCall(Gather(g->da, in[k], &nat[k], &all[k], &sc[k]));
  if (!rank) {
    const PetscScalar *a[5];
    Rows               w = {g->N[0], g->N[1], g->h[0], g->h[1], NULL, NULL, NULL, NULL, NULL, NULL};
    Neck               loc = {PETSC_FALSE, 0, 0, {0, 0}, 0, 0};
    for (int k = 0; k < nin; k++) PetscCall(VecGetArrayRead(all[k], &a[k]));
    w.phi = a[0], w.g0 = a[2], w.g1 = a[3];
    PetscCall(PetscMalloc2(w.N1, &w.r, w.N1, &w.e));
    if (wk) PetscCall(PetscMalloc1(w.N1, &w.ek));
    for (PetscInt j = 0; j < w.N1; j++) {
      w.e[j] = 0;
      for (PetscInt i = 0; i < w.N0; i++) w.e[j] += a[1][j * w.N0 + i];
      if (!wk) continue;
      w.ek[j] = 0;
      for (PetscInt i = 0; i < w.N0; i++) w.ek[j] += a[4][j * w.N0 + i];
    }
    Analyse(&w, s->kG, s->symmetry[1], &loc);
    res[0] = loc.found, res[1] = loc.r, res[2] = loc.z, res[3] = loc.Z[0], res[4] = loc.Z[1], res[5] = loc.EG, res[6] = loc.EGsharp;
    PetscCall(PetscFree2(w.r, w.e));
    PetscCall(PetscFree(w.ek));
    for (int k = 0; k < nin; k++) PetscCall(VecRestoreArrayRead(all[k], &a[k]));
  }
  PetscCallMPI(MPI_Bcast(res, 7, MPIU_REAL, 0, g->comm));
  nk->found = (PetscBool)(res[0] != 0), nk->r = res[1], nk->z = res[2], nk->Z[0] = res[3], nk->Z[1] = res[4], nk->EG = res[5], nk->EGsharp = res[6];
  for (int k = 0; k < nin; k++) {
    PetscCall(VecScatterDestroy(&sc[k]));
    PetscCall(VecDestroy(&all[k]));
    PetscCall(VecDestroy(&nat[k]));
  }
  PetscCall(VecDestroy(&wd));
  PetscCall(VecDestroy(&wk));
  PetscFunctionReturn(PETSC_SUCCESS);
}
