/* The index of a stationary state: the lowest eigenpairs of the constrained Hessian by SLEPc.
 * Newton lands on any non-degenerate stationary point; the count of negative eigenvalues says
 * which (0: a minimum, 1: a transition state), and the unstable mode is the reaction coordinate. */
#include "analysis/index.h"
#include "base/options.h"
#include "step/newton_factored.h"
#include <slepceps.h>

#define USER_CHECK(cond, ...) PetscCheck(cond, comm, PETSC_ERR_USER_INPUT, __VA_ARGS__)

/* The operator in u = sqrt(w) v, w the quadrature weight: S u = sqrt(w) H (u / sqrt(w)) is
 * symmetric in the Euclidean product when H is self-adjoint in ModelInner's, so a Hermitian
 * eigensolver applies and its eigenvalues are H's own, the L2 ones; the constraint directions
 * become Euclidean ones, c = sqrt(w) dA/dphi, sqrt(w) / 2. */
typedef struct {
  EnergyModel    *em;
  SecondVariation sv;
  Helmholtz       H;          /* (I - Lap_2 / 2), the preconditioner's pair */
  PetscBool       factored;   /* the preconditioner is c K^2 (-newton_pc factored), not the pair */
  Factored        fac;
  PetscReal       gamma;      /* the area multiplier: its term gamma d(dA/dphi) */
  PetscInt        nc;         /* constraint directions on */
  Vec             c[CON_SLOTS]; /* their Euclidean orthonormal basis in u */
  Vec             sqw, v, hv, dgA;
  PetscInt        applies;
} IndexOp;

