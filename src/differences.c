/* Derivatives along grid lines. c4 solves the Pade systems (Lele 1992) with the mirror closure,
 * which makes it the compact scheme on the mirrored periodic extension; the distributed solve is
 * exact for any split (local Thomas + spikes + a reduced system over the line's ranks, gathered
 * with one Allgather), so results do not depend on the rank count beyond round-off. */
#include "differences.h"

typedef struct {
  PetscReal alpha, a;
} Pade;

static Pade SchemeCoeffs(FDScheme s, PetscInt order)
{
  Pade p = {0.0, 1.0}; /* e2: 3-point central */
  if (s == FD_C4) p = order == 1 ? (Pade){0.25, 1.5} : (Pade){0.1, 1.2};
  return p;
}

/* Thomas solve of tridiag(alpha, diag, alpha) for a unit-vector right-hand side (for spikes). */
static void ThomasVector(const LineSystem *S, PetscReal *x)
{
  for (PetscInt i = 0; i < S->n; i++) x[i] = (x[i] - (i ? S->alpha * x[i - 1] : 0)) * S->inv[i];
  for (PetscInt i = S->n - 2; i >= 0; i--) x[i] -= S->cp[i] * x[i + 1];
}

/* Dense inverse by Gauss-Jordan with partial pivoting; the reduced systems are 2P x 2P. */
static PetscErrorCode InvertDense(PetscInt n, PetscReal *A, PetscReal *Ainv)
{
  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < n * n; i++) Ainv[i] = 0;
  for (PetscInt i = 0; i < n; i++) Ainv[i * n + i] = 1;
  for (PetscInt c = 0; c < n; c++) {
    PetscInt piv = c;
    for (PetscInt r = c + 1; r < n; r++)
      if (PetscAbsReal(A[r * n + c]) > PetscAbsReal(A[piv * n + c])) piv = r;
    PetscCheck(A[piv * n + c] != 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "singular reduced tridiagonal system");
    for (PetscInt k = 0; k < n; k++) {
      PetscReal t = A[c * n + k];
      A[c * n + k] = A[piv * n + k], A[piv * n + k] = t;
      t = Ainv[c * n + k], Ainv[c * n + k] = Ainv[piv * n + k], Ainv[piv * n + k] = t;
    }
    PetscReal s = 1 / A[c * n + c];
    for (PetscInt k = 0; k < n; k++) A[c * n + k] *= s, Ainv[c * n + k] *= s;
    for (PetscInt r = 0; r < n; r++) {
      if (r == c || A[r * n + c] == 0) continue;
      PetscReal f = A[r * n + c];
      for (PetscInt k = 0; k < n; k++) A[r * n + k] -= f * A[c * n + k], Ainv[r * n + k] -= f * Ainv[c * n + k];
    }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode LineSystemSetUp(Grid *g, PetscInt d, PetscReal alpha, PetscInt pout, LineSystem *S)
{
  PetscInt  n = g->xm[d], P = g->P[d], p = g->coord[d], M = 2 * P;
  PetscBool lo = (PetscBool)(g->xs[d] == 0), hi = (PetscBool)(g->xs[d] + n == g->N[d]);
  PetscReal sp[4], *all, *R, *Rinv;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(S, sizeof *S));
  S->n = n, S->alpha = alpha, S->P = P;
  if (alpha == 0) PetscFunctionReturn(PETSC_SUCCESS); /* explicit scheme: nothing to solve */
  PetscCall(PetscCalloc1(n, &S->cp));
  PetscCall(PetscCalloc1(n, &S->inv));
  PetscCall(PetscCalloc1(n, &S->v));
  PetscCall(PetscCalloc1(n, &S->w));
  for (PetscInt i = 0; i < n; i++) {
    /* mirror closure: the output's ghost is pout times its image, which moves onto the diagonal */
    PetscReal diag = 1 + ((i == 0 && lo) || (i == n - 1 && hi) ? alpha * pout : 0);
    PetscReal den  = diag - (i ? alpha * S->cp[i - 1] : 0);
    S->inv[i]      = 1 / den;
    S->cp[i]       = alpha / den;
  }
  if (P == 1) PetscFunctionReturn(PETSC_SUCCESS);
  if (!hi) {
    S->v[n - 1] = alpha;
    ThomasVector(S, S->v);
  }
  if (!lo) {
    S->w[0] = alpha;
    ThomasVector(S, S->w);
  }
  sp[0] = S->v[0], sp[1] = S->v[n - 1], sp[2] = S->w[0], sp[3] = S->w[n - 1];
  PetscCall(PetscMalloc1(4 * P, &all));
  PetscCall(PetscCalloc1(M * M, &R));
  PetscCall(PetscMalloc1(M * M, &Rinv));
  PetscCall(PetscMalloc1(M, &S->rowR));
  PetscCall(PetscMalloc1(M, &S->rowL));
  PetscCallMPI(MPI_Allgather(sp, 4, MPIU_REAL, all, 4, MPIU_REAL, g->line[d]));
  /* unknowns (first_q, last_q) of every rank q: x_q = y_q - v_q first_{q+1} - w_q last_{q-1} */
  for (PetscInt q = 0; q < P; q++) {
    const PetscReal *s = all + 4 * q;
    R[(2 * q) * M + 2 * q] = 1, R[(2 * q + 1) * M + 2 * q + 1] = 1;
    if (q < P - 1) R[(2 * q) * M + 2 * (q + 1)] += s[0], R[(2 * q + 1) * M + 2 * (q + 1)] += s[1];
    if (q > 0) R[(2 * q) * M + 2 * q - 1] += s[2], R[(2 * q + 1) * M + 2 * q - 1] += s[3];
  }
  PetscCall(InvertDense(M, R, Rinv));
  for (PetscInt k = 0; k < M; k++) {
    S->rowR[k] = p < P - 1 ? Rinv[(2 * (p + 1)) * M + k] : 0;
    S->rowL[k] = p > 0 ? Rinv[(2 * p - 1) * M + k] : 0;
  }
  PetscCall(PetscFree(all));
  PetscCall(PetscFree(R));
  PetscCall(PetscFree(Rinv));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode LineSystemDestroy(LineSystem *S)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(S->cp));
  PetscCall(PetscFree(S->inv));
  PetscCall(PetscFree(S->v));
  PetscCall(PetscFree(S->w));
  PetscCall(PetscFree(S->rowR));
  PetscCall(PetscFree(S->rowL));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Lines along d in the owned block: base(o, q) = o * so + q, step sd along the line. The inner
 * index q runs over contiguous memory for d > 0, so the sweeps vectorise across lines. */
