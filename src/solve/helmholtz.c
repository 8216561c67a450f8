/* hypre Struct assembly of r_i (I - s Lap_2) (r-z) or I - s Lap_2 (3D) with zero-flux walls:
 * the coupling across a wall or the axis (r_{-1/2} = 0) is simply absent, which is the mirror
 * rule for the second-order operator. PETSc 3.18's bridge to PFMG is 3D-only, hence the direct
 * use of hypre's Struct interface on the DMDA boxes. SOLVER_FFT solves in helmholtz_fft.c. */
#include "solve/helmholtz.h"

const char *const HelmholtzSolverNames[]   = {"pfmg", "smg", "jacobi", "fft", NULL};
const char *const HelmholtzSolverChoices[] = {"auto", "pfmg", "smg", "jacobi", "fft", NULL};

#define HypreCall(call) \
  do { \
    HYPRE_Int herr_ = (call); \
    PetscCheck(!herr_, PETSC_COMM_SELF, PETSC_ERR_LIB, "hypre error %d in %s", (int)herr_, #call); \
  } while (0)

/* c: the cell's diagonal coefficient (NULL: 1); the matrix is r_i (c_i - s Lap_2) */
static PetscErrorCode Assemble(Helmholtz *H, const PetscScalar *c)
{
  Grid     *g = H->grid;
  PetscInt  dim = g->dim, ns = 2 * dim + 1, n = g->nlocal;
  HYPRE_Int entries[7] = {0, 1, 2, 3, 4, 5, 6};
  double   *v;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(n * ns, &v));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscInt  idx[3] = {g->xs[0] + i, g->xs[1] + j, g->xs[2] + k}, cell = i + g->xm[0] * (j + g->xm[1] * k);
        double   *row    = v + ns * cell;
        PetscReal w      = H->rowscale[i];
        row[0]           = c ? w * c[cell] : w;
        for (PetscInt d = 0; d < dim; d++) {
          for (int side = 0; side < 2; side++) {
            PetscBool wall = side ? (PetscBool)(idx[d] == g->N[d] - 1) : (PetscBool)(idx[d] == 0);
            PetscReal face = w; /* r at the face in the radial direction of r-z, else the row weight */
            if (g->axisymmetric && d == 0) face = (idx[0] + (side ? 1.0 : 0.0)) * g->h[0];
            PetscReal a = wall ? 0 : H->s * face / (g->h[d] * g->h[d]);
            row[1 + 2 * d + side] = -a;
            row[0] += a;
          }
        }
      }
  HypreCall(HYPRE_StructMatrixSetBoxValues(H->A, H->lo, H->hi, (HYPRE_Int)ns, entries, v));
  HypreCall(HYPRE_StructMatrixAssemble(H->A));
  PetscCall(PetscFree(v));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode SetUpSolver(Helmholtz *H)
{
  MPI_Comm comm = H->grid->comm;

  PetscFunctionBeginUser;
  HypreCall(HYPRE_StructPCGCreate(comm, &H->pcg));
  HypreCall(HYPRE_StructPCGSetTol(H->pcg, H->tol));
  HypreCall(HYPRE_StructPCGSetMaxIter(H->pcg, (HYPRE_Int)H->maxit));
  HypreCall(HYPRE_StructPCGSetTwoNorm(H->pcg, 1));
  HypreCall(HYPRE_StructPCGSetRelChange(H->pcg, 0));
  switch (H->type) {
  case SOLVER_PFMG:
    HypreCall(HYPRE_StructPFMGCreate(comm, &H->pre));
    HypreCall(HYPRE_StructPFMGSetMaxIter(H->pre, 1));
    HypreCall(HYPRE_StructPFMGSetTol(H->pre, 0.0));
    HypreCall(HYPRE_StructPFMGSetZeroGuess(H->pre));
    HypreCall(HYPRE_StructPFMGSetRelaxType(H->pre, 1)); /* weighted Jacobi keeps Galerkin coarse operators */
    HypreCall(HYPRE_StructPFMGSetNumPreRelax(H->pre, 1));
    HypreCall(HYPRE_StructPFMGSetNumPostRelax(H->pre, 1));
    HypreCall(HYPRE_StructPCGSetPrecond(H->pcg, HYPRE_StructPFMGSolve, HYPRE_StructPFMGSetup, H->pre));
    break;
  case SOLVER_SMG:
    HypreCall(HYPRE_StructSMGCreate(comm, &H->pre));
    HypreCall(HYPRE_StructSMGSetMaxIter(H->pre, 1));
    HypreCall(HYPRE_StructSMGSetTol(H->pre, 0.0));
    HypreCall(HYPRE_StructSMGSetZeroGuess(H->pre));
    HypreCall(HYPRE_StructSMGSetNumPreRelax(H->pre, 1));
    HypreCall(HYPRE_StructSMGSetNumPostRelax(H->pre, 1));
    HypreCall(HYPRE_StructPCGSetPrecond(H->pcg, HYPRE_StructSMGSolve, HYPRE_StructSMGSetup, H->pre));
    break;
  case SOLVER_JACOBI:
    HypreCall(HYPRE_StructJacobiCreate(comm, &H->pre));
    HypreCall(HYPRE_StructJacobiSetMaxIter(H->pre, 2));
    HypreCall(HYPRE_StructJacobiSetTol(H->pre, 0.0));
    HypreCall(HYPRE_StructJacobiSetZeroGuess(H->pre));
    HypreCall(HYPRE_StructPCGSetPrecond(H->pcg, HYPRE_StructJacobiSolve, HYPRE_StructJacobiSetup, H->pre));
    break;
  case SOLVER_FFT:
    SETERRQ(comm, PETSC_ERR_PLIB, "the FFT solve has no hypre solver");
  }
  HypreCall(HYPRE_StructPCGSetup(H->pcg, H->A, H->b, H->x));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* First thing in HelmholtzCreate: the relax driver makes its folder only after the Stepper exists,
 * so a refused run writes nothing. */
static PetscErrorCode CheckRanks(Grid *g, HelmholtzSolver type)
{
  PetscMPIInt size;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(g->comm, &size));
  PetscCheck(type != SOLVER_FFT || size == 1, g->comm, PETSC_ERR_USER_INPUT, "-solver fft: runs on one rank; use pfmg, smg or jacobi with %d ranks", size);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode HelmholtzCreate(Grid *g, PetscReal s, HelmholtzSolver type, PetscReal tol, PetscInt maxit, Helmholtz *H)
{
  HYPRE_Int offs[7][3] = {{0, 0, 0}, {-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(H, sizeof *H));
  PetscCall(CheckRanks(g, type));
  H->grid = g, H->s = s, H->type = type, H->tol = tol, H->maxit = maxit;
  for (int d = 0; d < 3; d++) H->lo[d] = (HYPRE_Int)g->xs[d], H->hi[d] = (HYPRE_Int)(g->xs[d] + g->xm[d] - 1);
  PetscCall(PetscMalloc1(g->xm[0], &H->rowscale));
  for (PetscInt i = 0; i < g->xm[0]; i++) H->rowscale[i] = g->axisymmetric ? g->x[0][i] : 1.0;
  PetscCall(PetscMalloc1(g->nlocal, &H->buf));
  HypreCall(HYPRE_StructGridCreate(g->comm, (HYPRE_Int)g->dim, &H->hgrid));
  HypreCall(HYPRE_StructGridSetExtents(H->hgrid, H->lo, H->hi));
  HypreCall(HYPRE_StructGridAssemble(H->hgrid));
  HypreCall(HYPRE_StructStencilCreate((HYPRE_Int)g->dim, (HYPRE_Int)(2 * g->dim + 1), &H->stencil));
  for (HYPRE_Int e = 0; e < 2 * g->dim + 1; e++) HypreCall(HYPRE_StructStencilSetElement(H->stencil, e, offs[e]));
  HypreCall(HYPRE_StructMatrixCreate(g->comm, H->hgrid, H->stencil, &H->A));
  HypreCall(HYPRE_StructMatrixInitialize(H->A));
  PetscCall(Assemble(H, NULL));
  HypreCall(HYPRE_StructVectorCreate(g->comm, H->hgrid, &H->b));
  HypreCall(HYPRE_StructVectorCreate(g->comm, H->hgrid, &H->x));
  HypreCall(HYPRE_StructVectorInitialize(H->b));
  HypreCall(HYPRE_StructVectorInitialize(H->x));
  HypreCall(HYPRE_StructVectorAssemble(H->b));
  HypreCall(HYPRE_StructVectorAssemble(H->x));
  if (type == SOLVER_FFT) PetscCall(HelmholtzFFTCreate(g, s, &H->fft));
  else PetscCall(SetUpSolver(H));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static void DestroySolver(Helmholtz *H)
{
  if (H->pcg) HYPRE_StructPCGDestroy(H->pcg);
  if (H->pre) {
    if (H->type == SOLVER_PFMG) HYPRE_StructPFMGDestroy(H->pre);
    else if (H->type == SOLVER_SMG) HYPRE_StructSMGDestroy(H->pre);
    else HYPRE_StructJacobiDestroy(H->pre);
  }
  H->pcg = H->pre = NULL;
}

/* hypre's cycles keep the coarse operators of their set-up, so a new matrix gets a new solver */
PetscErrorCode HelmholtzSetDiagonal(Helmholtz *H, Vec c)
{
  const PetscScalar *a;

  PetscFunctionBeginUser;
  PetscCheck(H->type != SOLVER_FFT, H->grid->comm, PETSC_ERR_PLIB, "a cell-varying diagonal needs a multigrid solver, not the transform");
  PetscCall(VecGetArrayRead(c, &a));
  PetscCall(Assemble(H, a));
  PetscCall(VecRestoreArrayRead(c, &a));
  DestroySolver(H);
  PetscCall(SetUpSolver(H));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode HelmholtzDestroy(Helmholtz *H)
{
  PetscFunctionBeginUser;
  if (!H->grid) PetscFunctionReturn(PETSC_SUCCESS);
  DestroySolver(H);
  HYPRE_StructVectorDestroy(H->b);
  HYPRE_StructVectorDestroy(H->x);
  HYPRE_StructMatrixDestroy(H->A);
  HYPRE_StructStencilDestroy(H->stencil);
  HYPRE_StructGridDestroy(H->hgrid);
  PetscCall(PetscFree(H->rowscale));
  PetscCall(PetscFree(H->buf));
  PetscCall(HelmholtzFFTDestroy(&H->fft));
  H->grid = NULL;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* dst = src * rowscale (times) or src / rowscale, line by line: no index arithmetic per cell. */
static void ScaleRows(const Helmholtz *H, const PetscScalar *src, PetscScalar *dst, PetscBool times)
{
  PetscInt n0 = H->grid->xm[0], lines = H->grid->nlocal / n0;
  for (PetscInt l = 0; l < lines; l++)
    for (PetscInt i = 0; i < n0; i++) dst[l * n0 + i] = times ? src[l * n0 + i] * H->rowscale[i] : src[l * n0 + i] / H->rowscale[i];
}

PetscErrorCode HelmholtzSolve(Helmholtz *H, Vec f, Vec u, PetscInt *its)
{
  Grid              *g = H->grid;
  const PetscScalar *a;
  PetscScalar       *y;
  HYPRE_Int          n;

  PetscFunctionBeginUser;
  if (H->type == SOLVER_FFT) {
    PetscCall(HelmholtzFFTSolve(H->fft, f, u));
    *its = 1;
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  PetscCall(VecGetArrayRead(f, &a));
  ScaleRows(H, a, H->buf, PETSC_TRUE);
  PetscCall(VecRestoreArrayRead(f, &a));
  HypreCall(HYPRE_StructVectorSetBoxValues(H->b, H->lo, H->hi, H->buf));
  for (PetscInt c = 0; c < g->nlocal; c++) H->buf[c] = 0;
  HypreCall(HYPRE_StructVectorSetBoxValues(H->x, H->lo, H->hi, H->buf));
  HYPRE_Int herr = HYPRE_StructPCGSolve(H->pcg, H->A, H->b, H->x);
  /* a solve that stops at maxit raises the convergence flag; the step stays exact in the
   * correction form, so that one is logged through the iteration count, not fatal; any other
   * hypre error is */
  if (herr && HYPRE_CheckError(herr, HYPRE_ERROR_CONV)) {
    HYPRE_ClearError(HYPRE_ERROR_CONV);
    herr = HYPRE_GetError();
  }
  PetscCheck(!herr, PETSC_COMM_SELF, PETSC_ERR_LIB, "hypre error %d in the PCG solve of I - s Lap_2", (int)herr);
  HypreCall(HYPRE_StructPCGGetNumIterations(H->pcg, &n));
  HypreCall(HYPRE_StructVectorGetBoxValues(H->x, H->lo, H->hi, H->buf));
  PetscCall(VecGetArray(u, &y));
  for (PetscInt c = 0; c < g->nlocal; c++) y[c] = H->buf[c];
  PetscCall(VecRestoreArray(u, &y));
  *its = (PetscInt)n;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode HelmholtzLaplacian(Helmholtz *H, Vec x, Vec y)
{
  PetscFunctionBeginUser;
  PetscCall(HelmholtzApply(H, x, y));
  PetscCall(VecAYPX(y, -1.0, x));
  PetscCall(VecScale(y, 1.0 / H->s));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode HelmholtzPrecondition(Helmholtz *H, Vec f, Vec u)
{
  Grid              *g = H->grid;
  const PetscScalar *a;
  PetscScalar       *y;
  HYPRE_Int          herr = 0;
  PetscInt           its;

  PetscFunctionBeginUser;
  if (H->type == SOLVER_FFT) {
    PetscCall(HelmholtzSolve(H, f, u, &its));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  PetscCall(VecGetArrayRead(f, &a));
  ScaleRows(H, a, H->buf, PETSC_TRUE);
  PetscCall(VecRestoreArrayRead(f, &a));
  HypreCall(HYPRE_StructVectorSetBoxValues(H->b, H->lo, H->hi, H->buf));
  /* the preconditioner was set up with PCG's set-up, with a zero initial guess and one cycle */
  if (H->type == SOLVER_PFMG) herr = HYPRE_StructPFMGSolve(H->pre, H->A, H->b, H->x);
  else if (H->type == SOLVER_SMG) herr = HYPRE_StructSMGSolve(H->pre, H->A, H->b, H->x);
  else herr = HYPRE_StructJacobiSolve(H->pre, H->A, H->b, H->x);
  /* a fixed number of cycles raises the convergence flag by design */
  if (herr && HYPRE_CheckError(herr, HYPRE_ERROR_CONV)) {
    HYPRE_ClearError(HYPRE_ERROR_CONV);
    herr = HYPRE_GetError();
  }
  PetscCheck(!herr, PETSC_COMM_SELF, PETSC_ERR_LIB, "hypre error %d in the cycle of I - s Lap_2", (int)herr);
  HypreCall(HYPRE_StructVectorGetBoxValues(H->x, H->lo, H->hi, H->buf));
  PetscCall(VecGetArray(u, &y));
  for (PetscInt c = 0; c < g->nlocal; c++) y[c] = H->buf[c];
  PetscCall(VecRestoreArray(u, &y));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode HelmholtzSolveP(Helmholtz *H, Vec f, Vec u, PetscInt *its)
{
  PetscInt i1, i2;

  PetscFunctionBeginUser;
  PetscCall(HelmholtzSolve(H, f, u, &i1));
  PetscCall(HelmholtzSolve(H, u, u, &i2));
  *its = i1 + i2;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode HelmholtzApply(Helmholtz *H, Vec x, Vec y)
{
  Grid              *g = H->grid;
  const PetscScalar *a;
  PetscScalar       *b;

  PetscFunctionBeginUser;
  PetscCall(VecGetArrayRead(x, &a));
  for (PetscInt c = 0; c < g->nlocal; c++) H->buf[c] = a[c];
  PetscCall(VecRestoreArrayRead(x, &a));
  HypreCall(HYPRE_StructVectorSetBoxValues(H->x, H->lo, H->hi, H->buf));
  HypreCall(HYPRE_StructMatrixMatvec(1.0, H->A, H->x, 0.0, H->b));
  HypreCall(HYPRE_StructVectorGetBoxValues(H->b, H->lo, H->hi, H->buf));
  PetscCall(VecGetArray(y, &b));
  ScaleRows(H, H->buf, b, PETSC_FALSE);
  PetscCall(VecRestoreArray(y, &b));
  PetscFunctionReturn(PETSC_SUCCESS);
}
