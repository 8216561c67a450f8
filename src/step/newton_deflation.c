/* -newton_deflate: the shape-mode coarse space of the Newton preconditioner (newton_deflation.h). */
#include "step/newton_deflation.h"

/* modes whose weighted norm is below this fraction of the largest lie off the interface: they
 * would only add near-zero columns to E */
#define DEFLATION_MIN_NORM 1e-3

/* The coarse grid along direction d: n intervals of spacing L/n ~ H, nodes 0..n. */
static PetscInt Intervals(const Grid *g, PetscInt d, PetscReal H)
{
  PetscInt n = (PetscInt)PetscFloorReal(g->L[d] / H + 0.5);
  return d < g->dim ? PetscMax(n, 1) : 0;
}

/* The (up to 8) coarse nodes of cell (i, j, k) and their hat weights; returns how many. */
static PetscInt CellNodes(const Grid *g, const PetscInt n[3], PetscInt i, PetscInt j, PetscInt k, PetscInt node[8], PetscReal wt[8])
{
  PetscInt  a[3] = {0, 0, 0}, idx[3] = {i, j, k}, m = 0;
  PetscReal t[3] = {0, 0, 0};

  for (PetscInt d = 0; d < g->dim; d++) {
    PetscReal s = g->x[d][idx[d]] / (g->L[d] / n[d]);
    a[d]        = PetscMin((PetscInt)PetscFloorReal(s), n[d] - 1);
    t[d]        = s - a[d];
  }
  for (PetscInt c = 0; c < (1 << g->dim); c++) {
    PetscInt  o[3] = {c & 1, (c >> 1) & 1, (c >> 2) & 1};
    PetscReal w    = 1;
    for (PetscInt d = 0; d < g->dim; d++) w *= o[d] ? t[d] : 1 - t[d];
    node[m] = (a[0] + o[0]) + (n[0] + 1) * ((a[1] + o[1]) + (n[1] + 1) * (a[2] + o[2]));
    wt[m++] = w;
  }
  return m;
}

