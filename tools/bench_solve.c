/* bench_solve: cost and accuracy of the relaxation step's implicit solve (I - s Lap_2) u = f with
 * mirror walls, as the code runs it (hypre PCG, or -solver fft: the FFTW direct floor) against
 * PETSc CG on the same assembled matrix; it doubles as a check that all of them solve the same operator. */
#include "solve/helmholtz.h"
#include <HYPRE_utilities.h>
#include <petscksp.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* -da_processors_* of the command line, for the grids on PETSC_COMM_WORLD */
static PetscInt world_layout[3];

static const char help[] = "bench_solve [-quick] [-sizes_rz 80x66,160x132|none] [-sizes_3d 32,64|32x32x64|none]\n"
                           "  [-s S] [-dx H] [-tol T] [-repeats N] [-csv FILE] [-triad_csv FILE] [-triad_mb MB]\n"
                           "  times (I - s Lap_2) u = f with mirror walls; PETSc options take the prefixes gamg_, pjacobi_\n";

#define MAX_SIZES 16
#define NRHS      2
#define MAXIT     1000
/* bounds of the check, relative to -tol: the residual a converged PCG leaves, and the error
 * that residual allows at the condition numbers of the step's operator (1e-6 at the default) */
#define RES_FACTOR      10.0
#define ERR_FACTOR      100.0
#define DIRECT_RES_TOL  1e-10
#define TRIAD_REPEATS   5
#define TRIAD_BYTES     24

typedef struct {
  PetscInt dim, N[3];
} Size;

typedef struct {
  PetscReal s, dx, tol, triad_mb;
  PetscInt  repeats, nsizes[2];
  Size      sizes[2][MAX_SIZES]; /* [0] r-z, [1] 3D */
  char      csv[PETSC_MAX_PATH_LEN], triad_csv[PETSC_MAX_PATH_LEN];
} Config;

typedef enum { SOL_DIRECT, SOL_PFMG, SOL_SMG, SOL_JACOBI, SOL_GAMG, SOL_PJACOBI, SOL_COUNT } SolverId;
static const char *const SolverNames[SOL_COUNT] = {"fftw-direct", "hypre-pcg-pfmg", "hypre-pcg-smg", "hypre-pcg-jacobi", "petsc-cg-gamg", "petsc-cg-jacobi"};
static const char *const RhsNames[NRHS]         = {"smooth", "random"};
/* the project's Helmholtz type behind each of the first four */
static const HelmholtzSolver ProjectSolver[SOL_GAMG] = {SOLVER_FFT, SOLVER_PFMG, SOLVER_SMG, SOLVER_JACOBI};

typedef struct {
  const char *geometry, *solver, *rhs;
  char        grid[32];
  PetscInt    cells, its;                /* its < 0: a direct solve */
  PetscReal   setup_s, solve_s, rel_res, rel_err; /* rel_err < 0: no reference (more than one rank) */
  PetscBool   ok;
} Row;

typedef struct {
  Row     *rows;
  PetscInt n, cap;
} Table;

typedef struct {
  PetscInt    n; /* elements per array and rank */
  PetscMPIInt ranks;
  PetscReal   best_s, gbs;
} Triad;

typedef struct {
  Grid        g;
  const char *geometry;
  char        grid[32];
  PetscInt    cells;
  Mat         A;                          /* r_i (I - s Lap_2): every solver's residual is measured on it */
  Vec         f[NRHS], b[NRHS], ref[NRHS]; /* right-hand sides, their r-weighted form, direct solutions */
  Vec         u, tmp;
  PetscBool   have_ref;
} Problem;

typedef struct {
  SolverId  id;
  Helmholtz H; /* the project's solve: SOLVER_FFT is the direct floor */
  Mat       A;
  KSP       ksp;
} Solver;

/* ---------------------------------------------------------------- options */

