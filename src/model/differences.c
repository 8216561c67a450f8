/* Derivatives along grid lines. c4 solves the Pade systems (Lele 1992) with the mirror closure,
 * which makes it the compact scheme on the mirrored periodic extension; the distributed solve is
 * exact for any split (local Thomas + spikes + a reduced system over the line's ranks, gathered
 * with one Allgather), so results do not depend on the rank count beyond round-off. With the bulk
 * skip on, lines whose input is constant to within skip_tau are not solved (their derivative is
 * set to 0); the decision is reduced over the line's ranks, so every rank of a line agrees. */
#include "model/differences.h"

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

static PetscInt NumLines(const Grid *g, PetscInt d)
{
  return g->nlocal / g->xm[d];
}

/* Every line solved: one run per outer index, so the sweeps are exactly those without skipping. */
static void FullRuns(Diff *D, PetscInt d)
{
  LineLayout l = Layout(D->grid, d);
  PetscInt  *r = D->runs[d];

  for (PetscInt o = 0; o < l.nouter; o++) r[3 * o] = o, r[3 * o + 1] = 0, r[3 * o + 2] = l.ninner;
  D->nruns[d] = l.nouter, D->nsolved[d] = l.nouter * l.ninner;
}

/* The larger of m and v, NaN if either is NaN: a line holding a NaN is never taken for bulk. */
static inline PetscReal MaxNaN(PetscReal m, PetscReal v)
{
  return v > m || v != v ? v : m;
}

/* Whether a line with max f = mx, -min f = nmn (so far) varies by tau or more on the mirrored
 * extension: max - min if even along the line, max |f| if odd. A NaN is never below tau. */
static inline PetscBool Varies(PetscBool odd, PetscReal mx, PetscReal nmn, PetscReal tau)
{
  return (PetscBool)!((odd ? MaxNaN(mx, nmn) : mx + nmn) < tau);
}

/* Whether to test a line for variation after its first i + 1 cells: at doubling lengths, so a
 * varying line stops soon and a constant one is tested only log2(n) times. */
static inline PetscBool CheckNow(PetscInt i)
{
  return (PetscBool)(i > 0 && !(i & (i + 1)));
}

/* One line along x (contiguous): its extremes, stopping once it varies (membrane lines do soon). */
static void RowExtremes(const PetscScalar *r, PetscInt n, PetscBool odd, PetscReal tau, PetscReal *mx, PetscReal *nmn)
{
  PetscReal a = r[0], b = -r[0];

  for (PetscInt i = 1; i < n; i++) {
    a = MaxNaN(a, r[i]), b = MaxNaN(b, -r[i]);
    if (CheckNow(i) && Varies(odd, a, b, tau)) break;
  }
  *mx = a, *nmn = b;
}

/* Whether every line of a group (lines side by side along x) varies. */
static PetscBool GroupVaries(const PetscReal *mx, const PetscReal *nmn, PetscInt n, PetscBool odd, PetscReal tau)
{
  for (PetscInt i = 0; i < n; i++)
    if (!Varies(odd, mx[i], nmn[i], tau)) return PETSC_FALSE;
  return PETSC_TRUE;
}

/* ext[line] = max f and ext[nl + line] = -min f over this rank's cells of every line along d
 * (numbered as in Layout), read from the ghosted input the solves use; or, for a line found to vary
 * by tau part-way, the extremes so far. Those are bounds the reduction over the line's ranks keeps,
 * so the decision is the same as from the whole line. Lines along y or z are scanned a row of them
 * at a time (elementwise, so it vectorises), and a row stops once all of its lines vary. */