/* Every node's weighted squared norm of (1 - phi^2) hat, summed over the ranks. */
static PetscErrorCode NodeNorms(const Grid *g, const PetscInt n[3], const PetscScalar *f, const PetscScalar *s, PetscInt nn, PetscReal *nrm)
{
  PetscInt  node[8];
  PetscReal wt[8];

  PetscFunctionBeginUser;
  PetscCall(PetscArrayzero(nrm, nn));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscInt  c = i + g->xm[0] * (j + g->xm[1] * k), m = CellNodes(g, n, i, j, k, node, wt);
        PetscReal b = (1 - f[c] * f[c]) * s[c];
        for (PetscInt q = 0; q < m; q++) nrm[node[q]] += b * b * wt[q] * wt[q];
      }
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, nrm, (PetscMPIInt)nn, MPIU_REAL, MPIU_SUM, g->comm));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The modes of the nodes marked in slot (slot[node] = its mode, or -1). */
static PetscErrorCode FillModes(const Grid *g, const PetscInt n[3], const PetscScalar *f, const PetscInt *slot, PetscInt k, Vec *modes)
{
  PetscScalar **a;
  PetscInt      node[8];
  PetscReal     wt[8];

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(k, &a));
  for (PetscInt q = 0; q < k; q++) {
    PetscCall(VecSet(modes[q], 0.0));
    PetscCall(VecGetArray(modes[q], &a[q]));
  }
  for (PetscInt kk = 0; kk < g->xm[2]; kk++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscInt c = i + g->xm[0] * (j + g->xm[1] * kk), m = CellNodes(g, n, i, j, kk, node, wt);
        for (PetscInt q = 0; q < m; q++)
          if (slot[node[q]] >= 0) a[slot[node[q]]][c] = (1 - f[c] * f[c]) * wt[q];
      }
  for (PetscInt q = 0; q < k; q++) PetscCall(VecRestoreArray(modes[q], &a[q]));
  PetscCall(PetscFree(a));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DeflationFieldModes(const Grid *g, PetscReal H, Vec phi, Vec sqw, PetscInt *k, Vec **modes)
{
  PetscInt           n[3], nn = 1, *slot;
  PetscReal         *nrm, big = 0;
  const PetscScalar *f, *s;

  PetscFunctionBeginUser;
  for (PetscInt d = 0; d < 3; d++) n[d] = Intervals(g, d, H), nn *= n[d] + 1;
  PetscCall(PetscMalloc2(nn, &nrm, nn, &slot));
  PetscCall(VecGetArrayRead(phi, &f));
  PetscCall(VecGetArrayRead(sqw, &s));
  PetscCall(NodeNorms(g, n, f, s, nn, nrm));
  for (PetscInt q = 0; q < nn; q++) big = PetscMax(big, nrm[q]);
  *k = 0;
  for (PetscInt q = 0; q < nn; q++) slot[q] = nrm[q] > DEFLATION_MIN_NORM * DEFLATION_MIN_NORM * big ? (*k)++ : -1;
  *modes = NULL;
  if (*k) PetscCall(VecDuplicateVecs(phi, *k, modes));
  if (*k) PetscCall(FillModes(g, n, f, slot, *k, *modes));
  PetscCall(VecRestoreArrayRead(sqw, &s));
  PetscCall(VecRestoreArrayRead(phi, &f));
  PetscCall(PetscFree2(nrm, slot));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DeflationReserve(Deflation *d, PetscInt k, Vec tmpl)
{
  PetscFunctionBeginUser;
  d->k = k;
  if (!d->t) PetscCall(VecDuplicate(tmpl, &d->t));
  if (k <= d->kmax) PetscFunctionReturn(PETSC_SUCCESS);
  if (d->kmax) {
    PetscCall(VecDestroyVecs(d->kmax, &d->Z));
    PetscCall(VecDestroyVecs(d->kmax, &d->Y));
    PetscCall(VecDestroyVecs(d->kmax, &d->AZ));
    PetscCall(PetscFree3(d->E, d->c, d->piv));
  }
  d->kmax = k;
  PetscCall(VecDuplicateVecs(tmpl, k, &d->Z));
  PetscCall(VecDuplicateVecs(tmpl, k, &d->Y));
  PetscCall(VecDuplicateVecs(tmpl, k, &d->AZ));
  PetscCall(PetscMalloc3(k * k, &d->E, k, &d->c, k, &d->piv));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* LU with partial pivoting of the column-major n x n a in place: a few hundred modes at most, so
 * a plain loop (and no LAPACK to link) does; the pivots go to piv. Returns the first zero pivot's
 * column + 1, or 0. */
static PetscInt Factor(PetscInt n, PetscScalar *a, PetscInt *piv)
{
  for (PetscInt j = 0; j < n; j++) {
    PetscInt p = j;
    for (PetscInt i = j + 1; i < n; i++)
      if (PetscAbsScalar(a[i + n * j]) > PetscAbsScalar(a[p + n * j])) p = i;
    piv[j] = p;
    if (a[p + n * j] == 0) return j + 1;
    for (PetscInt c = 0; c < n; c++) {
      PetscScalar t = a[j + n * c];
      a[j + n * c] = a[p + n * c], a[p + n * c] = t;
    }
    for (PetscInt i = j + 1; i < n; i++) a[i + n * j] /= a[j + n * j];
    for (PetscInt c = j + 1; c < n; c++)
      for (PetscInt i = j + 1; i < n; i++) a[i + n * c] -= a[i + n * j] * a[j + n * c];
  }
  return 0;
}

/* b = A^{-1} b with Factor's LU */
static void Solve(PetscInt n, const PetscScalar *a, const PetscInt *piv, PetscScalar *b)
{
  for (PetscInt j = 0; j < n; j++) {
    PetscScalar t = b[j];
    b[j] = b[piv[j]], b[piv[j]] = t;
    for (PetscInt i = j + 1; i < n; i++) b[i] -= a[i + n * j] * b[j];
  }
  for (PetscInt j = n - 1; j >= 0; j--) {
    b[j] /= a[j + n * j];
    for (PetscInt i = 0; i < j; i++) b[i] -= a[i + n * j] * b[j];
  }
}

PetscErrorCode DeflationFactor(Deflation *d)
{
  PetscInt zero;

  PetscFunctionBeginUser;
  if (!d->k) PetscFunctionReturn(PETSC_SUCCESS);
  for (PetscInt j = 0; j < d->k; j++) PetscCall(VecMDot(d->AZ[j], d->k, d->Y, d->E + j * d->k)); /* column j: Y^T A z_j */
  zero = Factor(d->k, d->E, d->piv);
  PetscCheck(!zero, PETSC_COMM_SELF, PETSC_ERR_LIB, "newton: the coarse matrix of -newton_deflate is singular (zero pivot in column %d)", (int)zero);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DeflationPre(Deflation *d, Vec r)
{
  PetscFunctionBeginUser;
  PetscCall(VecCopy(r, d->t));
  if (!d->k) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(VecMDot(r, d->k, d->Y, d->c));
  Solve(d->k, d->E, d->piv, d->c);
  for (PetscInt q = 0; q < d->k; q++) d->c[q] = -d->c[q];
  PetscCall(VecMAXPY(d->t, d->k, d->c, d->AZ));
  for (PetscInt q = 0; q < d->k; q++) d->c[q] = -d->c[q];
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DeflationPost(Deflation *d, Vec y)
{
  PetscFunctionBeginUser;
  if (d->k) PetscCall(VecMAXPY(y, d->k, d->c, d->Z));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DeflationDestroy(Deflation *d)
{
  PetscFunctionBeginUser;
  if (d->kmax) {
    PetscCall(VecDestroyVecs(d->kmax, &d->Z));
    PetscCall(VecDestroyVecs(d->kmax, &d->Y));
    PetscCall(VecDestroyVecs(d->kmax, &d->AZ));
    PetscCall(PetscFree3(d->E, d->c, d->piv));
  }
  PetscCall(VecDestroy(&d->t));
  d->k = d->kmax = 0;
  PetscFunctionReturn(PETSC_SUCCESS);
}