static PetscErrorCode ParseSizes(const char *key, const char *text, PetscInt dim, Size *out, PetscInt *n)
{
  const char *p = text;

  PetscFunctionBeginUser;
  *n = 0;
  if (!strcmp(text, "none")) PetscFunctionReturn(PETSC_SUCCESS);
  while (*p) {
    Size     sz    = {dim, {1, 1, 1}};
    PetscInt ncomp = 0;
    PetscCheck(*n < MAX_SIZES, PETSC_COMM_WORLD, PETSC_ERR_USER_INPUT, "%s: at most %d sizes", key, MAX_SIZES);
    for (;;) {
      char *end;
      long  v = strtol(p, &end, 10);
      PetscCheck(end != p && v >= GRID_MIN_CELLS_PER_RANK && ncomp < dim, PETSC_COMM_WORLD, PETSC_ERR_USER_INPUT, "%s: expected sizes like %s, got '%s'", key, dim == 2 ? "80x66,160x132" : "32,64 or 32x32x64", text);
      sz.N[ncomp++] = (PetscInt)v;
      p             = end;
      if (*p != 'x') break;
      p++;
    }
    if (dim == 3 && ncomp == 1) sz.N[1] = sz.N[2] = sz.N[0]; /* a cube */
    PetscCheck(ncomp == dim || (dim == 3 && ncomp == 1), PETSC_COMM_WORLD, PETSC_ERR_USER_INPUT, "%s: '%s' needs %" PetscInt_FMT " cell counts per size", key, text, dim);
    PetscCheck(*p == ',' || !*p, PETSC_COMM_WORLD, PETSC_ERR_USER_INPUT, "%s: unexpected '%c' in '%s'", key, *p, text);
    if (*p) p++;
    out[(*n)++] = sz;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode ConfigLoad(Config *c)
{
  /* -quick keeps the ctest check well under 10 s; the defaults are the project's scenes (h = eps / 2) */
  const char *const keys[2] = {"-sizes_rz", "-sizes_3d"}, *defaults[2][2] = {{"80x66,160x132,320x264", "40x33,60x50,80x66"}, {"32,64,128", "16,24,32"}};
  PetscBool         quick = PETSC_FALSE;
  char              text[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(c, sizeof *c));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-quick", &quick, NULL));
  c->s        = PetscSqrtReal(1.5 * 0.8 * 1.0 * 3.0 / (2.0 * PetscSqrtReal(2.0))); /* beta dt M c of the relax defaults */
  c->dx       = 0.5;
  c->tol      = 1e-8;
  c->repeats  = quick ? 3 : 5;
  c->triad_mb = 80;
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-s", &c->s, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-dx", &c->dx, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-tol", &c->tol, NULL));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-repeats", &c->repeats, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-triad_mb", &c->triad_mb, NULL));
  PetscCheck(c->s > 0 && c->dx > 0 && c->tol > 0 && c->tol < 1 && c->repeats > 0 && c->triad_mb > 0, PETSC_COMM_WORLD, PETSC_ERR_USER_INPUT, "-s, -dx, -repeats and -triad_mb must be positive and -tol in (0, 1)");
  for (int g = 0; g < 2; g++) {
    PetscCall(PetscStrncpy(text, defaults[g][quick ? 1 : 0], sizeof text));
    PetscCall(PetscOptionsGetString(NULL, NULL, keys[g], text, sizeof text, NULL));
    PetscCall(ParseSizes(keys[g], text, g ? 3 : 2, c->sizes[g], &c->nsizes[g]));
  }
  PetscCall(PetscOptionsGetString(NULL, NULL, "-csv", c->csv, sizeof c->csv, NULL));
  PetscCall(PetscOptionsGetString(NULL, NULL, "-triad_csv", c->triad_csv, sizeof c->triad_csv, NULL));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* ---------------------------------------------------------------- timing and bandwidth */

/* Every rank starts together and the slowest one counts: that is the step's wall time. */
static PetscErrorCode TimerStart(MPI_Comm comm, double *t0)
{
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Barrier(comm));
  *t0 = MPI_Wtime();
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TimerStop(MPI_Comm comm, double t0, PetscReal *elapsed)
{
  double local = MPI_Wtime() - t0, slowest;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Allreduce(&local, &slowest, 1, MPI_DOUBLE, MPI_MAX, comm));
  *elapsed = (PetscReal)slowest;
  PetscFunctionReturn(PETSC_SUCCESS);
}

static void TriadKernel(PetscInt n, PetscReal *restrict a, const PetscReal *restrict b, const PetscReal *restrict c, PetscReal q)
{
  for (PetscInt i = 0; i < n; i++) a[i] = b[i] + q * c[i];
}

/* The roofline: all ranks stream at once, so the figure is the node's aggregate bandwidth. */
static PetscErrorCode TriadMeasure(MPI_Comm comm, PetscReal mb, Triad *tr)
{
  PetscReal *a, *b, *c, q = 3.0;
  PetscInt   n = (PetscInt)(mb * 1e6 / sizeof(PetscReal));

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(comm, &tr->ranks));
  PetscCall(PetscMalloc1(n, &a));
  PetscCall(PetscMalloc1(n, &b));
  PetscCall(PetscMalloc1(n, &c));
  for (PetscInt i = 0; i < n; i++) a[i] = 0, b[i] = 1, c[i] = 2; /* first touch outside the timing */
  tr->n      = n;
  tr->best_s = PETSC_MAX_REAL;
  for (int rep = 0; rep < TRIAD_REPEATS; rep++) {
    double    t0;
    PetscReal t;
    PetscCall(TimerStart(comm, &t0));
    TriadKernel(n, a, b, c, q);
    PetscCall(TimerStop(comm, t0, &t));
    tr->best_s = PetscMin(tr->best_s, t);
  }
  /* reading the result keeps the stores from being optimised away */
  PetscCheck(a[n / 2] == 1 + q * 2, PETSC_COMM_SELF, PETSC_ERR_PLIB, "triad result is wrong");
  tr->gbs = (PetscReal)TRIAD_BYTES * (PetscReal)n * tr->ranks / tr->best_s / 1e9;
  PetscCall(PetscFree(a));
  PetscCall(PetscFree(b));
  PetscCall(PetscFree(c));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* ---------------------------------------------------------------- the problem */

static MatStencil Cell(const PetscInt p[3])
{
  MatStencil m = {0, 0, 0, 0};
  m.i = p[0], m.j = p[1], m.k = p[2];
  return m;
}

/* r_i (I - s Lap_2) (r-z) or I - s Lap_2 (3D), zero-flux walls, written out independently of
 * helmholtz.c: the residual of the hypre solutions on this matrix is what shows both are the same. */
static PetscErrorCode AssembleOperator(Grid *g, PetscReal s, Mat *A)
{
  PetscFunctionBeginUser;
  PetscCall(DMCreateMatrix(g->da, A));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscInt    p[3] = {g->xs[0] + i, g->xs[1] + j, g->xs[2] + k}, nc = 1;
        PetscReal   w    = g->axisymmetric ? g->x[0][i] : 1;
        MatStencil  row = Cell(p), col[7];
        PetscScalar v[7];
        v[0] = w, col[0] = row;
        for (PetscInt d = 0; d < g->dim; d++)
          for (int side = 0; side < 2; side++) {
            PetscInt q[3] = {p[0], p[1], p[2]};
            q[d] += side ? 1 : -1;
            if (q[d] < 0 || q[d] >= g->N[d]) continue; /* a wall: no flux */
            PetscReal face = g->axisymmetric && d == 0 ? (p[0] + side) * g->h[0] : w;
            PetscReal a    = s * face / (g->h[d] * g->h[d]);
            v[0] += a;
            v[nc] = -a, col[nc++] = Cell(q);
          }
        PetscCall(MatSetValuesStencil(*A, 1, &row, nc, col, v, INSERT_VALUES));
      }
  PetscCall(MatAssemblyBegin(*A, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(*A, MAT_FINAL_ASSEMBLY));
  PetscCall(MatSetOption(*A, MAT_SPD, PETSC_TRUE));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The splitmix64 finaliser of the global cell index: the same field on any number of ranks. */
static PetscReal HashUniform(uint64_t key)
{
  uint64_t z = key + 0x9E3779B97F4A7C15ull;
  z          = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z          = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return (PetscReal)(z >> 11) * 0x1.0p-53;
}

/* smooth: a vesicle-like phase field (a sphere on the axis and the lower wall, radius 0.35 of the
 * box); random: every wavelength down to the grid scale, which the multigrid smoother must handle. */
static PetscErrorCode FillRhs(Grid *g, Vec smooth, Vec random)
{
  PetscScalar *a, *b;
  PetscReal    R = PetscMin(g->L[0], g->L[1]);

  PetscFunctionBeginUser;
  if (g->dim == 3) R = PetscMin(R, g->L[2]);
  R *= 0.35;
  PetscCall(VecGetArray(smooth, &a));
  PetscCall(VecGetArray(random, &b));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscInt  c  = i + g->xm[0] * (j + g->xm[1] * k);
        PetscReal r2 = g->x[0][i] * g->x[0][i] + g->x[1][j] * g->x[1][j] + (g->dim == 3 ? g->x[2][k] * g->x[2][k] : 0);
        uint64_t  gi = (uint64_t)(g->xs[0] + i) + (uint64_t)g->N[0] * ((uint64_t)(g->xs[1] + j) + (uint64_t)g->N[1] * (uint64_t)(g->xs[2] + k));
        a[c]         = PetscTanhReal((R - PetscSqrtReal(r2)) / PetscSqrtReal(2.0));
        b[c]         = 2 * HashUniform(gi) - 1;
      }
  PetscCall(VecRestoreArray(smooth, &a));
  PetscCall(VecRestoreArray(random, &b));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* b = r_i f: the right-hand side of the symmetric (r-weighted) system the PETSc solvers see. */
static PetscErrorCode RowWeight(Grid *g, Vec f, Vec b)
{
  const PetscScalar *a;
  PetscScalar       *y;
  PetscInt           lines = g->nlocal / g->xm[0];

  PetscFunctionBeginUser;
  PetscCall(VecGetArrayRead(f, &a));
  PetscCall(VecGetArray(b, &y));
  for (PetscInt l = 0; l < lines; l++)
    for (PetscInt i = 0; i < g->xm[0]; i++) y[l * g->xm[0] + i] = a[l * g->xm[0] + i] * (g->axisymmetric ? g->x[0][i] : 1);
  PetscCall(VecRestoreArray(b, &y));
  PetscCall(VecRestoreArrayRead(f, &a));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode ProblemCreate(MPI_Comm comm, const Config *cfg, const Size *sz, Problem *p)
{
  PetscReal   L[3];
  PetscMPIInt size;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(p, sizeof *p));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  for (int d = 0; d < 3; d++) L[d] = sz->N[d] * cfg->dx;
  PetscCall(GridCreate(comm, sz->dim, (PetscBool)(sz->dim == 2), sz->N, L, world_layout, &p->g));
  p->geometry = sz->dim == 2 ? "rz" : "3d";
  p->cells    = sz->N[0] * sz->N[1] * sz->N[2];
  if (sz->dim == 2) PetscCall(PetscSNPrintf(p->grid, sizeof p->grid, "%" PetscInt_FMT "x%" PetscInt_FMT, sz->N[0], sz->N[1]));
  else PetscCall(PetscSNPrintf(p->grid, sizeof p->grid, "%" PetscInt_FMT "x%" PetscInt_FMT "x%" PetscInt_FMT, sz->N[0], sz->N[1], sz->N[2]));
  PetscCall(AssembleOperator(&p->g, cfg->s, &p->A));
  PetscCall(DMCreateGlobalVector(p->g.da, &p->u));
  PetscCall(VecDuplicate(p->u, &p->tmp));
  for (int r = 0; r < NRHS; r++) {
    PetscCall(VecDuplicate(p->u, &p->f[r]));
    PetscCall(VecDuplicate(p->u, &p->b[r]));
    PetscCall(VecDuplicate(p->u, &p->ref[r]));
  }
  PetscCall(FillRhs(&p->g, p->f[0], p->f[1]));
  for (int r = 0; r < NRHS; r++) PetscCall(RowWeight(&p->g, p->f[r], p->b[r]));
  p->have_ref = (PetscBool)(size == 1);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode ProblemDestroy(Problem *p)
{
  PetscFunctionBeginUser;
  for (int r = 0; r < NRHS; r++) {
    PetscCall(VecDestroy(&p->f[r]));
    PetscCall(VecDestroy(&p->b[r]));
    PetscCall(VecDestroy(&p->ref[r]));
  }
  PetscCall(VecDestroy(&p->u));
  PetscCall(VecDestroy(&p->tmp));
  PetscCall(MatDestroy(&p->A));
  PetscCall(GridDestroy(&p->g));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* ---------------------------------------------------------------- solvers */

/* The matrix is assembled again here so that the PETSc setup time, like hypre's, includes it. */
static PetscErrorCode KrylovCreate(Problem *p, const Config *cfg, Solver *sv)
{
  PC pc;

  PetscFunctionBeginUser;
  PetscCall(AssembleOperator(&p->g, cfg->s, &sv->A));
  PetscCall(KSPCreate(p->g.comm, &sv->ksp));
  PetscCall(KSPSetOptionsPrefix(sv->ksp, sv->id == SOL_GAMG ? "gamg_" : "pjacobi_"));
  PetscCall(KSPSetType(sv->ksp, KSPCG));
  PetscCall(KSPSetOperators(sv->ksp, sv->A, sv->A));
  /* the true residual's 2-norm, the criterion hypre's PCG uses with SetTwoNorm */
  PetscCall(KSPSetNormType(sv->ksp, KSP_NORM_UNPRECONDITIONED));
  PetscCall(KSPSetTolerances(sv->ksp, cfg->tol, PETSC_DEFAULT, PETSC_DEFAULT, MAXIT));
  PetscCall(KSPGetPC(sv->ksp, &pc));
  PetscCall(PCSetType(pc, sv->id == SOL_GAMG ? PCGAMG : PCJACOBI));
  PetscCall(KSPSetFromOptions(sv->ksp));
  PetscCall(KSPSetUp(sv->ksp));
  PetscCall(PCSetUp(pc));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode SolverCreate(Problem *p, const Config *cfg, SolverId id, Solver *sv)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(sv, sizeof *sv));
  sv->id = id;
  switch (id) {
  case SOL_DIRECT:
  case SOL_PFMG:
  case SOL_SMG:
  case SOL_JACOBI:
    PetscCall(HelmholtzCreate(&p->g, cfg->s, ProjectSolver[id], cfg->tol, MAXIT, &sv->H));
    break;
  default:
    PetscCall(KrylovCreate(p, cfg, sv));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* u = solution for right-hand side rhs; a solve that stops unconverged is left to the residual check. */
static PetscErrorCode SolverSolve(Problem *p, Solver *sv, PetscInt rhs, PetscInt *its)
{
  PetscFunctionBeginUser;
  switch (sv->id) {
  case SOL_DIRECT:
  case SOL_PFMG:
  case SOL_SMG:
  case SOL_JACOBI:
    PetscCall(HelmholtzSolve(&sv->H, p->f[rhs], p->u, its));
    if (sv->id == SOL_DIRECT) *its = -1; /* the table's mark of a direct solve */
    break;
  default:
    PetscCall(KSPSolve(sv->ksp, p->b[rhs], p->u));
    PetscCall(KSPGetIterationNumber(sv->ksp, its));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode SolverDestroy(Solver *sv)
{
  PetscFunctionBeginUser;
  PetscCall(HelmholtzDestroy(&sv->H));
  PetscCall(KSPDestroy(&sv->ksp));
  PetscCall(MatDestroy(&sv->A));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* ---------------------------------------------------------------- measurement */

static PetscErrorCode TableAdd(Table *t, const Row *r)
{
  PetscFunctionBeginUser;
  if (t->n == t->cap) {
    Row *grown;
    t->cap = t->cap ? 2 * t->cap : 64;
    PetscCall(PetscMalloc1(t->cap, &grown));
    if (t->n) PetscCall(PetscArraycpy(grown, t->rows, t->n));
    PetscCall(PetscFree(t->rows));
    t->rows = grown;
  }
  t->rows[t->n++] = *r;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Residual on the r-weighted system (what every solver's tolerance refers to) and the error
 * against the direct solution; the check is recorded, not raised, so the table still prints. */
static PetscErrorCode Accuracy(Problem *p, const Config *cfg, PetscInt rhs, Row *row)
{
  PetscReal nr, nb, ne, nu;

  PetscFunctionBeginUser;
  PetscCall(MatMult(p->A, p->u, p->tmp));
  PetscCall(VecAYPX(p->tmp, -1.0, p->b[rhs]));
  PetscCall(VecNorm(p->tmp, NORM_2, &nr));
  PetscCall(VecNorm(p->b[rhs], NORM_2, &nb));
  row->rel_res = nr / nb;
  row->rel_err = -1;
  if (p->have_ref) {
    PetscCall(VecWAXPY(p->tmp, -1.0, p->ref[rhs], p->u));
    PetscCall(VecNorm(p->tmp, NORM_2, &ne));
    PetscCall(VecNorm(p->ref[rhs], NORM_2, &nu));
    row->rel_err = ne / nu;
  }
  if (row->its < 0) row->ok = (PetscBool)(row->rel_res <= DIRECT_RES_TOL);
  else row->ok = (PetscBool)(row->rel_res <= RES_FACTOR * cfg->tol && row->rel_err <= ERR_FACTOR * cfg->tol);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Measure(Problem *p, const Config *cfg, SolverId id, Table *t)
{
  MPI_Comm  comm = p->g.comm;
  Solver    sv;
  double    t0;
  PetscReal setup;

  PetscFunctionBeginUser;
  PetscCall(PetscFPrintf(comm, PETSC_STDERR, "bench_solve: %s %s %s\n", p->geometry, p->grid, SolverNames[id]));
  PetscCall(TimerStart(comm, &t0));
  PetscCall(SolverCreate(p, cfg, id, &sv));
  PetscCall(TimerStop(comm, t0, &setup));
  for (PetscInt rhs = 0; rhs < NRHS; rhs++) {
    Row row;
    PetscCall(PetscMemzero(&row, sizeof row));
    row.geometry = p->geometry, row.solver = SolverNames[id], row.rhs = RhsNames[rhs], row.cells = p->cells, row.setup_s = setup;
    PetscCall(PetscStrncpy(row.grid, p->grid, sizeof row.grid));
    row.solve_s = PETSC_MAX_REAL;
    for (PetscInt rep = 0; rep < cfg->repeats; rep++) {
      PetscReal dt;
      PetscCall(TimerStart(comm, &t0));
      PetscCall(SolverSolve(p, &sv, rhs, &row.its));
      PetscCall(TimerStop(comm, t0, &dt));
      row.solve_s = PetscMin(row.solve_s, dt);
    }
    if (id == SOL_DIRECT) PetscCall(VecCopy(p->u, p->ref[rhs]));
    PetscCall(Accuracy(p, cfg, rhs, &row));
    PetscCall(TableAdd(t, &row));
  }
  PetscCall(SolverDestroy(&sv));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode MeasureGeometry(MPI_Comm comm, const Config *cfg, PetscInt geom, Table *t)
{
  PetscMPIInt size;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  for (PetscInt n = 0; n < cfg->nsizes[geom]; n++) {
    Problem p;
    PetscCall(ProblemCreate(comm, cfg, &cfg->sizes[geom][n], &p));
    /* the direct floor runs first: its solutions are every other solver's reference */
    for (int id = size > 1 ? SOL_PFMG : SOL_DIRECT; id < SOL_COUNT; id++) PetscCall(Measure(&p, cfg, (SolverId)id, t));
    PetscCall(ProblemDestroy(&p));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* ---------------------------------------------------------------- output */

static void FormatIts(const Row *r, char *s, size_t n)
{
  if (r->its < 0) snprintf(s, n, "-");
  else snprintf(s, n, "%d", (int)r->its);
}

static void FormatErr(const Row *r, char *s, size_t n)
{
  if (r->rel_err < 0) snprintf(s, n, "n/a");
  else snprintf(s, n, "%.1e", (double)r->rel_err);
}

static PetscErrorCode PrintMarkdown(MPI_Comm comm, const Config *cfg, const Table *t, const Triad *tr)
{
  PetscFunctionBeginUser;
  PetscCall(PetscPrintf(comm, "bench_solve: (I - s Lap_2) u = f, mirror walls; s = %.6g, cell size %g, tolerance %g (relative residual 2-norm), solve time best of %" PetscInt_FMT ", %d rank(s)\n\n", (double)cfg->s, (double)cfg->dx, (double)cfg->tol, cfg->repeats, tr->ranks));
  PetscCall(PetscPrintf(comm, "STREAM-like triad: %.2f GB/s (3 x %.0f MB per rank, best of %d, %d bytes per element, %d rank(s) at once)\n\n", (double)tr->gbs, (double)cfg->triad_mb, TRIAD_REPEATS, TRIAD_BYTES, tr->ranks));
  if (tr->ranks > 1) PetscCall(PetscPrintf(comm, "The FFTW direct floor runs on one rank only: skipped on %d ranks, so there is no error against it (n/a); the residual check remains.\n\n", tr->ranks));
  PetscCall(PetscPrintf(comm, "| geometry | grid | cells | rhs | solver | setup s | its | solve s | ns/cell | triads | rel. residual | rel. error vs direct | check |\n"));
  PetscCall(PetscPrintf(comm, "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n"));
  for (PetscInt i = 0; i < t->n; i++) {
    const Row *r = &t->rows[i];
    char       its[16], err[16];
    /* triads: the solve in units of one triad pass over the grid at the measured bandwidth */
    PetscReal  triads = r->solve_s / (TRIAD_BYTES * (PetscReal)r->cells / (tr->gbs * 1e9));
    FormatIts(r, its, sizeof its);
    FormatErr(r, err, sizeof err);
    PetscCall(PetscPrintf(comm, "| %s | %s | %" PetscInt_FMT " | %s | %s | %.3g | %s | %.3g | %.3g | %.3g | %.1e | %s | %s |\n", r->geometry, r->grid, r->cells, r->rhs, r->solver, (double)r->setup_s, its, (double)r->solve_s, (double)(r->solve_s * 1e9 / r->cells), (double)triads, (double)r->rel_res, err, r->ok ? "ok" : "FAIL"));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Per grid and right-hand side: the fastest iterative solve, and its cost against the direct floor. */
static PetscErrorCode PrintSummary(MPI_Comm comm, const Table *t)
{
  PetscFunctionBeginUser;
  PetscCall(PetscPrintf(comm, "\n"));
  for (PetscInt i = 0; i < t->n; i++) {
    const Row *direct = NULL, *best = NULL;
    if (i && !strcmp(t->rows[i].grid, t->rows[i - 1].grid) && !strcmp(t->rows[i].geometry, t->rows[i - 1].geometry)) continue;
    for (PetscInt rhs = 0; rhs < NRHS; rhs++) {
      direct = best = NULL;
      for (PetscInt j = i; j < t->n && !strcmp(t->rows[j].grid, t->rows[i].grid) && !strcmp(t->rows[j].geometry, t->rows[i].geometry); j++) {
        const Row *r = &t->rows[j];
        if (strcmp(r->rhs, RhsNames[rhs])) continue;
        if (r->its < 0) direct = r;
        else if (!best || r->solve_s < best->solve_s) best = r;
      }
      if (!best) continue;
      if (direct) PetscCall(PetscPrintf(comm, "%s %s %s: fastest iterative %s, %.3g s, %.1f x the direct floor (%.3g s)\n", t->rows[i].geometry, t->rows[i].grid, RhsNames[rhs], best->solver, (double)best->solve_s, (double)(best->solve_s / direct->solve_s), (double)direct->solve_s));
      else PetscCall(PetscPrintf(comm, "%s %s %s: fastest %s, %.3g s\n", t->rows[i].geometry, t->rows[i].grid, RhsNames[rhs], best->solver, (double)best->solve_s));
    }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode WriteCsv(MPI_Comm comm, const char *path, const Table *t)
{
  FILE *fp;

  PetscFunctionBeginUser;
  PetscCall(PetscFOpen(comm, path, "w", &fp));
  PetscCall(PetscFPrintf(comm, fp, "geometry,cells,solver,setup_s,its,solve_s,ns_per_cell,rel_error_vs_direct\n"));
  for (PetscInt i = 0; i < t->n; i++) {
    const Row *r = &t->rows[i];
    char       its[16] = "", err[32] = "";
    if (r->its >= 0) snprintf(its, sizeof its, "%d", (int)r->its);
    if (r->rel_err >= 0) snprintf(err, sizeof err, "%.6e", (double)r->rel_err);
    PetscCall(PetscFPrintf(comm, fp, "%s,%" PetscInt_FMT ",%s/%s,%.6e,%s,%.6e,%.6e,%s\n", r->geometry, r->cells, r->solver, r->rhs, (double)r->setup_s, its, (double)r->solve_s, (double)(r->solve_s * 1e9 / r->cells), err));
  }
  PetscCall(PetscFClose(comm, fp));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode WriteTriadCsv(MPI_Comm comm, const char *path, const Triad *tr)
{
  FILE *fp;

  PetscFunctionBeginUser;
  PetscCall(PetscFOpen(comm, path, "w", &fp));
  PetscCall(PetscFPrintf(comm, fp, "ranks,elements_per_rank,bytes_per_element,best_s,GB_per_s\n"));
  PetscCall(PetscFPrintf(comm, fp, "%d,%" PetscInt_FMT ",%d,%.6e,%.4f\n", tr->ranks, tr->n, TRIAD_BYTES, (double)tr->best_s, (double)tr->gbs));
  PetscCall(PetscFClose(comm, fp));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* ---------------------------------------------------------------- main */

static PetscErrorCode Run(MPI_Comm comm)
{
  Config   cfg;
  Triad    tr;
  Table    t     = {NULL, 0, 0};
  PetscInt fails = 0;

  PetscFunctionBeginUser;
  PetscCall(ConfigLoad(&cfg));
  for (int g = 0; g < 2; g++)
    for (PetscInt n = 0; n < cfg.nsizes[g]; n++) PetscCall(GridCheckLayout(comm, g ? 3 : 2, cfg.sizes[g][n].N, world_layout));
  PetscCall(TriadMeasure(comm, cfg.triad_mb, &tr)); /* first, before the solvers' memory is in use */
  for (PetscInt g = 0; g < 2; g++) PetscCall(MeasureGeometry(comm, &cfg, g, &t));
  PetscCall(PrintMarkdown(comm, &cfg, &t, &tr));
  PetscCall(PrintSummary(comm, &t));
  if (cfg.csv[0]) PetscCall(WriteCsv(comm, cfg.csv, &t));
  if (cfg.triad_csv[0]) PetscCall(WriteTriadCsv(comm, cfg.triad_csv, &tr));
  for (PetscInt i = 0; i < t.n; i++) fails += t.rows[i].ok ? 0 : 1;
  PetscCall(PetscFree(t.rows));
  PetscCheck(!fails, comm, PETSC_ERR_NOT_CONVERGED, "%" PetscInt_FMT " solve(s) missed the residual bound %g or differ from the direct solution by more than %g (FAIL rows above)", fails, RES_FACTOR * cfg.tol, ERR_FACTOR * cfg.tol);
  PetscFunctionReturn(PETSC_SUCCESS);
}

int main(int argc, char **argv)
{
  PetscErrorCode ierr;

  PetscCall(PetscInitialize(&argc, &argv, NULL, help));
  PetscCall(GridLayoutFromOptions(world_layout));
  PetscCall(HYPRE_Init());
  ierr = Run(PETSC_COMM_WORLD);
  HYPRE_Finalize();
  if (PetscFinalize()) return 1;
  return ierr ? 1 : 0;
}