static PetscErrorCode LineExtremes(Diff *D, PetscInt d, PetscReal *ext)
{
  Grid              *g = D->grid;
  const PetscScalar *f;
  const PetscInt     gs[3] = {1, g->gxm[0], g->gxm[0] * g->gxm[1]}, nx = g->xm[0];
  const PetscInt     o0 = g->xs[0] - g->gxs[0], o1 = g->xs[1] - g->gxs[1], o2 = g->xs[2] - g->gxs[2];
  const PetscInt     nl = NumLines(g, d);
  const PetscBool    odd = (PetscBool)(D->localpar[d] < 0);
  const PetscReal    tau = D->skip_tau;
  PetscReal         *mx = ext, *nmn = ext + nl;
  PetscBool         *done = D->groupdone;

  PetscFunctionBeginUser;
  for (PetscInt l = 0; l < 2 * nl; l++) ext[l] = PETSC_MIN_REAL;
  for (PetscInt q = 0; q < PetscMax(g->xm[1], g->xm[2]); q++) done[q] = PETSC_FALSE;
  PetscCall(VecGetArrayRead(D->local, &f));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++) {
      const PetscScalar *r = f + o0 + (o1 + j) * gs[1] + (o2 + k) * gs[2];
      if (d == 0) {
        RowExtremes(r, nx, odd, tau, &mx[j + g->xm[1] * k], &nmn[j + g->xm[1] * k]);
        continue;
      }
      PetscInt grp = d == 1 ? k : j, along = d == 1 ? j : k;
      if (done[grp]) continue;
      PetscReal *m = mx + nx * grp, *n = nmn + nx * grp;
      for (PetscInt i = 0; i < nx; i++) m[i] = MaxNaN(m[i], r[i]), n[i] = MaxNaN(n[i], -r[i]);
      if (CheckNow(along)) done[grp] = GroupVaries(m, n, nx, odd, tau);
    }
  PetscCall(VecRestoreArrayRead(D->local, &f));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The lines along d that need a solve, as runs, once per input. The extremes are reduced over the
 * line's ranks, so every rank decides alike and the reduced system below stays consistent. Across
 * a wall the input is mirrored with its parity: an even line is constant when max - min is small,
 * an odd one (a nonzero constant flips sign at the wall) only when max |f| is. */
