/* Checks of the line derivatives: observed orders on three grids for every parity case (walls,
 * axis, mixed derivatives next to walls), c4/e2 line solves against their modified-wavenumber
 * transforms to round-off, and distributed results against one-rank results; the bulk skip
 * against no skip (derivatives, energies, relaxation steps) on one and on all ranks.
 * usage: test_differences orders|transform|ranks|skip */
#include "model/differences.h"
#include "model/noise.h"
#include "step/step.h"
#include "step/flow.h"
#include "model/shapes.h"
#include "commands/keys.h"
#include "checks.h"
#include <string.h>

/* -da_processors_* of the command line, for the grids on PETSC_COMM_WORLD */
static PetscInt world_layout[3];

static CheckCount counts;
#define Check(...) CheckLine(&counts, __VA_ARGS__)

/* Mirror-smooth 1D factors: even e(x) = tanh(A cos(kx) + B), odd o(x) = sin(kx) e(x), k = pi/L,
 * so every wall of [0, L] is a mirror of the right parity. Derivatives 0, 1, 2 analytically. */
typedef struct {
  PetscReal L, A, B;
} Factor;

static void Even(const Factor *f, PetscReal x, PetscReal v[3])
{
  PetscReal k = PETSC_PI / f->L, u = f->A * PetscCosReal(k * x) + f->B, u1 = -f->A * k * PetscSinReal(k * x), u2 = -f->A * k * k * PetscCosReal(k * x);
  PetscReal t = PetscTanhReal(u), s2 = 1 - t * t;
  v[0] = t, v[1] = s2 * u1, v[2] = s2 * u2 - 2 * t * s2 * u1 * u1;
}

static void Eval(const Factor *f, PetscInt par, PetscReal x, PetscReal v[3])
{
  PetscReal e[3], k = PETSC_PI / f->L, s = PetscSinReal(k * x), c = PetscCosReal(k * x);
  Even(f, x, e);
  if (par > 0) {
    for (int i = 0; i < 3; i++) v[i] = e[i];
    return;
  }
  v[0] = s * e[0], v[1] = k * c * e[0] + s * e[1], v[2] = -k * k * s * e[0] + 2 * k * c * e[1] + s * e[2];
}

/* F = prod_d f_d(x_d); fill F and its derivative of orders ord[d] (0, 1, 2) per direction. */
static PetscErrorCode FillProduct(Grid *g, const Factor f[3], const PetscInt par[3], const PetscInt ord[3], Vec F, Vec dF)
{
  PetscScalar *a, *b;

  PetscFunctionBeginUser;
  PetscCall(VecGetArray(F, &a));
  PetscCall(VecGetArray(dF, &b));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscReal x[3] = {g->x[0][i], g->x[1][j], g->x[2][k]}, p = 1, q = 1;
        for (int d = 0; d < g->dim; d++) {
          PetscReal v[3];
          Eval(&f[d], par[d], x[d], v);
          p *= v[0], q *= v[ord[d]];
        }
        a[i + g->xm[0] * (j + g->xm[1] * k)] = p, b[i + g->xm[0] * (j + g->xm[1] * k)] = q;
      }
  PetscCall(VecRestoreArray(F, &a));
  PetscCall(VecRestoreArray(dF, &b));
  PetscFunctionReturn(PETSC_SUCCESS);
}

typedef enum { OP_D, OP_MIXED, OP_DR_OVER_R, OP_LAP_AXI } Op;