PetscErrorCode IndexOptionsFromOptions(MPI_Comm comm, PetscInt64 ncells, PetscInt nc, PetscInt *k)
{
  PetscBool set;
  PetscInt  kmax = (PetscInt)PetscMin((PetscInt64)INDEX_MAX_PAIRS, ncells - nc - INDEX_MARGIN);

  PetscFunctionBeginUser;
  PetscCall(OptGetInt(comm, "-index", k, &set));
  /* 0 is none: what switches off an options file's -index */
  USER_CHECK(!set || (*k >= 0 && *k <= kmax), "-index: expected the number of lowest eigenpairs, 0 (none) or 1 to %d (at most %d, and %d fewer than the cells less the constraints), got %d", (int)kmax, INDEX_MAX_PAIRS, INDEX_MARGIN, (int)*k);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* u -= its part along the constraint directions: the tangent space's orthogonal projector */
static PetscErrorCode Tangent(IndexOp *op, Vec u)
{
  PetscReal a;

  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < op->nc; k++) {
    PetscCall(VecDot(u, op->c[k], &a));
    PetscCall(VecAXPY(u, -a, op->c[k]));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* y = T S T x, T the tangent projector: the constrained Hessian in the scaled unknown */
static PetscErrorCode OpMult(Mat A, Vec x, Vec y)
{
  IndexOp *op;

  PetscFunctionBeginUser;
  PetscCall(MatShellGetContext(A, &op));
  PetscCall(VecPointwiseDivide(op->v, x, op->sqw));
  PetscCall(SecondVariationApply(&op->sv, op->v, op->hv, op->dgA));
  PetscCall(VecAXPY(op->hv, op->gamma, op->dgA)); /* V and G are linear: no term of dp or f */
  PetscCall(VecPointwiseMult(y, op->hv, op->sqw));
  PetscCall(Tangent(op, y));
  op->applies++;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* y = T sqrt(w) P^{-1} (x / sqrt(w)), P the Newton preconditioner's phi block made symmetric like
 * S (P is self-adjoint in the quadrature's product: Lap_2 is r-weighted): c K^2 under -newton_pc
 * factored, which charges a shape mode c (sigma + q^2)^2 where S has about c q^4, else the
 * Helmholtz pair 4c (I - Lap_2/2)^2, the bulk of c L^2, which charges it 4c. At a large vesicle
 * the unstable mode sits among soft shape modes: under the pair the refresh stalled there. */
static PetscErrorCode Precond(IndexOp *op, Vec x, Vec y)
{
  PetscInt its;

  PetscFunctionBeginUser;
  PetscCall(VecPointwiseDivide(op->v, x, op->sqw));
  PetscCall(Tangent(op, op->v)); /* harmless: x is tangent already, up to round-off */
  if (op->factored) PetscCall(FactoredSolve(&op->fac, op->v, op->hv, &its));
  else {
    PetscCall(HelmholtzSolveP(&op->H, op->v, op->hv, &its));
    PetscCall(VecScale(op->hv, 1 / (4 * MODEL_BENDING_C)));
  }
  PetscCall(VecPointwiseMult(y, op->hv, op->sqw));
  PetscCall(Tangent(op, y));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode PrecondApply(PC pc, Vec x, Vec y)
{
  IndexOp *op;

  PetscFunctionBeginUser;
  PetscCall(PCShellGetContext(pc, &op));
  PetscCall(Precond(op, x, y));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The orthonormal basis of the scaled constraint directions that are on (Gram-Schmidt twice:
 * dA/dphi is nearly orthogonal to the constant, but not to round-off) */
static PetscErrorCode ConstraintBasis(IndexOp *op, StepContext *ctx, const Constraints *c)
{
  PetscInt  slot[CON_SLOTS], m = ConstraintsOn(c, slot);
  PetscReal nrm;

  PetscFunctionBeginUser;
  op->nc = 0;
  for (PetscInt j = 0; j < m; j++) {
    Vec u = op->c[op->nc];
    PetscCall(ConstraintsGradient(c, ctx->em, &ctx->dv, slot[j], ctx->work));
    PetscCall(VecPointwiseMult(u, ctx->work, op->sqw));
    for (PetscInt pass = 0; pass < 2; pass++) PetscCall(Tangent(op, u));
    PetscCall(VecNormalize(u, &nrm));
    op->nc++;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode OpCreate(StepContext *ctx, Image *im, PetscBool factored, IndexOp *op, PetscReal mult[CON_SLOTS])
{
  PetscReal g;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(op, sizeof *op));
  op->em = ctx->em;
  PetscInt slot[CON_SLOTS], m = ConstraintsOn(&im->con, slot);
  Vec *v[] = {&op->sqw, &op->v, &op->hv, &op->dgA};
  for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) PetscCall(VecDuplicate(ctx->R, v[i]));
  for (PetscInt j = 0; j < m; j++) PetscCall(VecDuplicate(ctx->R, &op->c[j]));
  PetscCall(ModelSqrtWeights(ctx->em, op->sqw));
  /* a state read from a file carries no multipliers: those that make the gradient smallest */
  PetscCall(StepConstrainedGradient(ctx, im, NULL, NULL, mult, &g));
  op->gamma = mult[0];
  PetscCall(ConstraintBasis(op, ctx, &im->con));
  PetscCall(SecondVariationCreate(ctx->em, &op->sv));
  PetscCall(SecondVariationSetBase(&op->sv, im->phi));
  PetscCall(HelmholtzCreate(ctx->em->grid, 0.5, ctx->opt.solver, ctx->opt.solver_tol, 200, &op->H));
  op->factored = factored;
  if (op->factored) {
    /* the bulk cycle whatever -newton_factored_cycle: under the cycle on K, LOBPCG stalls short
     * of the mode (the preconditioned residual adds nothing to the Ritz vector; src/README.md) */
    PetscCall(FactoredCreate(&op->H, ctx->em->m, ctx->opt.newton.shift, MODEL_BENDING_C, PETSC_FALSE, ctx->R, &op->fac));
    PetscCall(FactoredPrepare(&op->fac, im->phi, 0));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode OpDestroy(IndexOp *op)
{
  PetscFunctionBeginUser;
  Vec *v[] = {&op->sqw, &op->v, &op->hv, &op->dgA};
  for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) PetscCall(VecDestroy(v[i]));
  for (PetscInt j = 0; j < CON_SLOTS; j++) PetscCall(VecDestroy(&op->c[j]));
  PetscCall(SecondVariationDestroy(&op->sv));
  if (op->factored) PetscCall(FactoredDestroy(&op->fac));
  if (op->H.grid) PetscCall(HelmholtzDestroy(&op->H));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Generalized Davidson for the smallest eigenvalues, preconditioned by the Helmholtz pair, in the
 * orthogonal complement of the constraint directions (where T S T has its spurious zeros). The
 * compact scheme's mu is not exactly the gradient of the discrete energy, so S is symmetric only
 * to truncation error, which is largest at the grid's frequencies: LOBPCG, which needs a
 * symmetric operator, stalled at a residual 1e-2 on the R = 10 capsule (its lowest Ritz value
 * right to 3 digits), while the non-Hermitian Davidson converged to 1e-8 in 156 iterations. The
 * defaults come before EPSSetFromOptions: every -eps_ and -st_ option overrides. */
static PetscErrorCode CreateSolver(IndexOp *op, Mat A, PetscInt k, const IndexSolveOptions *o, EPS *eps)
{
  ST  st;
  KSP ksp;
  PC  pc;

  PetscFunctionBeginUser;
  PetscCall(EPSCreate(PetscObjectComm((PetscObject)A), eps));
  if (o->prefix) PetscCall(EPSSetOptionsPrefix(*eps, o->prefix));
  PetscCall(EPSSetOperators(*eps, A, NULL));
  PetscCall(EPSSetProblemType(*eps, EPS_NHEP));
  PetscCall(EPSSetType(*eps, EPSGD));
  PetscCall(EPSSetWhichEigenpairs(*eps, EPS_SMALLEST_REAL));
  /* Davidson locks the pairs it converges first, not the lowest: with nev 3 it missed the free
   * translation of a sphere (2e-9, found with nev 8) and returned the next three. The margin
   * gives the low end time to converge before the solver stops. */
  PetscCall(EPSSetDimensions(*eps, k + o->margin, PETSC_DEFAULT, PETSC_DEFAULT));
  PetscCall(EPSSetTolerances(*eps, o->tol, o->max_it));
  PetscCall(EPSSetConvergenceTest(*eps, o->relative ? EPS_CONV_REL : EPS_CONV_ABS));
  if (op->nc) PetscCall(EPSSetDeflationSpace(*eps, op->nc, op->c));
  /* a start vector (the last mode of a saddle search) in the scaled unknown u = sqrt(w) v, made
   * tangent: Davidson's first basis vector */
  if (o->start) {
    Vec u;
    PetscCall(MatCreateVecs(A, &u, NULL));
    PetscCall(VecPointwiseMult(u, o->start, op->sqw));
    PetscCall(Tangent(op, u));
    PetscCall(EPSSetInitialSpace(*eps, 1, &u));
    PetscCall(VecDestroy(&u));
  }
  PetscCall(EPSGetST(*eps, &st));
  PetscCall(STSetType(st, STPRECOND));
  PetscCall(STGetKSP(st, &ksp));
  PetscCall(KSPSetType(ksp, KSPPREONLY));
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(PCSetType(pc, PCSHELL));
  PetscCall(PCShellSetContext(pc, op));
  PetscCall(PCShellSetApply(pc, PrecondApply));
  PetscCall(PCShellSetName(pc, op->factored ? "vesicle: the factored c K^2 on the tangent space" : "vesicle: the Helmholtz pair (4c) (I - Lap_2/2)^2 on the tangent space"));
  PetscCall(EPSSetFromOptions(*eps));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The mode as a field v = u / sqrt(w), unit in the quadrature norm, signed so that its largest
 * entry is positive (the same on any rank count), with its Rayleigh quotient and residual in the
 * quadrature's norm (u's Euclidean ones) */
static PetscErrorCode TakeMode(IndexOp *op, Mat A, Vec u, PetscReal lambda, Vec mode, PetscReal *rq, PetscReal *res)
{
  PetscReal mx, mn, nrm, uhu;
  Vec       hu;

  PetscFunctionBeginUser;
  PetscCall(VecNormalize(u, &nrm));
  PetscCall(VecMax(u, NULL, &mx));
  PetscCall(VecMin(u, NULL, &mn));
  if (-mn > mx) PetscCall(VecScale(u, -1));
  PetscCall(VecDuplicate(u, &hu));
  PetscCall(MatMult(A, u, hu));
  PetscCall(VecDot(u, hu, &uhu));
  *rq = uhu;
  PetscCall(VecAXPY(hu, -lambda, u));
  PetscCall(VecNorm(hu, NORM_2, res));
  PetscCall(VecDestroy(&hu));
  PetscCall(VecPointwiseDivide(mode, u, op->sqw));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Collect(IndexOp *op, EPS eps, Mat A, IndexResult *res)
{
  Vec       u;
  PetscReal li, lr;
  PetscInt  all;

  PetscFunctionBeginUser;
  PetscCall(EPSGetConverged(eps, &all));
  res->nconv = PetscMin(all, res->k);
  res->all   = all;
  PetscCall(EPSGetIterationNumber(eps, &res->its));
  PetscCall(MatCreateVecs(A, &u, NULL));
  PetscCall(VecDuplicateVecs(op->sqw, res->nconv ? res->nconv : 1, &res->modes));
  res->index = 0;
  for (PetscInt i = 0; i < res->nconv; i++) {
    PetscCall(EPSGetEigenpair(eps, i, &res->lambda[i], &li, u, NULL));
    res->imag = PetscMax(res->imag, PetscAbsReal(li));
    PetscCall(TakeMode(op, A, u, res->lambda[i], res->modes[i], &res->rayleigh[i], &res->residual[i]));
  }
  /* the index counts every converged pair, the margin's too: K = 1 at a state of index 2 says 2 */
  for (PetscInt i = 0; i < all; i++) {
    PetscCall(EPSGetEigenvalue(eps, i, &lr, &li));
    if (lr < -INDEX_TOL * INDEX_SCALE) res->index++;
  }
  res->lower_bound = (PetscBool)(all > 0 && res->index == all);
  PetscCall(VecDestroy(&u));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode HessianIndex(StepContext *ctx, Image *im, PetscInt k, IndexResult *res)
{
  const IndexSolveOptions o = {NULL, INDEX_MARGIN, 1e-8, 2000, NULL, PETSC_FALSE};

  PetscFunctionBeginUser;
  PetscCall(HessianIndexSolve(ctx, im, k, &o, res));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode HessianIndexSolve(StepContext *ctx, Image *im, PetscInt k, const IndexSolveOptions *o, IndexResult *res)
{
  IndexOp   op;
  Mat       A;
  EPS       eps;
  PetscInt  n, N;
  PetscReal mult[CON_SLOTS];
  EPSType   type;
  EPSConvergedReason reason;
  PetscErrorCode     ierr;
  MPI_Comm  comm = ctx->em->grid->comm;
  double    t0   = MPI_Wtime();

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(res, sizeof *res));
  res->k = k;
  PetscCall(OpCreate(ctx, im, PETSC_FALSE, &op, mult));
  res->gamma = mult[0], res->dp = mult[1];
  PetscCall(VecGetLocalSize(ctx->R, &n));
  PetscCall(VecGetSize(ctx->R, &N));
  PetscCall(MatCreateShell(comm, n, n, N, N, &op, &A));
  PetscCall(MatShellSetOperation(A, MATOP_MULT, (void (*)(void))OpMult));
  PetscCall(CreateSolver(&op, A, k, o, &eps));
  /* SLEPc 3.18's Davidson can stop at its iteration cap with an error of its own ("Must call
   * DSSetDimensions() first", measured at -eps_max_it 50 on the R = 10 capsule) instead of a
   * reason: taken as not converged, with no pairs (its state is not to be read after that), so
   * that the run's summary is still written */
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  ierr = EPSSolve(eps);
  PetscCall(PetscPopErrorHandler());
  if (ierr) reason = EPS_DIVERGED_ITS;
  else PetscCall(EPSGetConvergedReason(eps, &reason));
  res->complete = (PetscBool)(reason > 0);
  res->margin   = o->margin; /* the caller says so when not: the relax itself is done */
  PetscCall(EPSGetType(eps, &type));
  PetscCall(PetscStrncpy(res->method, type, sizeof res->method));
  if (ierr) PetscCall(VecDuplicateVecs(op.sqw, 1, &res->modes)); /* the solver's state is not to be read */
  else PetscCall(Collect(&op, eps, A, res));
  res->applies = op.applies;
  PetscCall(EPSDestroy(&eps));
  PetscCall(MatDestroy(&A));
  PetscCall(OpDestroy(&op));
  res->wall = MPI_Wtime() - t0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode HessianRayleigh(StepContext *ctx, Image *im, Vec v, PetscReal *rho)
{
  IndexOp   op;
  Mat       A;
  Vec       u, hu;
  PetscInt  n, N;
  PetscReal mult[CON_SLOTS], uu, uhu;

  PetscFunctionBeginUser;
  PetscCall(OpCreate(ctx, im, PETSC_FALSE, &op, mult));
  PetscCall(VecGetLocalSize(ctx->R, &n));
  PetscCall(VecGetSize(ctx->R, &N));
  PetscCall(MatCreateShell(ctx->em->grid->comm, n, n, N, N, &op, &A));
  PetscCall(MatShellSetOperation(A, MATOP_MULT, (void (*)(void))OpMult));
  PetscCall(MatCreateVecs(A, &u, &hu));
  PetscCall(VecPointwiseMult(u, v, op.sqw));
  PetscCall(Tangent(&op, u));
  PetscCall(MatMult(A, u, hu));
  PetscCall(VecDot(u, u, &uu));
  PetscCall(VecDot(u, hu, &uhu));
  *rho = uhu / uu;
  PetscCall(VecDestroy(&u));
  PetscCall(VecDestroy(&hu));
  PetscCall(MatDestroy(&A));
  PetscCall(OpDestroy(&op));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The smallest eigenpair of the symmetric k x k matrix a (k <= 3) by cyclic Jacobi rotations:
 * theta and the unit vector c. */
static void SmallestEigenpair(PetscInt k, PetscReal a[3][3], PetscReal *theta, PetscReal c[3])
{
  PetscReal v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

  for (PetscInt sweep = 0; sweep < 50; sweep++) {
    PetscReal off = 0;
    for (PetscInt p = 0; p < k; p++)
      for (PetscInt q = p + 1; q < k; q++) off += a[p][q] * a[p][q];
    if (off < 1e-300) break;
    for (PetscInt p = 0; p < k; p++)
      for (PetscInt q = p + 1; q < k; q++) {
        if (a[p][q] == 0) continue;
        PetscReal th = (a[q][q] - a[p][p]) / (2 * a[p][q]);
        PetscReal t  = (th >= 0 ? 1 : -1) / (PetscAbsReal(th) + PetscSqrtReal(th * th + 1));
        PetscReal cs = 1 / PetscSqrtReal(t * t + 1), sn = t * cs;
        for (PetscInt j = 0; j < k; j++) { /* a <- J^T a J */
          PetscReal x = a[j][p], y = a[j][q];
          a[j][p] = cs * x - sn * y, a[j][q] = sn * x + cs * y;
        }
        for (PetscInt j = 0; j < k; j++) {
          PetscReal x = a[p][j], y = a[q][j];
          a[p][j] = cs * x - sn * y, a[q][j] = sn * x + cs * y;
        }
        for (PetscInt j = 0; j < k; j++) {
          PetscReal x = v[j][p], y = v[j][q];
          v[j][p] = cs * x - sn * y, v[j][q] = sn * x + cs * y;
        }
      }
  }
  PetscInt m = 0;
  for (PetscInt j = 1; j < k; j++)
    if (a[j][j] < a[m][m]) m = j;
  *theta = a[m][m];
  for (PetscInt j = 0; j < 3; j++) c[j] = j < k ? v[j][m] : 0;
}

PetscErrorCode HessianModeLOBPCG(StepContext *ctx, Image *im, Vec tau, PetscBool factored, PetscInt max_it, PetscReal rtol, PetscReal atol, HessianModeResult *res)
{
  IndexOp   op;
  Mat       A;
  Vec       V[3], SV[3], x, Sx, p = NULL, Sp = NULL, r;
  PetscInt  n, N;
  PetscReal mult[CON_SLOTS], nrm;
  double    t0 = MPI_Wtime();

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(res, sizeof *res));
  PetscCall(OpCreate(ctx, im, factored, &op, mult));
  PetscCall(VecGetLocalSize(ctx->R, &n));
  PetscCall(VecGetSize(ctx->R, &N));
  PetscCall(MatCreateShell(ctx->em->grid->comm, n, n, N, N, &op, &A));
  PetscCall(MatShellSetOperation(A, MATOP_MULT, (void (*)(void))OpMult));
  PetscCall(MatCreateVecs(A, &x, &Sx));
  PetscCall(VecDuplicate(x, &r));
  for (PetscInt j = 0; j < 3; j++) {
    PetscCall(VecDuplicate(x, &V[j]));
    PetscCall(VecDuplicate(x, &SV[j]));
  }
  PetscCall(VecPointwiseMult(x, tau, op.sqw));
  PetscCall(Tangent(&op, x));
  PetscCall(VecNormalize(x, &nrm));
  PetscCheck(nrm > 0, ctx->em->grid->comm, PETSC_ERR_ARG_WRONG, "HessianModeLOBPCG: the start has no part in the constraints' tangent space");
  PetscCall(MatMult(A, x, Sx));
  for (res->its = 0;; res->its++) {
    PetscReal rho;
    PetscCall(VecDot(x, Sx, &rho));
    PetscCall(VecWAXPY(r, -rho, x, Sx));
    PetscCall(VecNorm(r, NORM_2, &res->residual));
    res->lambda = rho;
    if (res->residual <= PetscMax(rtol * PetscAbsReal(rho), atol) || res->its >= max_it) break;
    /* the basis x, P^{-1} r, p, orthonormalized (their images under S carried along) */
    PetscInt k = 0;
    PetscCall(VecCopy(x, V[0]));
    PetscCall(VecCopy(Sx, SV[0]));
    k = 1;
    PetscCall(Precond(&op, r, V[1]));
    PetscCall(MatMult(A, V[1], SV[1]));
    k = 2;
    if (p) {
      PetscCall(VecCopy(p, V[2]));
      PetscCall(VecCopy(Sp, SV[2]));
      k = 3;
    }
    PetscInt m = 0;
    for (PetscInt j = 0; j < k; j++) {
      PetscReal before, after, a;
      PetscCall(VecNorm(V[j], NORM_2, &before));
      for (PetscInt pass = 0; pass < 2; pass++)
        for (PetscInt q = 0; q < m; q++) {
          PetscCall(VecDot(V[j], V[q], &a));
          PetscCall(VecAXPY(V[j], -a, V[q]));
          PetscCall(VecAXPY(SV[j], -a, SV[q]));
        }
      PetscCall(VecNorm(V[j], NORM_2, &after));
      if (!(after > 1e-10 * before) || after == 0) continue; /* dependent: dropped */
      PetscCall(VecScale(V[j], 1 / after));
      PetscCall(VecScale(SV[j], 1 / after));
      if (m != j) {
        PetscCall(VecCopy(V[j], V[m]));
        PetscCall(VecCopy(SV[j], SV[m]));
      }
      m++;
    }
    PetscReal M[3][3], theta, c[3];
    for (PetscInt i = 0; i < m; i++)
      for (PetscInt j = 0; j < m; j++) PetscCall(VecDot(V[i], SV[j], &M[i][j]));
    for (PetscInt i = 0; i < m; i++)
      for (PetscInt j = i + 1; j < m; j++) M[i][j] = M[j][i] = 0.5 * (M[i][j] + M[j][i]); /* S is symmetric to truncation error */
    SmallestEigenpair(m, M, &theta, c);
    if (!p) {
      PetscCall(VecDuplicate(x, &p));
      PetscCall(VecDuplicate(x, &Sp));
    }
    /* p: the new vector's part outside the old x (V[0] is x), then x = c_0 x + p */
    PetscCall(VecSet(p, 0));
    PetscCall(VecSet(Sp, 0));
    for (PetscInt j = 1; j < m; j++) {
      PetscCall(VecAXPY(p, c[j], V[j]));
      PetscCall(VecAXPY(Sp, c[j], SV[j]));
    }
    PetscCall(VecAXPBY(x, 1, c[0], p));
    PetscCall(VecAXPBY(Sx, 1, c[0], Sp));
    PetscCall(VecNorm(x, NORM_2, &nrm));
    PetscCall(VecScale(x, 1 / nrm));
    PetscCall(VecScale(Sx, 1 / nrm));
  }
  /* back to a field, unit in the quadrature norm */
  PetscCall(VecPointwiseDivide(tau, x, op.sqw));
  res->applies = op.applies;
  res->wall    = MPI_Wtime() - t0;
  for (PetscInt j = 0; j < 3; j++) {
    PetscCall(VecDestroy(&V[j]));
    PetscCall(VecDestroy(&SV[j]));
  }
  PetscCall(VecDestroy(&x));
  PetscCall(VecDestroy(&Sx));
  PetscCall(VecDestroy(&r));
  PetscCall(VecDestroy(&p));
  PetscCall(VecDestroy(&Sp));
  PetscCall(MatDestroy(&A));
  PetscCall(OpDestroy(&op));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode IndexResultDestroy(IndexResult *res)
{
  PetscFunctionBeginUser;
  if (res->modes) PetscCall(VecDestroyVecs(res->nconv ? res->nconv : 1, &res->modes));
  PetscFunctionReturn(PETSC_SUCCESS);
}