typedef struct {
  PetscInt nouter, ninner, so, sd;
} LineLayout;

static LineLayout Layout(const Grid *g, PetscInt d)
{
  LineLayout l;
  PetscInt   s1 = g->xm[0], s2 = g->xm[0] * g->xm[1];
  if (d == 0) l = (LineLayout){g->xm[1] * g->xm[2], 1, s1, 1};
  else if (d == 1) l = (LineLayout){g->xm[2], g->xm[0], s2, s1};
  else l = (LineLayout){1, s2, 0, s2};
  return l;
}

static PetscErrorCode LineSolve(Diff *D, PetscInt d, const LineSystem *S, PetscScalar *x)
{
  Grid      *g = D->grid;
  LineLayout l = Layout(g, d);
  PetscInt   n = S->n, nl = l.nouter * l.ninner;

  PetscFunctionBeginUser;
  for (PetscInt o = 0; o < l.nouter; o++) {
    PetscScalar *b = x + o * l.so;
    for (PetscInt q = 0; q < l.ninner; q++) b[q] *= S->inv[0];
    for (PetscInt i = 1; i < n; i++) {
      PetscScalar *c = b + i * l.sd, *pv = c - l.sd;
      for (PetscInt q = 0; q < l.ninner; q++) c[q] = (c[q] - S->alpha * pv[q]) * S->inv[i];
    }
    for (PetscInt i = n - 2; i >= 0; i--) {
      PetscScalar *c = b + i * l.sd, *nx = c + l.sd;
      PetscReal    cp = S->cp[i];
      for (PetscInt q = 0; q < l.ninner; q++) c[q] -= cp * nx[q];
    }
  }
  if (S->P == 1) PetscFunctionReturn(PETSC_SUCCESS);
  /* exact coupling of the blocks: gather every rank's first and last values of every line */
  PetscReal *sb = D->sendbuf, *rb = D->recvbuf;
  for (PetscInt o = 0; o < l.nouter; o++)
    for (PetscInt q = 0; q < l.ninner; q++) {
      PetscInt line = o * l.ninner + q;
      sb[2 * line] = x[o * l.so + q], sb[2 * line + 1] = x[o * l.so + q + (n - 1) * l.sd];
    }
  PetscCallMPI(MPI_Allgather(sb, (PetscMPIInt)(2 * nl), MPIU_REAL, rb, (PetscMPIInt)(2 * nl), MPIU_REAL, g->line[d]));
  for (PetscInt o = 0; o < l.nouter; o++)
    for (PetscInt q = 0; q < l.ninner; q++) {
      PetscInt  line = o * l.ninner + q;
      PetscReal right = 0, left = 0;
      for (PetscInt r = 0; r < S->P; r++) {
        const PetscReal *u = rb + r * 2 * nl + 2 * line;
        right += S->rowR[2 * r] * u[0] + S->rowR[2 * r + 1] * u[1];
        left += S->rowL[2 * r] * u[0] + S->rowL[2 * r + 1] * u[1];
      }
      PetscScalar *c = x + o * l.so + q;
      for (PetscInt i = 0; i < n; i++) c[i * l.sd] -= S->v[i] * right + S->w[i] * left;
    }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DiffCreate(Grid *g, FDScheme scheme, Diff *D)
{
  PetscInt maxlines = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(D, sizeof *D));
  D->scheme = scheme;
  D->grid   = g;
  if (scheme == FD_SPECTRAL) {
    PetscMPIInt size;
    PetscCallMPI(MPI_Comm_size(g->comm, &size));
    PetscCheck(size == 1, g->comm, PETSC_ERR_USER_INPUT, "-fd: spectral runs on one rank (it is the cross-check backend), got %d ranks", size);
    PetscCall(SpectralCreate(g->dim, g->N, g->L, SYMBOL_EXACT, &D->spectral));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  for (PetscInt d = 0; d < g->dim; d++)
    for (PetscInt o = 1; o <= 2; o++)
      for (PetscInt k = 0; k < 2; k++) PetscCall(LineSystemSetUp(g, d, SchemeCoeffs(scheme, o).alpha, k ? -1 : 1, &D->sys[d][o - 1][k]));
  for (PetscInt d = 0; d < g->dim; d++) maxlines = PetscMax(maxlines, g->nlocal / g->xm[d]);
  PetscCall(PetscMalloc1(2 * maxlines, &D->sendbuf));
  PetscCall(PetscMalloc1(2 * maxlines * PetscMax(PetscMax(g->P[0], g->P[1]), g->P[2]), &D->recvbuf));
  PetscCall(DMCreateLocalVector(g->da, &D->local));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DiffDestroy(Diff *D)
{
  PetscFunctionBeginUser;
  for (PetscInt d = 0; d < 3; d++)
    for (PetscInt o = 0; o < 2; o++)
      for (PetscInt k = 0; k < 2; k++) PetscCall(LineSystemDestroy(&D->sys[d][o][k]));
  PetscCall(PetscFree(D->sendbuf));
  PetscCall(PetscFree(D->recvbuf));
  PetscCall(VecDestroy(&D->local));
  PetscCall(SpectralDestroy(&D->spectral));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DiffSetInput(Diff *D, Vec in, const PetscInt par[3])
{
  PetscFunctionBeginUser;
  for (int d = 0; d < 3; d++) D->localpar[d] = par[d];
  D->input = in;
  if (D->scheme != FD_SPECTRAL) PetscCall(GridGlobalToLocal(D->grid, in, par, D->local));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The explicit part: a (f_{i+1} - f_{i-1}) / 2h or a (f_{i+1} - 2 f_i + f_{i-1}) / h^2. */
static PetscErrorCode RightHandSide(Diff *D, PetscInt d, PetscInt order, PetscReal a, PetscScalar *out)
{
  Grid              *g = D->grid;
  const PetscScalar *f;
  const PetscInt     gs[3] = {1, g->gxm[0], g->gxm[0] * g->gxm[1]};
  const PetscInt     o0 = g->xs[0] - g->gxs[0], o1 = g->xs[1] - g->gxs[1], o2 = g->xs[2] - g->gxs[2];
  const PetscInt     sd = gs[d];
  const PetscReal    c  = order == 1 ? a / (2 * g->h[d]) : a / (g->h[d] * g->h[d]);

  PetscFunctionBeginUser;
  PetscCall(VecGetArrayRead(D->local, &f));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++) {
      const PetscScalar *r = f + o0 + (o1 + j) * gs[1] + (o2 + k) * gs[2];
      PetscScalar       *y = out + (j + k * g->xm[1]) * g->xm[0];
      if (order == 1)
        for (PetscInt i = 0; i < g->xm[0]; i++) y[i] = c * (r[i + sd] - r[i - sd]);
      else
        for (PetscInt i = 0; i < g->xm[0]; i++) y[i] = c * (r[i + sd] - 2 * r[i] + r[i - sd]);
    }
  PetscCall(VecRestoreArrayRead(D->local, &f));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DiffCompute(Diff *D, PetscInt dir, PetscInt order, Vec out)
{
  PetscScalar *y;
  PetscInt     pout = D->localpar[dir] * (order == 1 ? -1 : 1);

  PetscFunctionBeginUser;
  PetscCheck(dir >= 0 && dir < D->grid->dim && (order == 1 || order == 2), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "derivative %" PetscInt_FMT " along %" PetscInt_FMT, order, dir);
  PetscCall(VecGetArray(out, &y));
  if (D->scheme == FD_SPECTRAL) {
    const PetscScalar *x;
    PetscCall(VecGetArrayRead(D->input, &x));
    PetscCall(SpectralApply(D->spectral, x, D->localpar, dir, order, y));
    PetscCall(VecRestoreArrayRead(D->input, &x));
  } else {
    const LineSystem *S = &D->sys[dir][order - 1][pout < 0];
    PetscCall(RightHandSide(D, dir, order, SchemeCoeffs(D->scheme, order).a, y));
    if (S->alpha != 0) PetscCall(LineSolve(D, dir, S, y));
  }
  PetscCall(VecRestoreArray(out, &y));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DiffApply(Diff *D, Vec in, const PetscInt par[3], PetscInt dir, PetscInt order, Vec out)
{
  PetscFunctionBeginUser;
  PetscCall(DiffSetInput(D, in, par));
  PetscCall(DiffCompute(D, dir, order, out));
  PetscFunctionReturn(PETSC_SUCCESS);
}