static PetscErrorCode SkipPattern(Diff *D, PetscInt d)
{
  Grid       *g = D->grid;
  LineLayout  l = Layout(g, d);
  PetscInt    nl = l.nouter * l.ninner, nr = 0, *r = D->runs[d];
  PetscReal  *mx = D->extremes, *nmn = D->extremes + nl;
  PetscBool   odd = (PetscBool)(D->localpar[d] < 0);

  PetscFunctionBeginUser;
  if (D->skip_known[d]) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(LineExtremes(D, d, D->extremes));
  if (g->P[d] > 1) PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, D->extremes, (PetscMPIInt)(2 * nl), MPIU_REAL, MPIU_MAX, g->line[d]));
  D->nsolved[d] = 0;
  for (PetscInt o = 0; o < l.nouter; o++)
    for (PetscInt q = 0; q < l.ninner; q++) {
      PetscInt line = o * l.ninner + q;
      if (!Varies(odd, mx[line], nmn[line], D->skip_tau)) continue;
      /* runs end at x-rows, where RightHandSideRuns finds them in the ghosted array */
      PetscBool extend = (PetscBool)(nr && r[3 * (nr - 1)] == o && r[3 * (nr - 1) + 2] == q && (d != 2 || q % g->xm[0]));
      if (extend) r[3 * (nr - 1) + 2]++;
      else r[3 * nr] = o, r[3 * nr + 1] = q, r[3 * nr + 2] = q + 1, nr++;
      D->nsolved[d]++;
    }
  D->nruns[d] = nr;
  if (D->nsolved[d] == nl) FullRuns(D, d);
  D->skip_known[d] = PETSC_TRUE;
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode LineSolve(Diff *D, PetscInt d, const LineSystem *S, PetscScalar *x)
{
  Grid           *g = D->grid;
  LineLayout      l = Layout(g, d);
  const PetscInt *run = D->runs[d];
  PetscInt        n = S->n, nr = D->nruns[d], ns = D->nsolved[d];

  PetscFunctionBeginUser;
  for (PetscInt r = 0; r < nr; r++) {
    PetscScalar *b  = x + run[3 * r] * l.so;
    PetscInt     q0 = run[3 * r + 1], q1 = run[3 * r + 2];
    for (PetscInt q = q0; q < q1; q++) b[q] *= S->inv[0];
    for (PetscInt i = 1; i < n; i++) {
      PetscScalar *c = b + i * l.sd, *pv = c - l.sd;
      for (PetscInt q = q0; q < q1; q++) c[q] = (c[q] - S->alpha * pv[q]) * S->inv[i];
    }
    for (PetscInt i = n - 2; i >= 0; i--) {
      PetscScalar *c = b + i * l.sd, *nx = c + l.sd;
      PetscReal    cp = S->cp[i];
      for (PetscInt q = q0; q < q1; q++) c[q] -= cp * nx[q];
    }
  }
  if (S->P == 1 || ns == 0) PetscFunctionReturn(PETSC_SUCCESS); /* ns is the same on the line's ranks */
  /* exact coupling of the blocks: gather every rank's first and last values of every solved line */
  PetscReal *sb = D->sendbuf, *rb = D->recvbuf;
  for (PetscInt r = 0, k = 0; r < nr; r++)
    for (PetscInt q = run[3 * r + 1]; q < run[3 * r + 2]; q++, k++) {
      const PetscScalar *c = x + run[3 * r] * l.so + q;
      sb[2 * k] = c[0], sb[2 * k + 1] = c[(n - 1) * l.sd];
    }
  PetscCallMPI(MPI_Allgather(sb, (PetscMPIInt)(2 * ns), MPIU_REAL, rb, (PetscMPIInt)(2 * ns), MPIU_REAL, g->line[d]));
  for (PetscInt r = 0, k = 0; r < nr; r++)
    for (PetscInt q = run[3 * r + 1]; q < run[3 * r + 2]; q++, k++) {
      PetscReal right = 0, left = 0;
      for (PetscInt p = 0; p < S->P; p++) {
        const PetscReal *u = rb + p * 2 * ns + 2 * k;
        right += S->rowR[2 * p] * u[0] + S->rowR[2 * p + 1] * u[1];
        left += S->rowL[2 * p] * u[0] + S->rowL[2 * p + 1] * u[1];
      }
      PetscScalar *c = x + run[3 * r] * l.so + q;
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
  PetscCall(PetscMalloc1(2 * maxlines, &D->extremes));
  PetscCall(PetscMalloc1(PetscMax(g->xm[1], g->xm[2]), &D->groupdone));
  for (PetscInt d = 0; d < g->dim; d++) {
    PetscCall(PetscMalloc1(3 * maxlines, &D->runs[d]));
    FullRuns(D, d);
    D->skip_known[d] = PETSC_TRUE;
  }
  PetscCall(DMCreateLocalVector(g->da, &D->local));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DiffSetSkipBulk(Diff *D, PetscReal tau)
{
  PetscFunctionBeginUser;
  PetscCheck(tau >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "bulk skip threshold %g < 0", (double)tau);
  /* Only c4 has solves worth skipping. e2's 3-point stencil costs no more than the scan that finds
   * bulk lines: with 86 % of lines skipped (96^3 octant sphere) an e2 energy took 1.42 times as
   * long. Transforms have no lines. */
  if (D->scheme != FD_C4) PetscFunctionReturn(PETSC_SUCCESS);
  D->skip_tau = tau;
  /* until the next input: all lines solved, which is right for any threshold */
  for (PetscInt d = 0; d < D->grid->dim; d++) {
    FullRuns(D, d);
    D->skip_known[d] = PETSC_TRUE;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DiffDestroy(Diff *D)
{
  PetscFunctionBeginUser;
  if (D->skip_tau > 0)
    for (PetscInt d = 0; d < D->grid->dim; d++)
      PetscCall(PetscInfo(NULL, "bulk skip %g: %" PetscInt64_FMT " of %" PetscInt64_FMT " line solves along direction %" PetscInt_FMT " skipped (%.1f%%)\n", (double)D->skip_tau, D->nskipped[d], D->nlines[d], d, D->nlines[d] ? 100.0 * (double)D->nskipped[d] / (double)D->nlines[d] : 0.0));
  PetscCall(PetscFree(D->extremes));
  PetscCall(PetscFree(D->groupdone));
  for (PetscInt d = 0; d < 3; d++) PetscCall(PetscFree(D->runs[d]));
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
  if (D->skip_tau > 0)
    for (int d = 0; d < 3; d++) D->skip_known[d] = PETSC_FALSE;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* y_t = c (r_{t+s} - r_{t-s}) or c (r_{t+s} - 2 r_t + r_{t-s}) for t < len. */
static inline void Stencil(PetscInt order, PetscReal c, const PetscScalar *r, PetscInt s, PetscScalar *y, PetscInt len)
{
  if (order == 1)
    for (PetscInt t = 0; t < len; t++) y[t] = c * (r[t + s] - r[t - s]);
  else
    for (PetscInt t = 0; t < len; t++) y[t] = c * (r[t + s] - 2 * r[t] + r[t - s]);
}

/* The explicit part: a (f_{i+1} - f_{i-1}) / 2h or a (f_{i+1} - 2 f_i + f_{i-1}) / h^2. */
static PetscErrorCode RightHandSide(Diff *D, PetscInt d, PetscInt order, PetscReal a, PetscScalar *out)
{
  Grid              *g = D->grid;
  const PetscScalar *f;
  const PetscInt     gs[3] = {1, g->gxm[0], g->gxm[0] * g->gxm[1]};
  const PetscInt     o0 = g->xs[0] - g->gxs[0], o1 = g->xs[1] - g->gxs[1], o2 = g->xs[2] - g->gxs[2];
  const PetscReal    c  = order == 1 ? a / (2 * g->h[d]) : a / (g->h[d] * g->h[d]);

  PetscFunctionBeginUser;
  PetscCall(VecGetArrayRead(D->local, &f));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++) Stencil(order, c, f + o0 + (o1 + j) * gs[1] + (o2 + k) * gs[2], gs[d], out + (j + k * g->xm[1]) * g->xm[0], g->xm[0]);
  PetscCall(VecRestoreArrayRead(D->local, &f));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The explicit part on the solved lines only; the caller zeroed the others. A run is a piece of
 * one x-row of lines, so consecutive lines are consecutive in the ghosted array too. */
static PetscErrorCode RightHandSideRuns(Diff *D, PetscInt d, PetscInt order, PetscReal a, PetscScalar *out)
{
  Grid              *g = D->grid;
  LineLayout         l = Layout(g, d);
  const PetscScalar *f;
  const PetscInt     gs[3] = {1, g->gxm[0], g->gxm[0] * g->gxm[1]}, *run = D->runs[d], n = g->xm[d];
  const PetscInt     origin = g->xs[0] - g->gxs[0] + (g->xs[1] - g->gxs[1]) * gs[1] + (g->xs[2] - g->gxs[2]) * gs[2];
  const PetscReal    c      = order == 1 ? a / (2 * g->h[d]) : a / (g->h[d] * g->h[d]);

  PetscFunctionBeginUser;
  PetscCall(VecGetArrayRead(D->local, &f));
  for (PetscInt r = 0; r < D->nruns[d]; r++) {
    PetscInt o = run[3 * r], q0 = run[3 * r + 1], len = run[3 * r + 2] - q0, i0, j0, k0;
    if (d == 0) i0 = 0, j0 = o % g->xm[1], k0 = o / g->xm[1];
    else if (d == 1) i0 = q0, j0 = 0, k0 = o;
    else i0 = q0 % g->xm[0], j0 = q0 / g->xm[0], k0 = 0;
    const PetscScalar *src = f + origin + i0 + j0 * gs[1] + k0 * gs[2];
    PetscScalar       *dst = out + o * l.so + q0;
    if (d == 0) Stencil(order, c, src, 1, dst, n); /* the line itself is contiguous */
    else
      for (PetscInt i = 0; i < n; i++) Stencil(order, c, src + i * gs[d], gs[d], dst + i * l.sd, len);
  }
  PetscCall(VecRestoreArrayRead(D->local, &f));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DiffAllDerivatives(Diff *D, PetscInt dim, Vec u, Vec d1[3], Vec d2[3], Vec mixed[3])
{
  const PetscInt even[3] = {1, 1, 1}, px[3] = {-1, 1, 1}, py[3] = {1, -1, 1};

  PetscFunctionBeginUser;
  PetscCall(DiffSetInput(D, u, even));
  for (PetscInt d = 0; d < dim; d++) {
    PetscCall(DiffCompute(D, d, 1, d1[d]));
    PetscCall(DiffCompute(D, d, 2, d2[d]));
  }
  PetscCall(DiffSetInput(D, d1[0], px));
  PetscCall(DiffCompute(D, 1, 1, mixed[0]));
  if (dim == 3) {
    PetscCall(DiffCompute(D, 2, 1, mixed[1]));
    PetscCall(DiffSetInput(D, d1[1], py));
    PetscCall(DiffCompute(D, 2, 1, mixed[2]));
  }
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
    const LineSystem *S  = &D->sys[dir][order - 1][pout < 0];
    PetscReal         a  = SchemeCoeffs(D->scheme, order).a;
    PetscInt          nl = NumLines(D->grid, dir);
    PetscCall(SkipPattern(D, dir));
    if (D->nsolved[dir] == nl) PetscCall(RightHandSide(D, dir, order, a, y));
    else {
      PetscCall(PetscArrayzero(y, D->grid->nlocal));
      PetscCall(RightHandSideRuns(D, dir, order, a, y));
    }
    if (S->alpha != 0) PetscCall(LineSolve(D, dir, S, y));
    D->nlines[dir] += nl, D->nskipped[dir] += nl - D->nsolved[dir];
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
