/* Checks of the line derivatives: observed orders on three grids for every parity case (walls,
 * axis, mixed derivatives next to walls), c4/e2 line solves against their modified-wavenumber
 * transforms to round-off, and distributed results against one-rank results.
 * usage: test_differences orders|transform|ranks */
#include "differences.h"
#include "checks.h"
#include <string.h>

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
  PetscCall(GridCreate(PETSC_COMM_WORLD, dim, axi, N, L, &g));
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
    PetscCall(GridCreate(PETSC_COMM_SELF, dim, (PetscBool)(dim == 2), N, L, &g));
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
    PetscCall(GridCreate(PETSC_COMM_WORLD, dim, (PetscBool)(dim == 2), N, L, &gp));
    PetscCall(GridCreate(PETSC_COMM_SELF, dim, (PetscBool)(dim == 2), N, L, &gs));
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

int main(int argc, char **argv)
{
  const char *what = argc > 1 ? argv[1] : "";

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  if (!strcmp(what, "orders")) PetscCall(TestOrders());
  else if (!strcmp(what, "transform")) PetscCall(TestTransform());
  else if (!strcmp(what, "ranks")) PetscCall(TestRanks());
  else SETERRQ(PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG, "usage: test_differences orders|transform|ranks");
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%d passed, %d failed\n", counts.passed, counts.failed));
  PetscCall(PetscFinalize());
  return counts.failed ? 1 : 0;
}