/* Max-norm error of one operator on a grid of N cells along the refined directions. */
static PetscErrorCode OpError(FDScheme fd, PetscInt dim, PetscBool axi, const PetscInt N[3], Op op, PetscInt d, PetscInt e, PetscInt order, const PetscInt par[3], PetscReal *err)
{
  Grid      g;
  Diff      D;
  Vec       F, exact, out, tmp;
  PetscReal L[3] = {7, 9, 11};
  Factor    f[3] = {{7, 2.0, 0.5}, {9, 1.5, -0.3}, {11, 2.5, 0.2}};
  PetscInt  ord[3] = {0, 0, 0};

  PetscFunctionBeginUser;
  PetscCall(GridCreate(PETSC_COMM_WORLD, dim, axi, N, L, world_layout, &g));
  PetscCall(DiffCreate(&g, fd, &D));
  PetscCall(DMCreateGlobalVector(g.da, &F));
  PetscCall(VecDuplicate(F, &exact));
  PetscCall(VecDuplicate(F, &out));
  PetscCall(VecDuplicate(F, &tmp));
  if (op == OP_D) ord[d] = order;
  else if (op == OP_MIXED) ord[d] = ord[e] = 1;
  else ord[0] = 1;
  PetscCall(FillProduct(&g, f, par, ord, F, exact));
  if (op == OP_D) PetscCall(DiffApply(&D, F, par, d, order, out));
  else if (op == OP_MIXED) {
    PetscInt p2[3] = {par[0], par[1], par[2]};
    p2[d] = -p2[d];
    PetscCall(DiffApply(&D, F, par, d, 1, tmp));
    PetscCall(DiffApply(&D, tmp, p2, e, 1, out));
  } else {
    /* phi_r / r, or the axisymmetric Laplacian D2_r + D1_r / r + D2_z, of an even field */
    PetscScalar *o, *ex, *t2 = NULL;
    Vec          drr = NULL, dzz = NULL;
    PetscInt     o2[3] = {0, 0, 0};
    PetscCall(DiffApply(&D, F, par, 0, 1, out));
    if (op == OP_LAP_AXI) {
      PetscCall(VecDuplicate(F, &drr));
      PetscCall(VecDuplicate(F, &dzz));
      PetscCall(DiffApply(&D, F, par, 0, 2, drr));
      PetscCall(DiffApply(&D, F, par, 1, 2, dzz));
      PetscCall(VecAXPY(drr, 1.0, dzz));
    }
    PetscCall(VecGetArray(out, &o));
    PetscCall(VecGetArray(exact, &ex));
    if (drr) PetscCall(VecGetArray(drr, &t2));
    Vec ex2 = NULL, ex3 = NULL;
    if (op == OP_LAP_AXI) {
      PetscCall(VecDuplicate(F, &ex2));
      PetscCall(VecDuplicate(F, &ex3));
      o2[0] = 2;
      PetscCall(FillProduct(&g, f, par, o2, F, ex2));
      o2[0] = 0, o2[1] = 2;
      PetscCall(FillProduct(&g, f, par, o2, F, ex3));
      PetscCall(VecAXPY(ex2, 1.0, ex3));
    }
    PetscScalar *e2 = NULL;
    if (ex2) PetscCall(VecGetArray(ex2, &e2));
    for (PetscInt j = 0; j < g.xm[1]; j++)
      for (PetscInt i = 0; i < g.xm[0]; i++) {
        PetscInt n = i + g.xm[0] * j;
        o[n] /= g.x[0][i], ex[n] /= g.x[0][i];
        if (t2) o[n] += t2[n], ex[n] += e2[n];
      }
    PetscCall(VecRestoreArray(out, &o));
    PetscCall(VecRestoreArray(exact, &ex));
    if (drr) PetscCall(VecRestoreArray(drr, &t2));
    if (ex2) PetscCall(VecRestoreArray(ex2, &e2));
    PetscCall(VecDestroy(&drr));
    PetscCall(VecDestroy(&dzz));
    PetscCall(VecDestroy(&ex2));
    PetscCall(VecDestroy(&ex3));
  }
  PetscCall(VecAXPY(out, -1.0, exact));
  PetscCall(VecNorm(out, NORM_INFINITY, err));
  PetscCall(VecDestroy(&F));
  PetscCall(VecDestroy(&exact));
  PetscCall(VecDestroy(&out));
  PetscCall(VecDestroy(&tmp));
  PetscCall(DiffDestroy(&D));
  PetscCall(GridDestroy(&g));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Orders between three grids refined by 2 along the directions the operator acts on. */
static PetscErrorCode OrderCase(FDScheme fd, PetscInt dim, PetscBool axi, Op op, PetscInt d, PetscInt e, PetscInt order, const PetscInt par[3], const char *name)
{
  PetscReal err[3], need = fd == FD_C4 ? 3.8 : 1.9;
  PetscInt  base = fd == FD_C4 ? 24 : 32;

  PetscFunctionBeginUser;
  for (int r = 0; r < 3; r++) {
    PetscInt N[3] = {6, 6, 6};
    for (int k = 0; k < dim; k++)
      if (k == d || (op == OP_MIXED && k == e) || op >= OP_DR_OVER_R) N[k] = base << r;
    PetscCall(OpError(fd, dim, axi, N, op, d, e, order, par, &err[r]));
  }
  PetscReal p1 = PetscLog2Real(err[0] / err[1]), p2 = PetscLog2Real(err[1] / err[2]);
  Check((PetscBool)(PetscMin(p1, p2) >= need), "order %s %-28s par (%+d,%+d,%+d): errors %.2e %.2e %.2e, orders %.2f %.2f (need >= %.1f)", FDSchemeNames[fd], name, (int)par[0], (int)par[1], (int)par[2], (double)err[0], (double)err[1], (double)err[2], (double)p1, (double)p2, (double)need);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestOrders(void)
{
  const char *ax3[3] = {"x", "y", "z"}, *ax2[2] = {"r", "z"};

  PetscFunctionBeginUser;
  for (int s = 0; s < 2; s++) {
    FDScheme fd = s ? FD_E2 : FD_C4;
    for (PetscInt dim = 2; dim <= 3; dim++) {
      PetscBool    axi = (PetscBool)(dim == 2);
      const char **ax  = axi ? ax2 : ax3;
      for (PetscInt d = 0; d < dim; d++)
        for (PetscInt order = 1; order <= 2; order++)
          for (int pd = 0; pd < 2; pd++) {
            PetscInt par[3] = {1, 1, 1};
            char     name[64];
            par[d] = pd ? -1 : 1;
            par[(d + 1) % dim] = pd ? 1 : -1; /* the other directions' parity varies too */
            PetscCall(PetscSNPrintf(name, sizeof name, "%sD%" PetscInt_FMT " along %s", axi ? "r-z " : "3D ", order, ax[d]));
            PetscCall(OrderCase(fd, dim, axi, OP_D, d, 0, order, par, name));
          }
      for (PetscInt d = 0; d < dim; d++)
        for (PetscInt e = d + 1; e < dim; e++)
          for (int pd = 0; pd < 4; pd++) {
            PetscInt par[3] = {1, 1, 1};
            char     name[64];
            par[d] = pd & 1 ? -1 : 1, par[e] = pd & 2 ? -1 : 1;
            PetscCall(PetscSNPrintf(name, sizeof name, "%smixed D1_%s D1_%s", axi ? "r-z " : "3D ", ax[e], ax[d]));
            PetscCall(OrderCase(fd, dim, axi, OP_MIXED, d, e, 1, par, name));
          }
    }
    const PetscInt even[3] = {1, 1, 1};
    PetscCall(OrderCase(fd, 2, PETSC_TRUE, OP_DR_OVER_R, 0, 0, 1, even, "r-z D1_r / r (axis)"));
    PetscCall(OrderCase(fd, 2, PETSC_TRUE, OP_LAP_AXI, 0, 0, 1, even, "r-z axisymmetric Laplacian"));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* A rough field (any data works: the closure is exact for every grid function). */
static PetscErrorCode FillRough(Vec v, PetscInt seed)
{
  PetscScalar *a;
  PetscInt     n;
  unsigned long long s = 88172645463325252ULL + (unsigned long long)seed;

  PetscFunctionBeginUser;
  PetscCall(VecGetLocalSize(v, &n));
  PetscCall(VecGetArray(v, &a));
  for (PetscInt i = 0; i < n; i++) {
    s ^= s << 13, s ^= s >> 7, s ^= s << 17;
    a[i] = (PetscReal)(s % 2000003) / 1000001.5 - 1;
  }
  PetscCall(VecRestoreArray(v, &a));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestTransform(void)
{
  PetscFunctionBeginUser;
  for (PetscInt dim = 2; dim <= 3; dim++) {
    PetscInt  N[3] = {19, 24, 13};
    PetscReal L[3] = {5, 7, 3};
    Grid      g;
    PetscCall(GridCreate(PETSC_COMM_SELF, dim, (PetscBool)(dim == 2), N, L, NULL, &g));
    for (int s = 0; s < 2; s++) {
      FDScheme  fd = s ? FD_E2 : FD_C4;
      Diff      D;
      Spectral *sp;
      Vec       F, a, b;
      PetscCall(DiffCreate(&g, fd, &D));
      PetscCall(SpectralCreate(dim, N, L, s ? SYMBOL_E2 : SYMBOL_C4, &sp));
      PetscCall(DMCreateGlobalVector(g.da, &F));
      PetscCall(VecDuplicate(F, &a));
      PetscCall(VecDuplicate(F, &b));
      PetscCall(FillRough(F, dim));
      PetscReal worst = 0;
      for (PetscInt d = 0; d < dim; d++)
        for (PetscInt order = 1; order <= 2; order++)
          for (int pc = 0; pc < 8; pc++) {
            PetscInt           par[3] = {pc & 1 ? -1 : 1, pc & 2 ? -1 : 1, pc & 4 ? -1 : 1};
            const PetscScalar *x;
            PetscScalar       *y;
            PetscReal          diff, scale;
            PetscCall(DiffApply(&D, F, par, d, order, a));
            PetscCall(VecGetArrayRead(F, &x));
            PetscCall(VecGetArray(b, &y));
            PetscCall(SpectralApply(sp, x, par, d, order, y));
            PetscCall(VecRestoreArrayRead(F, &x));
            PetscCall(VecRestoreArray(b, &y));
            PetscCall(VecNorm(b, NORM_INFINITY, &scale));
            PetscCall(VecAXPY(b, -1.0, a));
            PetscCall(VecNorm(b, NORM_INFINITY, &diff));
            worst = PetscMax(worst, diff / scale);
          }
      Check((PetscBool)(worst < 1e-12), "transform %s %s: line solves = modified-wavenumber cosine/sine transforms, every direction, order and parity: max relative difference %.2e (need < 1e-12)", FDSchemeNames[fd], dim == 2 ? "r-z" : "3D", (double)worst);
      PetscCall(VecDestroy(&F));
      PetscCall(VecDestroy(&a));
      PetscCall(VecDestroy(&b));
      PetscCall(SpectralDestroy(&sp));
      PetscCall(DiffDestroy(&D));
    }
    PetscCall(GridDestroy(&g));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Distributed derivatives against a one-rank grid built on every rank. */
static PetscErrorCode TestRanks(void)
{
  PetscFunctionBeginUser;
  for (PetscInt dim = 2; dim <= 3; dim++) {
    PetscInt  N[3] = {dim == 2 ? 40 : 20, dim == 2 ? 40 : 20, 20};
    PetscReal L[3] = {40, 40, 20};
    Grid      gp, gs;
    Diff      Dp, Ds;
    Vec       Fp, Fs, ap, as;
    PetscCall(GridCreate(PETSC_COMM_WORLD, dim, (PetscBool)(dim == 2), N, L, world_layout, &gp));
    PetscCall(GridCreate(PETSC_COMM_SELF, dim, (PetscBool)(dim == 2), N, L, NULL, &gs));
    PetscCall(DiffCreate(&gp, FD_C4, &Dp));
    PetscCall(DiffCreate(&gs, FD_C4, &Ds));
    PetscCall(DMCreateGlobalVector(gp.da, &Fp));
    PetscCall(DMCreateGlobalVector(gs.da, &Fs));
    PetscCall(VecDuplicate(Fp, &ap));
    PetscCall(VecDuplicate(Fs, &as));
    PetscCall(FillRough(Fs, 7));
    { /* the distributed field is the serial one restricted to the owned block */
      const PetscScalar *s;
      PetscScalar       *p;
      PetscCall(VecGetArrayRead(Fs, &s));
      PetscCall(VecGetArray(Fp, &p));
      for (PetscInt k = 0; k < gp.xm[2]; k++)
        for (PetscInt j = 0; j < gp.xm[1]; j++)
          for (PetscInt i = 0; i < gp.xm[0]; i++) p[i + gp.xm[0] * (j + gp.xm[1] * k)] = s[gp.xs[0] + i + N[0] * (gp.xs[1] + j + N[1] * (gp.xs[2] + k))];
      PetscCall(VecRestoreArray(Fp, &p));
      PetscCall(VecRestoreArrayRead(Fs, &s));
    }
    PetscReal worst = 0;
    for (PetscInt d = 0; d < dim; d++)
      for (PetscInt order = 1; order <= 2; order++)
        for (int pc = 0; pc < 2; pc++) {
          PetscInt           par[3] = {1, 1, 1};
          const PetscScalar *s, *p;
          par[d] = pc ? -1 : 1;
          PetscCall(DiffApply(&Dp, Fp, par, d, order, ap));
          PetscCall(DiffApply(&Ds, Fs, par, d, order, as));
          PetscCall(VecGetArrayRead(as, &s));
          PetscCall(VecGetArrayRead(ap, &p));
          for (PetscInt k = 0; k < gp.xm[2]; k++)
            for (PetscInt j = 0; j < gp.xm[1]; j++)
              for (PetscInt i = 0; i < gp.xm[0]; i++) {
                PetscReal sv = s[gp.xs[0] + i + N[0] * (gp.xs[1] + j + N[1] * (gp.xs[2] + k))], pv = p[i + gp.xm[0] * (j + gp.xm[1] * k)];
                worst = PetscMax(worst, PetscAbsReal(sv - pv) / PetscMax(PetscAbsReal(sv), 1.0));
              }
          PetscCall(VecRestoreArrayRead(as, &s));
          PetscCall(VecRestoreArrayRead(ap, &p));
        }
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &worst, 1, MPIU_REAL, MPIU_MAX, PETSC_COMM_WORLD));
    PetscMPIInt size;
    PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
    Check((PetscBool)(worst < 1e-12), "ranks %s c4 on %d ranks (%d x %d x %d layout, %" PetscInt_FMT " cells per rank along the split) = 1 rank: max difference %.2e (need < 1e-12)", dim == 2 ? "r-z" : "3D", size, gp.P[0], gp.P[1], gp.P[2], PetscMin(PetscMin(gp.xm[0], gp.xm[1]), dim == 3 ? gp.xm[2] : gp.xm[0]), (double)worst);
    PetscCall(VecDestroy(&Fp));
    PetscCall(VecDestroy(&Fs));
    PetscCall(VecDestroy(&ap));
    PetscCall(VecDestroy(&as));
    PetscCall(DiffDestroy(&Dp));
    PetscCall(DiffDestroy(&Ds));
    PetscCall(GridDestroy(&gp));
    PetscCall(GridDestroy(&gs));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* A layout-independent field: rough (a hash of the global cell index) in the box of the first
 * N/2 cells of every direction, c0 + eta * (rough) outside it, so every line along d that misses
 * the box varies by at most 2 eta around c0. */
static PetscErrorCode FillMasked(Grid *g, PetscReal c0, PetscReal eta, Vec F)
{
  PetscScalar *a;

  PetscFunctionBeginUser;
  PetscCall(VecGetArray(F, &a));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscInt           gi[3] = {g->xs[0] + i, g->xs[1] + j, g->xs[2] + k};
        unsigned long long h = (unsigned long long)(gi[0] + g->N[0] * (gi[1] + g->N[1] * gi[2])) * 0x9E3779B97F4A7C15ULL;
        h ^= h >> 29, h *= 0xBF58476D1CE4E5B9ULL, h ^= h >> 32;
        PetscReal rough = (PetscReal)(h % 2000003) / 1000001.5 - 1;
        PetscBool inside = PETSC_TRUE;
        for (int d = 0; d < g->dim; d++) inside = (PetscBool)(inside && gi[d] < g->N[d] / 2);
        a[i + g->xm[0] * (j + g->xm[1] * k)] = inside ? rough : c0 + eta * rough;
      }
  PetscCall(VecRestoreArray(F, &a));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Max |a - b| over the distributed vector a and the one-rank vector b of the same global grid. */
static PetscErrorCode MaxDiffSerial(Grid *gp, Vec a, Vec b, PetscReal *diff)
{
  const PetscScalar *p, *s;

  PetscFunctionBeginUser;
  *diff = 0;
  PetscCall(VecGetArrayRead(a, &p));
  PetscCall(VecGetArrayRead(b, &s));
  for (PetscInt k = 0; k < gp->xm[2]; k++)
    for (PetscInt j = 0; j < gp->xm[1]; j++)
      for (PetscInt i = 0; i < gp->xm[0]; i++) {
        PetscReal sv = s[gp->xs[0] + i + gp->N[0] * (gp->xs[1] + j + gp->N[1] * (gp->xs[2] + k))];
        *diff        = PetscMax(*diff, PetscAbsReal(sv - p[i + gp->xm[0] * (j + gp->xm[1] * k)]));
      }
  PetscCall(VecRestoreArrayRead(a, &p));
  PetscCall(VecRestoreArrayRead(b, &s));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, diff, 1, MPIU_REAL, MPIU_MAX, gp->comm));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Lines along d that miss the rough box of FillMasked. */
static PetscInt LinesOutsideBox(const Grid *g, PetscInt d)
{
  PetscInt all = 1, box = 1;
  for (int e = 0; e < g->dim; e++)
    if (e != d) all *= g->N[e], box *= g->N[e] / 2;
  return all - box;
}

/* One derivative with and without the skip (one rank) and with it on all ranks. exact: no line
 * varies but by round-off, so skipping must not change a bit; otherwise by at most the skipped
 * lines' derivatives. The skipped count must be what the parity rule says. */
static PetscErrorCode SkipLinesCase(Diff *Dp, Diff *Ds, Diff *Doff, Vec Fp, Vec Fs, const PetscInt par[3], PetscInt d, PetscInt order, PetscReal c0, PetscReal eta, Vec ap, Vec as, Vec aoff, PetscBool *ok, PetscReal *worst, PetscReal *ranks)
{
  Grid     *gs = Ds->grid;
  PetscInt  before = (PetscInt)Ds->nskipped[d], want = par[d] < 0 && c0 != 0 ? 0 : LinesOutsideBox(gs, d);
  PetscReal diff, bound = 2 * eta * 16 / PetscPowReal(gs->h[d], (PetscReal)order);

  PetscFunctionBeginUser;
  PetscCall(DiffApply(Doff, Fs, par, d, order, aoff));
  PetscCall(DiffApply(Ds, Fs, par, d, order, as));
  PetscCall(DiffApply(Dp, Fp, par, d, order, ap));
  PetscCall(MaxDiffSerial(Dp->grid, ap, as, &diff));
  *ranks = PetscMax(*ranks, diff);
  PetscCall(VecAXPY(aoff, -1.0, as));
  PetscCall(VecNorm(aoff, NORM_INFINITY, &diff));
  *worst = PetscMax(*worst, diff);
  if (diff > (eta == 0 ? 0 : bound) || (PetscInt)Ds->nskipped[d] - before != want) *ok = PETSC_FALSE;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The next distributed grids are split along direction d only (one rank: no effect). */
static PetscErrorCode SplitAlong(PetscInt d)
{
  const char *keys[3] = {"-da_processors_x", "-da_processors_y", "-da_processors_z"};
  PetscMPIInt size;
  char        val[16];

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  PetscCall(PetscSNPrintf(val, sizeof val, "%d", size));
  for (PetscInt e = 0; e < 3; e++) {
    if (e == d) PetscCall(PetscOptionsSetValue(NULL, keys[e], val));
    else PetscCall(PetscOptionsClearValue(NULL, keys[e]));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Derivatives of masked fields, every direction, order and parity along it: constant lines are
 * skipped, odd lines holding a nonzero constant are not, and the distributed grid, split along
 * split (through the rough box's edge, so one rank alone sees a constant half-line), decides as
 * one rank does. */
static PetscErrorCode SkipLinesLayout(PetscInt dim, PetscInt split)
{
  const PetscReal tau = 1e-6; /* large, so a wrong decision would show far above round-off */
  const PetscReal cases[3][2] = {{0.7, 0}, {0, 0}, {0.7, 1e-3 * tau}};
  const char     *ax[2][3] = {{"x", "y", "z"}, {"r", "z", ""}};
  PetscInt        N[3] = {dim == 2 ? 40 : 20, dim == 2 ? 40 : 20, 20};
  PetscReal       L[3] = {40, 20, 10};
  Grid            gp, gs;
  Diff            Dp, Ds, Doff;
  Vec             Fp, Fs, ap, as, aoff;

  PetscFunctionBeginUser;
  PetscCall(SplitAlong(split));
  PetscCall(GridCreate(PETSC_COMM_WORLD, dim, (PetscBool)(dim == 2), N, L, world_layout, &gp));
  PetscCall(GridCreate(PETSC_COMM_SELF, dim, (PetscBool)(dim == 2), N, L, NULL, &gs));
  PetscCall(DiffCreate(&gp, FD_C4, &Dp));
  PetscCall(DiffCreate(&gs, FD_C4, &Ds));
  PetscCall(DiffCreate(&gs, FD_C4, &Doff));
  PetscCall(DiffSetSkipBulk(&Dp, tau));
  PetscCall(DiffSetSkipBulk(&Ds, tau));
  PetscCall(DMCreateGlobalVector(gp.da, &Fp));
  PetscCall(DMCreateGlobalVector(gs.da, &Fs));
  PetscCall(VecDuplicate(Fp, &ap));
  PetscCall(VecDuplicate(Fs, &as));
  PetscCall(VecDuplicate(Fs, &aoff));
  for (int c = 0; c < 3; c++) {
    PetscBool ok = PETSC_TRUE;
    PetscReal worst = 0, ranks = 0;
    PetscCall(FillMasked(&gp, cases[c][0], cases[c][1], Fp));
    PetscCall(FillMasked(&gs, cases[c][0], cases[c][1], Fs));
    for (PetscInt d = 0; d < dim; d++)
      for (PetscInt order = 1; order <= 2; order++)
        for (int pc = 0; pc < 2; pc++) {
          PetscInt par[3] = {1, 1, 1};
          par[d] = pc ? -1 : 1;
          par[(d + 1) % dim] = pc ? 1 : -1;
          PetscCall(SkipLinesCase(&Dp, &Ds, &Doff, Fp, Fs, par, d, order, cases[c][0], cases[c][1], ap, as, aoff, &ok, &worst, &ranks));
        }
    Check((PetscBool)(ok && ranks < 1e-12), "skip lines %s bulk %.1f%+.0e x noise, every direction, order, parity: skipped lines as the parity rule says, |skip - no skip| %.1e (need %s); %d x %d x %d ranks (split along %s) = 1 rank to %.1e (need < 1e-12)", dim == 2 ? "r-z" : "3D ", (double)cases[c][0], (double)cases[c][1], (double)worst, cases[c][1] == 0 ? "0, bit for bit" : "<= 32 noise / h^order", gp.P[0], gp.P[1], gp.P[2], ax[dim == 2][split], (double)ranks);
  }
  PetscCall(VecDestroy(&Fp));
  PetscCall(VecDestroy(&Fs));
  PetscCall(VecDestroy(&ap));
  PetscCall(VecDestroy(&as));
  PetscCall(VecDestroy(&aoff));
  PetscCall(DiffDestroy(&Dp));
  PetscCall(DiffDestroy(&Ds));
  PetscCall(DiffDestroy(&Doff));
  PetscCall(GridDestroy(&gp));
  PetscCall(GridDestroy(&gs));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestSkipLines(void)
{
  PetscFunctionBeginUser;
  for (PetscInt dim = 2; dim <= 3; dim++)
    for (PetscInt split = 0; split < dim; split++) PetscCall(SkipLinesLayout(dim, split));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* A small sphere in a big box: most lines run through bulk. */
typedef struct {
  const char *name;
  PetscInt    dim;
  PetscReal   L[3], h, center[3], R, m;
  PetscBool   sym[3];
} SkipScene;

#define SKIP_STEPS 10
/* the residual's round-off floor, times sqrt(the box's weighted volume) / h^4: src/path/trace.c's,
 * which a traced point's tolerance stops at (tools/report/2026-12-21-residual-floor.md) */
#define SKIP_FLOOR 5e-16
#define SKIP_NOISE 3e-13

typedef struct {
  Energies   e0, e1;              /* initial field; after the steps */
  PetscReal  res[SKIP_STEPS];     /* residual norm of every step */
  PetscReal *phi;                 /* the final field, whole grid on every rank */
  PetscReal  skipped;             /* fraction of line solves skipped */
  PetscReal  dmu;                 /* |mu with the skip - mu without|_W, the field plus SKIP_NOISE */
} SkipRun;

static PetscErrorCode SkipSceneFill(const SkipScene *c, Scene *s)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(s, sizeof *s));
  s->geometry = c->dim == 2 ? GEOM_AXISYMMETRIC : GEOM_CARTESIAN;
  s->dim = c->dim, s->fd = FD_C4, s->kG = -1, s->m = c->m, s->quadrature = QUAD_CORRECTED;
  for (int d = 0; d < 3; d++) {
    s->domain[d]   = d < c->dim ? c->L[d] : 1;
    s->cells[d]    = d < c->dim ? (PetscInt)(c->L[d] / c->h + 0.5) : 1;
    s->symmetry[d] = c->sym[d];
    s->shapes[0].center[d] = c->center[d];
  }
  s->nshapes = 1, s->shapes[0].type = SHAPE_SPHERE, s->shapes[0].radius[0] = c->R;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The whole field on every rank (a sum of zero-padded blocks is exact). */
static PetscErrorCode GatherField(Grid *g, Vec v, PetscReal **full)
{
  const PetscScalar *a;
  PetscInt           n = g->N[0] * g->N[1] * g->N[2];

  PetscFunctionBeginUser;
  PetscCall(PetscCalloc1(n, full));
  PetscCall(VecGetArrayRead(v, &a));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) (*full)[g->xs[0] + i + g->N[0] * (g->xs[1] + j + g->N[1] * (g->xs[2] + k))] = a[i + g->xm[0] * (j + g->xm[1] * k)];
  PetscCall(VecRestoreArrayRead(v, &a));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, *full, (PetscMPIInt)n, MPIU_REAL, MPIU_SUM, g->comm));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* |mu(tau) - mu(0)|_W at phi: what the skip puts under the residual, which Newton cannot get below */
static PetscErrorCode ResidualDifference(EnergyModel *em, Diff *D, Vec phi, PetscReal tau, PetscReal *dmu)
{
  Derivatives dv;
  Energies    e;
  Vec         mu;

  PetscFunctionBeginUser;
  PetscCall(DerivativesCreate(em, &dv));
  PetscCall(VecDuplicate(phi, &mu));
  PetscCall(DiffSetSkipBulk(D, 0));
  PetscCall(DerivativesEvaluate(em, phi, &dv, &e));
  PetscCall(VecCopy(dv.muE, mu));
  PetscCall(DiffSetSkipBulk(D, tau));
  PetscCall(DerivativesEvaluate(em, phi, &dv, &e));
  PetscCall(VecAXPY(mu, -1, dv.muE));
  PetscCall(ModelInner(em, mu, mu, dmu));
  *dmu = PetscSqrtReal(*dmu);
  PetscCall(VecDestroy(&mu));
  PetscCall(DerivativesDestroy(&dv));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The same at phi plus the noise a Newton solve leaves in the bulk (lines that vary by 1e-13 to
 * 7e-13 in the saddles of tools/report/2026-12-21-residual-floor.md): a threshold above it skips
 * those lines, and their error sums over the bulk. */
static PetscErrorCode NoisyResidualDifference(const Scene *s, Grid *g, EnergyModel *em, Diff *D, Vec phi, PetscReal tau, PetscReal *dmu)
{
  Scene noisy = *s;
  Vec   x;

  PetscFunctionBeginUser;
  noisy.noise = SKIP_NOISE, noisy.noise_seed = 7;
  PetscCall(VecDuplicate(phi, &x));
  PetscCall(VecCopy(phi, x));
  PetscCall(NoiseAdd(&noisy, g, x));
  PetscCall(ResidualDifference(em, D, x, tau, dmu));
  PetscCall(VecDestroy(&x));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Energies of the scene's field, then SKIP_STEPS constrained relaxation steps as vesicle relax
 * takes them (augmented Lagrangian on A and V with the default penalties, dt 0.8). */
static PetscErrorCode SkipRelax(const SkipScene *c, MPI_Comm comm, PetscReal tau, SkipRun *out)
{
  Scene       s;
  Grid        g;
  Diff        D;
  EnergyModel em;
  StepContext ctx;
  StepOptions so = {&StepStabilized, 0.8, 1, 1.5, PETSC_FALSE, SOLVER_PFMG, 1e-10, 1e-3, 0, {0}};
  Image       im;
  PetscReal   sA, sV;

  PetscFunctionBeginUser;
  PetscCall(SkipSceneFill(c, &s));
  PetscCall(GridCreate(comm, s.dim, (PetscBool)(s.dim == 2), s.cells, s.domain, world_layout, &g));
  PetscCall(DiffCreate(&g, FD_C4, &D));
  PetscCall(DiffSetSkipBulk(&D, tau));
  PetscCall(EnergyModelCreate(&g, &D, &s, &em));
  PetscCall(StepContextCreate(&em, &so, "test", &ctx));
  PetscCall(ImageCreate(ctx.R, 0, &im));
  PetscCall(ShapesFillField(&s, &g, im.phi));
  PetscCall(EnergyEvaluate(&em, im.phi, &out->e0));
  PetscCall(StepConstraintScale(&ctx, &im, &sA, &sV));
  im.con.method = CONSTRAINT_AUGMENTED, im.con.area = im.con.volume = PETSC_TRUE;
  im.con.A0 = out->e0.A, im.con.V0 = out->e0.V, im.con.M1 = 0.5 / sA, im.con.M2 = 1 / sV;
  for (int n = 0; n < SKIP_STEPS; n++) {
    PetscCall(StepTake(&ctx, &im, &(StepAsk){.role = STEP_FREE}));
    out->res[n] = im.resnorm;
  }
  PetscCall(StepEvaluate(&ctx, &im));
  out->e1 = im.e;
  PetscCall(GatherField(&g, im.phi, &out->phi));
  PetscInt64 lines = 0, skipped = 0;
  for (PetscInt d = 0; d < g.dim; d++) lines += D.nlines[d], skipped += D.nskipped[d];
  out->skipped = lines ? (PetscReal)skipped / (PetscReal)lines : 0;
  PetscCall(NoisyResidualDifference(&s, &g, &em, &D, im.phi, tau, &out->dmu));
  PetscCall(ImageDestroy(&im));
  PetscCall(StepContextDestroy(&ctx));
  PetscCall(EnergyModelDestroy(&em));
  PetscCall(DiffDestroy(&D));
  PetscCall(GridDestroy(&g));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Largest relative differences of E_B, E_G, A, V of the initial field [0] and after the steps
 * [1], of the residual norms [2], and the largest difference of the final fields [3]. */
static void SkipCompare(const SkipRun *a, const SkipRun *b, PetscInt n, PetscReal diff[4])
{
  const Energies *ea[2] = {&a->e0, &a->e1}, *eb[2] = {&b->e0, &b->e1};

  for (int t = 0; t < 4; t++) diff[t] = 0;
  for (int t = 0; t < 2; t++) {
    PetscReal x[4] = {ea[t]->EB, ea[t]->EG, ea[t]->A, ea[t]->V}, y[4] = {eb[t]->EB, eb[t]->EG, eb[t]->A, eb[t]->V};
    for (int k = 0; k < 4; k++) diff[t] = PetscMax(diff[t], PetscAbsReal(x[k] - y[k]) / PetscAbsReal(y[k]));
  }
  for (int k = 0; k < SKIP_STEPS; k++) diff[2] = PetscMax(diff[2], PetscAbsReal(a->res[k] - b->res[k]) / b->res[k]);
  for (PetscInt i = 0; i < n; i++) diff[3] = PetscMax(diff[3], PetscAbsReal(a->phi[i] - b->phi[i]));
}

static PetscReal MaxOf(const PetscReal *v, int n)
{
  PetscReal m = 0;
  for (int i = 0; i < n; i++) m = PetscMax(m, v[i]);
  return m;
}

/* Skipping on = off for energies and relaxation steps at the default threshold, on one rank and
 * on all; all ranks = 1 rank with skipping. The relaxation's rank dependence is not round-off
 * even without skipping (hypre's PCG iterates depend on the partition, and the multiplier update
 * M1 (A - A0) cancels digits), so there the skip must only add nothing to it. */
static PetscErrorCode TestSkipModel(void)
{
  const SkipScene scenes[] = {
    {"r-z sphere R 8 in 60 x 120, h 1/2, m 0.05", 2, {60, 120, 0}, 0.5, {0, 60, 0}, 8, 0.05, {0, 0, 0}},
    {"3D octant sphere R 8 in 40^3, h 1, m 0.05", 3, {40, 40, 40}, 1, {0, 0, 0}, 8, 0.05, {1, 1, 1}},
  };
  PetscReal   tau;
  const char *ax[2][3] = {{"x", "y", "z"}, {"r", "z", ""}};

  PetscFunctionBeginUser;
  /* the program's default, from its key table */
  OptionsSetTable(VesicleKeys, VesicleKeyCount, "energy", NULL);
  PetscCall(OptGetReal(PETSC_COMM_WORLD, "-skip_bulk", &tau, NULL));
  for (size_t c = 0; c < sizeof scenes / sizeof scenes[0]; c++) {
    const SkipScene *sc = &scenes[c];
    SkipRun          off, on;
    PetscReal        d1[4];
    PetscInt         n = 1;
    for (int d = 0; d < sc->dim; d++) n *= (PetscInt)(sc->L[d] / sc->h + 0.5);
    PetscCall(SkipRelax(sc, PETSC_COMM_SELF, 0, &off));
    PetscCall(SkipRelax(sc, PETSC_COMM_SELF, tau, &on));
    SkipCompare(&on, &off, n, d1);
    Check((PetscBool)(on.skipped > 0.4 && MaxOf(d1, 4) < 1e-10), "skip %s, tau %g: %.0f%% of line solves skipped (need > 40%%); on = off for E_B E_G A V before and after %d relaxation steps, every step's residual norm, phi: %.1e (need < 1e-10)", sc->name, (double)tau, (double)(100 * on.skipped), SKIP_STEPS, (double)MaxOf(d1, 4));
    PetscReal vol = sc->dim == 2 ? PETSC_PI * sc->L[0] * sc->L[0] * sc->L[1] : sc->L[0] * sc->L[1] * sc->L[2];
    for (int d = 0; d < sc->dim; d++) vol *= sc->sym[d] ? 2 : 1;
    PetscReal floor = SKIP_FLOOR * PetscSqrtReal(vol) / PetscPowReal(sc->h, 4);
    Check((PetscBool)(on.dmu <= floor), "skip %s, tau %g: the residual of the relaxed field plus a noise of %g, with the skip = without to %.1e (need <= the round-off floor %g sqrt(volume) / h^4 = %.1e)", sc->name, (double)tau, (double)SKIP_NOISE, (double)on.dmu, (double)SKIP_FLOOR, (double)floor);
    for (PetscInt split = 0; split < sc->dim; split++) {
      SkipRun   paroff, paron;
      PetscReal dp[4], rk[4], rk0[4];
      PetscCall(SplitAlong(split));
      PetscCall(SkipRelax(sc, PETSC_COMM_WORLD, 0, &paroff));
      PetscCall(SkipRelax(sc, PETSC_COMM_WORLD, tau, &paron));
      SkipCompare(&paron, &paroff, n, dp);
      SkipCompare(&paron, &on, n, rk);
      SkipCompare(&paroff, &off, n, rk0);
      PetscBool same = (PetscBool)(MaxOf(dp, 4) < 1e-10 && rk[0] < 1e-12);
      for (int t = 1; t < 4; t++) same = (PetscBool)(same && rk[t] <= rk0[t] + 1e-12);
      Check(same, "skip %s, split along %s: on = off %.1e (need < 1e-10); all ranks = 1 rank with skipping: energies %.1e (need < 1e-12), after the steps energies %.1e, residuals %.1e, phi %.1e, without skipping %.1e, %.1e, %.1e (need at most these + 1e-12)", sc->name, ax[sc->dim == 2][split], (double)MaxOf(dp, 4), (double)rk[0], (double)rk[1], (double)rk[2], (double)rk[3], (double)rk0[1], (double)rk0[2], (double)rk0[3]);
      PetscCall(PetscFree(paroff.phi));
      PetscCall(PetscFree(paron.phi));
    }
    PetscCall(PetscFree(off.phi));
    PetscCall(PetscFree(on.phi));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

int main(int argc, char **argv)
{
  const char *what = argc > 1 ? argv[1] : "";

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(GridLayoutFromOptions(world_layout));
  if (!strcmp(what, "orders")) PetscCall(TestOrders());
  else if (!strcmp(what, "transform")) PetscCall(TestTransform());
  else if (!strcmp(what, "ranks")) PetscCall(TestRanks());
  else if (!strcmp(what, "skip")) {
    PetscCall(TestSkipLines());
    PetscCall(TestSkipModel());
  } else SETERRQ(PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG, "usage: test_differences orders|transform|ranks|skip");
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%d passed, %d failed\n", counts.passed, counts.failed));
  PetscCall(PetscFinalize());
  return counts.failed ? 1 : 0;
}
