/* The bordered Newton system F = [sqrt(w) (R_h + gamma dA/dphi + dp/2); A/A0 - 1; V/V0 - 1] on SNES:
 * a finite-difference Jacobian plus the pseudo-time shift, and a block preconditioner (the phi
 * block by the factored c K^2, a Helmholtz pair or the linearized operator, the multipliers by
 * their Schur complement).
 * The rows of phi carry sqrt(w), w the model's quadrature weight, so SNES's 2-norm is relax's
 * volume-weighted residual. */
#include "step/newton.h"
#include "base/options.h"
#include "base/dense.h"

const char *const NewtonPCNames[]       = {"helmholtz", "linearized", "factored", NULL};
const char *const NewtonCycleNames[]    = {"k", "bulk", NULL};
const char *const NewtonJacobianNames[] = {"fd", "analytic", NULL};
const char *const NewtonUpdateNames[]   = {"linear", "profile", NULL};
const char *const NewtonMeritNames[]    = {"residual", "energy", NULL};

/* A failed iteration is retried from the same state at a quarter of the pseudo-time step, this
 * many times at most; failed: SNES's reason is a divergence, or the step raised the control norm
 * (ControlNorm) more than NEWTON_RISE-fold after NEWTON_HALVINGS halvings, unless the energy's
 * search took the step (NewtonTake). A smaller rise is taken: the next iteration undoes it (a shape
 * step's error in the interface profile). */
#define NEWTON_RETRIES  10
#define NEWTON_SHRINK   0.25
#define NEWTON_RISE     10
#define NEWTON_HALVINGS 4
/* the least growth of the pseudo-time step after a step that lowered the control norm */
#define NEWTON_GROW 2
/* the largest change of phi in one step (LimitStep) */
#define NEWTON_MAX_DPHI 0.1
/* the Krylov solve's relative tolerance (-ksp_rtol's default), and with a caller's target
 * residual (LinearTolerance) the fraction of it the linear step aims at and the loosest tolerance */
#define NEWTON_KSP_RTOL     1e-4
#define NEWTON_KSP_TARGET   0.1
#define NEWTON_KSP_RTOL_MAX 0.1

#define USER_CHECK(cond, ...) PetscCheck(cond, comm, PETSC_ERR_USER_INPUT, __VA_ARGS__)

PetscErrorCode NewtonOptionsFromOptions(MPI_Comm comm, const StepOptions *so, NewtonOptions *o)
{
  PetscInt idx;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(o, sizeof *o));
  PetscCall(OptGetChoice(comm, "-newton_pc", &idx, NULL));
  o->pc = (NewtonPCKind)idx;
  PetscCall(OptGetChoice(comm, "-newton_jacobian", &idx, NULL));
  o->jacobian = (NewtonJacobianKind)idx;
  PetscCall(OptGetReal(comm, "-newton_dt_max", &o->dt_max, NULL));
  USER_CHECK(o->dt_max >= so->dt, "-newton_dt_max: expected a largest pseudo-time step >= -dt (%g), got %g", (double)so->dt, (double)o->dt_max);
  PetscCall(OptGetReal(comm, "-newton_factored_shift", &o->shift, NULL));
  USER_CHECK(o->shift > 0, "-newton_factored_shift: expected a shift > 0, got %g", (double)o->shift);
  PetscCall(OptGetChoice(comm, "-newton_factored_cycle", &idx, NULL));
  o->cycle = (NewtonCycleKind)idx;
  PetscCall(OptGetReal(comm, "-newton_deflate", &o->deflate, NULL));
  /* below eps the hats would resolve the interface's profile, which the pair already gets right */
  USER_CHECK(o->deflate == 0 || o->deflate >= 1, "-newton_deflate: expected a coarse spacing >= 1 (eps), or 0 for none, got %g", (double)o->deflate);
  PetscCall(OptGetChoice(comm, "-newton_update", &idx, NULL));
  o->update = (NewtonUpdateKind)idx;
  PetscCall(OptGetChoice(comm, "-newton_merit", &idx, NULL));
  o->merit = (NewtonMeritKind)idx;
  PetscCall(OptGetReal(comm, "-string_dt_max", &o->path_dt_max, NULL));
  USER_CHECK(o->path_dt_max > 0, "-string_dt_max: expected a positive largest pseudo-time step, got %g", (double)o->path_dt_max);
  PetscCall(OptGetReal(comm, "-string_newton_rtol", &o->path_rtol, NULL));
  USER_CHECK(o->path_rtol > 0 && o->path_rtol <= 1, "-string_newton_rtol: expected a fraction of the first residual in (0, 1], got %g", (double)o->path_rtol);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The multipliers that are on, in the order of the bordered vector's extra entries (the
 * constraints' by slot, the tangent's last). */
static PetscInt Slots(const Newton *nt, PetscInt kind[NEWTON_SLOTS])
{
  PetscInt n = ConstraintsOn(&nt->im->con, kind);
  if (nt->hyperplane) kind[n++] = NEWTON_TANGENT;
  return n;
}

/* The image's multipliers by slot, the tangent's 0. */
static void ImageMultipliers(Image *im, PetscReal lam[NEWTON_SLOTS])
{
  for (PetscInt k = 0; k < CON_SLOTS; k++) lam[k] = *ConstraintsMultiplier(&im->con, k);
  lam[NEWTON_TANGENT] = 0;
}

/* The Constraints of the image with the exact multipliers lam and no penalty. */
static Constraints Exact(const Newton *nt, const PetscReal lam[NEWTON_SLOTS])
{
  Constraints c = nt->im->con;
  c.method = CONSTRAINT_PROJECTION, c.M1 = c.M2 = 0;
  for (PetscInt k = 0; k < CON_SLOTS; k++) *ConstraintsMultiplier(&c, k) = lam[k];
  return c;
}

/* phi and lam (by slot) from the bordered x; the multipliers live on rank 0 and are broadcast. */
static PetscErrorCode Unpack(Newton *nt, Vec x, Vec phi, PetscReal lam[NEWTON_SLOTS])
{
  const PetscScalar *a;
  PetscScalar       *p;
  PetscInt           n, kind[NEWTON_SLOTS], nc = Slots(nt, kind);
  PetscMPIInt        rank;
  MPI_Comm           comm = nt->ctx->em->grid->comm;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCall(VecGetLocalSize(phi, &n));
  PetscCall(VecGetArrayRead(x, &a));
  PetscCall(VecGetArray(phi, &p));
  PetscCall(PetscArraycpy(p, a, n));
  for (PetscInt k = 0; k < NEWTON_SLOTS; k++) lam[k] = 0;
  if (!rank)
    for (PetscInt k = 0; k < nc; k++) lam[kind[k]] = a[n + k];
  PetscCall(VecRestoreArray(phi, &p));
  PetscCall(VecRestoreArrayRead(x, &a));
  PetscCallMPI(MPI_Bcast(lam, NEWTON_SLOTS, MPIU_REAL, 0, comm));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Pack(Newton *nt, Vec phi, const PetscReal lam[NEWTON_SLOTS], Vec x)
{
  const PetscScalar *p;
  PetscScalar       *a;
  PetscInt           n, kind[NEWTON_SLOTS], nc = Slots(nt, kind);
  PetscMPIInt        rank;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(nt->ctx->em->grid->comm, &rank));
  PetscCall(VecGetLocalSize(phi, &n));
  PetscCall(VecGetArray(x, &a));
  PetscCall(VecGetArrayRead(phi, &p));
  PetscCall(PetscArraycpy(a, p, n));
  if (!rank)
    for (PetscInt k = 0; k < nc; k++) a[n + k] = lam[kind[k]];
  PetscCall(VecRestoreArrayRead(phi, &p));
  PetscCall(VecRestoreArray(x, &a));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* F(x); the energies of x are kept in nt->e. The tangent's row is the hyperplane's,
 * <tau, phi - base> = 0. */
static PetscErrorCode FormFunction(SNES snes, Vec x, Vec f, void *ptr)
{
  Newton     *nt = (Newton *)ptr;
  StepContext *ctx = nt->ctx;
  Constraints c;
  PetscReal   lam[NEWTON_SLOTS], g[NEWTON_SLOTS] = {0};
  PetscInt    slot[CON_SLOTS], m;
  double      t0 = MPI_Wtime();

  PetscFunctionBeginUser;
  (void)snes;
  PetscCall(Unpack(nt, x, nt->phi, lam));
  c = Exact(nt, lam), m = ConstraintsOn(&c, slot);
  PetscCall(DerivativesEvaluate(ctx->em, nt->phi, &ctx->dv, &nt->e));
  PetscCall(ConstraintsResidual(&c, ctx->em, &nt->e, &ctx->dv, nt->r));
  if (nt->hyperplane && nt->mode == NEWTON_SPHERE) {
    PetscReal d2;
    PetscCall(VecWAXPY(nt->dphi, -1.0, nt->pivot, nt->phi));
    PetscCall(ModelInner(ctx->em, nt->dphi, nt->dphi, &d2));
    PetscCall(VecAXPY(nt->r, lam[NEWTON_TANGENT] / nt->radius, nt->dphi));
    g[NEWTON_TANGENT] = (d2 - nt->radius * nt->radius) / (2 * nt->radius);
  } else if (nt->hyperplane) {
    PetscCall(VecAXPY(nt->r, lam[NEWTON_TANGENT], nt->tau));
    PetscCall(VecWAXPY(nt->dphi, -1.0, nt->base, nt->phi));
    PetscCall(ModelInner(ctx->em, nt->tau, nt->dphi, &g[NEWTON_TANGENT]));
  }
  PetscCall(VecPointwiseMult(nt->r, nt->r, nt->sqw));
  for (PetscInt p = 0; p < m; p++) g[slot[p]] = ConstraintsRelative(&c, &nt->e, slot[p]);
  PetscCall(Pack(nt, nt->r, g, f));
  ctx->t_model += MPI_Wtime() - t0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* y_phi += alpha sqrt(w) v */
static PetscErrorCode AddPhi(Newton *nt, PetscReal alpha, Vec v, Vec y)
{
  const PetscScalar *a, *s;
  PetscScalar       *b;
  PetscInt           n;

  PetscFunctionBeginUser;
  PetscCall(VecGetLocalSize(v, &n));
  PetscCall(VecGetArrayRead(v, &a));
  PetscCall(VecGetArrayRead(nt->sqw, &s));
  PetscCall(VecGetArray(y, &b));
  for (PetscInt i = 0; i < n; i++) b[i] += alpha * s[i] * a[i];
  PetscCall(VecRestoreArray(y, &b));
  PetscCall(VecRestoreArrayRead(nt->sqw, &s));
  PetscCall(VecRestoreArrayRead(v, &a));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode ConstraintRow(Newton *nt, PetscInt k, Vec v, PetscReal *cv);

/* dF/dx v from the second variation: sqrt(w) (H v + gamma d(dA/dphi) v + sum_k dlam_k B_k) on
 * the phi rows, C_k v on the constraints'. */
static PetscErrorCode AnalyticMult(Newton *nt, Vec v, Vec y)
{
  const Constraints *c = &nt->im->con;
  PetscReal          dl[NEWTON_SLOTS], g[NEWTON_SLOTS] = {0};

  PetscFunctionBeginUser;
  PetscCall(Unpack(nt, v, nt->t1, dl));
  PetscCall(SecondVariationApply(&nt->sv, nt->t1, nt->t2, nt->dgA));
  if (c->area) {
    PetscCall(VecAXPBYPCZ(nt->t2, nt->lam[0], dl[0], 1.0, nt->dgA, nt->bA));
    PetscCall(ConstraintRow(nt, 0, nt->t1, &g[0]));
  }
  if (c->volume) {
    PetscCall(VecShift(nt->t2, 0.5 * dl[1]));
    PetscCall(ConstraintRow(nt, 1, nt->t1, &g[1]));
  }
  for (PetscInt d = 0; d < 3; d++) /* G is linear: its column alone */
    if (c->centroid[d]) {
      PetscCall(VecAXPY(nt->t2, dl[CON_CENTROID + d], nt->bX[d]));
      PetscCall(ConstraintRow(nt, CON_CENTROID + d, nt->t1, &g[CON_CENTROID + d]));
    }
  if (nt->hyperplane) {
    PetscCall(VecAXPY(nt->t2, dl[NEWTON_TANGENT], nt->tau));
    PetscCall(ConstraintRow(nt, NEWTON_TANGENT, nt->t1, &g[NEWTON_TANGENT]));
    /* the sphere's curvature: mu d((phi - pivot)/radius) = (mu/radius) v */
    if (nt->mode == NEWTON_SPHERE) PetscCall(VecAXPY(nt->t2, nt->lam[NEWTON_TANGENT] / nt->radius, nt->t1));
  }
  PetscCall(VecPointwiseMult(nt->t2, nt->t2, nt->sqw));
  PetscCall(Pack(nt, nt->t2, g, y));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* (D/(dt M) + dF/dx) v on the phi rows, dF/dx v elsewhere: the pseudo-transient system; D = I, or
 * climbing I - 2 tau tau^T. */
static PetscErrorCode JacobianMult(Mat J, Vec v, Vec y)
{
  Newton   *nt;
  PetscReal lam[NEWTON_SLOTS], vt;
  double    t0 = MPI_Wtime();

  PetscFunctionBeginUser;
  PetscCall(MatShellGetContext(J, &nt));
  if (nt->opt.jacobian == NEWTON_JACOBIAN_ANALYTIC) {
    PetscCall(AnalyticMult(nt, v, y));
    nt->ctx->t_model += MPI_Wtime() - t0;
  } else PetscCall(MatMult(nt->mffd, v, y));
  PetscCall(Unpack(nt, v, nt->t1, lam));
  if (nt->mode == NEWTON_CLIMB) {
    PetscCall(ModelInner(nt->ctx->em, nt->tau, nt->t1, &vt));
    if (nt->climb_flip != 0) PetscCall(AddPhi(nt, -nt->climb_flip * vt, nt->tau, y));
    PetscCall(VecAXPY(nt->t1, -2 * vt, nt->tau));
  }
  PetscCall(AddPhi(nt, 1 / (nt->st.dt * nt->ctx->opt.M), nt->t1, y));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* x ~ (I/(dt M) + J_phi)^{-1} b with J_phi ~ c L^2, L = Lap_2 - W'': c K^2 with K = L's negative
 * shifted (newton_factored.h), exact on the interface's shape modes too; the Helmholtz pair
 * alpha (I - Lap_2/2)^2, exact in the bulk (W'' = 2) at zero and high frequency; or the linearized
 * operator itself, W'' frozen at the iterate, by its own FGMRES. */
static PetscErrorCode PhiSolve(Newton *nt, Vec b, Vec x)
{
  PetscReal dtM = nt->st.dt * nt->ctx->opt.M;
  PetscInt  its;
  double    t0 = MPI_Wtime();

  PetscFunctionBeginUser;
  if (nt->opt.pc == NEWTON_PC_HELMHOLTZ) {
    PetscCall(HelmholtzSolveP(&nt->H, b, x, &its));
    PetscCall(VecScale(x, 1 / (4 * MODEL_BENDING_C + 1 / dtM + nt->pshift)));
  } else if (nt->opt.pc == NEWTON_PC_FACTORED) {
    PetscCall(FactoredSolve(&nt->fac, b, x, &its));
  } else {
    PetscCall(LinearizedSolve(&nt->lin, b, x, &its));
    PetscCall(VecScale(x, dtM));
  }
  nt->ctx->t_solve += MPI_Wtime() - t0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* B_k: the phi rows' column of multiplier k, unweighted. */
static Vec Column(Newton *nt, PetscInt k)
{
  if (k == NEWTON_TANGENT) return nt->tau;
  if (k == CON_AREA) return nt->bA;
  if (k == CON_VOLUME) return nt->half;
  return nt->bX[k - CON_CENTROID];
}

/* C_k v: the linearized constraint rows, <B_k, v> over the constraint's scale (<tau, v> as is). */
static PetscErrorCode ConstraintRow(Newton *nt, PetscInt k, Vec v, PetscReal *cv)
{
  PetscFunctionBeginUser;
  PetscCall(ModelInner(nt->ctx->em, Column(nt, k), v, cv));
  if (k != NEWTON_TANGENT) *cv /= ConstraintsScale(&nt->im->con, k);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* y = S^{-1} b over the multipliers that are on (kind), S the Schur complement. */
static void SchurSolve(const Newton *nt, PetscInt nc, const PetscInt kind[], const PetscReal b[], PetscReal y[])
{
  PetscReal a[NEWTON_SLOTS * NEWTON_SLOTS], x[NEWTON_SLOTS];

  for (PetscInt p = 0; p < nc; p++) {
    for (PetscInt q = 0; q < nc; q++) a[p * nc + q] = nt->S[kind[p]][kind[q]];
    x[p] = b[kind[p]];
  }
  (void)DenseSolve(nc, a, x); /* S is definite where the constraints are independent */
  for (PetscInt k = 0; k < NEWTON_SLOTS; k++) y[k] = 0;
  for (PetscInt p = 0; p < nc; p++) y[kind[p]] = x[p];
}

/* Block elimination with P in place of the phi block: u = P^{-1} r_phi, lam = S^{-1} (C u - r_lam),
 * phi = u - Z lam, Z = P^{-1} B. */
static PetscErrorCode PCApplyBordered(PC pc, Vec r, Vec y)
{
  Newton   *nt;
  PetscReal rl[NEWTON_SLOTS], cu[NEWTON_SLOTS] = {0}, yl[NEWTON_SLOTS];
  PetscInt  kind[NEWTON_SLOTS], nc;

  PetscFunctionBeginUser;
  PetscCall(PCShellGetContext(pc, &nt));
  nc = Slots(nt, kind);
  PetscCall(Unpack(nt, r, nt->t1, rl));
  PetscCall(VecPointwiseDivide(nt->t1, nt->t1, nt->sqw));
  PetscCall(PhiSolve(nt, nt->t1, nt->t2));
  for (PetscInt k = 0; k < nc; k++) {
    PetscCall(ConstraintRow(nt, kind[k], nt->t2, &cu[kind[k]]));
    cu[kind[k]] -= rl[kind[k]];
  }
  SchurSolve(nt, nc, kind, cu, yl);
  for (PetscInt k = 0; k < nc; k++) PetscCall(VecAXPY(nt->t2, -yl[kind[k]], nt->Z[kind[k]]));
  PetscCall(Pack(nt, nt->t2, yl, y));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* -newton_deflate: the shape modes of nt->phi (the Jacobian's base point) and their Jacobian
 * products, one product each (a residual with the finite difference). Every mode is taken before
 * the first product: a finite-difference product overwrites nt->phi. */
static PetscErrorCode DeflationSetUp(Newton *nt)
{
  Deflation      *d       = &nt->dfl;
  const PetscReal zero[NEWTON_SLOTS] = {0}; /* the modes move phi only */
  PetscInt        k;
  Vec            *modes;

  PetscFunctionBeginUser;
  PetscCall(DeflationFieldModes(nt->ctx->em->grid, d->H, nt->phi, nt->sqw, &k, &modes));
  PetscCall(DeflationReserve(d, k, nt->x));
  for (PetscInt q = 0; q < k; q++) {
    PetscCall(Pack(nt, modes[q], zero, d->Z[q]));
    PetscCall(VecPointwiseMult(modes[q], modes[q], nt->sqw));
    PetscCall(Pack(nt, modes[q], zero, d->Y[q]));
  }
  if (k) PetscCall(VecDestroyVecs(k, &modes));
  for (PetscInt q = 0; q < k; q++) PetscCall(MatMult(nt->J, d->Z[q], d->AZ[q]));
  PetscCall(DeflationFactor(d));
  PetscCall(PetscInfo(nt->snes, "newton: %d shape modes deflated\n", (int)k));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The block preconditioner after the exact solve on the shape modes (newton_deflation.h). */
static PetscErrorCode PCApplyDeflated(PC pc, Vec r, Vec y)
{
  Newton *nt;

  PetscFunctionBeginUser;
  PetscCall(PCShellGetContext(pc, &nt));
  PetscCall(DeflationPre(&nt->dfl, r));
  PetscCall(PCApplyBordered(pc, nt->dfl.t, y));
  PetscCall(DeflationPost(&nt->dfl, y));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The Jacobian at x: the finite-difference base point, and the preconditioner's frozen W'',
 * dA/dphi, Z = P^{-1} B and S = C Z. */
static PetscErrorCode FormJacobian(SNES snes, Vec x, Mat J, Mat P, void *ptr)
{
  Newton     *nt = (Newton *)ptr;
  StepContext *ctx = nt->ctx;
  PetscReal   lam[NEWTON_SLOTS];
  PetscInt    kind[NEWTON_SLOTS], nc = Slots(nt, kind);
  Energies    e;

  PetscFunctionBeginUser;
  (void)snes, (void)J, (void)P;
  PetscCall(MatAssemblyBegin(nt->mffd, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(nt->mffd, MAT_FINAL_ASSEMBLY));
  PetscCall(Unpack(nt, x, nt->phi, lam));
  PetscCall(DerivativesEvaluate(ctx->em, nt->phi, &ctx->dv, &e));
  PetscCall(VecCopy(ctx->dv.gA, nt->bA));
  for (PetscInt d = 0; d < 3; d++)
    if (nt->im->con.centroid[d]) PetscCall(ConstraintsGradient(&nt->im->con, ctx->em, &ctx->dv, CON_CENTROID + d, nt->bX[d]));
  PetscCall(PetscArraycpy(nt->lam, lam, NEWTON_SLOTS));
  nt->pshift = 0;
  if (nt->hyperplane && nt->mode == NEWTON_SPHERE) { /* the row and column of the base point, the shift mu/radius */
    PetscCall(VecWAXPY(nt->nsph, -1.0, nt->pivot, nt->phi));
    PetscCall(VecScale(nt->nsph, 1 / nt->radius));
    nt->pshift = PetscMax(0, lam[NEWTON_TANGENT] / nt->radius);
  }
  if (nt->opt.jacobian == NEWTON_JACOBIAN_ANALYTIC) PetscCall(SecondVariationSetBase(&nt->sv, nt->phi));
  if (nt->opt.pc == NEWTON_PC_LINEARIZED) {
    nt->lin.a = nt->st.dt * ctx->opt.M * MODEL_BENDING_C;
    PetscCall(LinearizedPrepare(&nt->lin, nt->phi));
  }
  /* c (K + s)^2 >= c K^2 + 1/(dt M) where K is small: the pseudo-time term's share of the shift */
  if (nt->opt.pc == NEWTON_PC_FACTORED) PetscCall(FactoredPrepare(&nt->fac, nt->phi, 1 / PetscSqrtReal(MODEL_BENDING_C * nt->st.dt * ctx->opt.M)));
  for (PetscInt k = 0; k < nc; k++) PetscCall(PhiSolve(nt, Column(nt, kind[k]), nt->Z[kind[k]]));
  for (PetscInt k = 0; k < nc; k++)
    for (PetscInt l = 0; l < nc; l++) PetscCall(ConstraintRow(nt, kind[k], nt->Z[kind[l]], &nt->S[kind[k]][kind[l]]));
  if (nt->opt.deflate > 0) PetscCall(DeflationSetUp(nt));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* -newton_update profile. A Newton step moves the interface, and phi = tanh(u), u = n / (sqrt(2)
 * eps) across it, is linear in a displacement only well inside the interface: the linear update
 * phi - y is cut to max |y| = NEWTON_MAX_DPHI, and still leaves a profile error the next iteration
 * undoes (the R = 40 capsule: 125 iterations, the smooth norm alternating). In u a displacement is
 * linear: u + du, du = -y / (1 - phi^2), moves the profile rigidly when y is a displacement's
 * (measured on the capsule at R = 10, 20, 40: 7, 11, 57 iterations). The update is in u where
 * |phi| <= PROFILE_IN, in phi beyond PROFILE_OUT (the bulk sits at |phi| = 1 -+ 1e-5, on both
 * sides of 1, out of atanh's reach), a cubic ramp between. A band from 0.95 to 0.995 left the
 * tails to the linear update, which overshot the displacement there twofold (the R = 40 tip),
 * and the energy rose by 4 % on such a step. */
#define PROFILE_IN  0.999
#define PROFILE_OUT 0.9999
/* the largest shift of u in one step: 1 is a displacement of the interface by sqrt(2) eps */
#define NEWTON_MAX_DU 1.0
/* the shift of u cuts the step where |phi| <= PROFILE_CORE; beyond, in the tails, it is clipped
 * point by point: there a correction of the profile that is no displacement, small in phi, is a
 * large shift of u (the 3D octant sphere with m: du 3.4 in the tails where the interface moves by
 * 0.6 in u; cut by it, 11 iterations instead of 8) */
#define PROFILE_CORE 0.99

static PetscReal ProfileWeight(PetscReal p)
{
  PetscReal t = (PROFILE_OUT - PetscAbsReal(p)) / (PROFILE_OUT - PROFILE_IN);
  if (t <= 0) return 0;
  if (t >= 1) return 1;
  return t * t * (3 - 2 * t);
}

/* w = x - lambda y, on phi's rows by the update of -newton_update */
static PetscErrorCode Update(Newton *nt, Vec x, Vec y, PetscReal lambda, Vec w)
{
  const PetscScalar *a, *d;
  PetscScalar       *b;
  PetscInt           n;

  PetscFunctionBeginUser;
  PetscCall(VecWAXPY(w, -lambda, y, x));
  if (nt->opt.update == NEWTON_UPDATE_LINEAR) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(VecGetLocalSize(nt->phi, &n));
  PetscCall(VecGetArrayRead(x, &a));
  PetscCall(VecGetArrayRead(y, &d));
  PetscCall(VecGetArray(w, &b));
  for (PetscInt i = 0; i < n; i++) {
    PetscReal p = a[i], wt = ProfileWeight(p);
    if (wt > 0) {
      PetscReal du = PetscMax(PetscMin(-lambda * d[i] / (1 - p * p), NEWTON_MAX_DU), -NEWTON_MAX_DU);
      b[i]         = wt * PetscTanhReal(PetscAtanhReal(p) + du) + (1 - wt) * b[i];
    }
  }
  PetscCall(VecRestoreArray(w, &b));
  PetscCall(VecRestoreArrayRead(y, &d));
  PetscCall(VecRestoreArrayRead(x, &a));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The factor a step y from x is cut by: to max |y| = NEWTON_MAX_DPHI where the update is linear in
 * phi (everywhere, or in the profile update's bulk and ramp), to max |du| = NEWTON_MAX_DU in the
 * profile update's core. */
static PetscErrorCode StepCut(Newton *nt, Vec x, Vec y, PetscReal *cut)
{
  const PetscScalar *a, *d;
  PetscInt           n;
  PetscReal          m[2] = {0, 0};

  PetscFunctionBeginUser;
  PetscCall(VecGetLocalSize(nt->phi, &n));
  PetscCall(VecGetArrayRead(x, &a));
  PetscCall(VecGetArrayRead(y, &d));
  for (PetscInt i = 0; i < n; i++) {
    PetscReal p = a[i], wt = nt->opt.update == NEWTON_UPDATE_PROFILE ? ProfileWeight(p) : 0;
    if (nt->opt.update == NEWTON_UPDATE_PROFILE && PetscAbsReal(p) <= PROFILE_CORE) m[1] = PetscMax(m[1], PetscAbsReal(d[i]) / (1 - p * p));
    if (wt < 1) m[0] = PetscMax(m[0], PetscAbsReal(d[i]));
  }
  PetscCall(VecRestoreArrayRead(y, &d));
  PetscCall(VecRestoreArrayRead(x, &a));
  PetscCallMPI(MPIU_Allreduce(MPI_IN_PLACE, m, 2, MPIU_REAL, MPIU_MAX, nt->ctx->em->grid->comm));
  PetscCall(PetscInfo(nt->snes, "newton: step max|dphi| %g max|du| %g\n", (double)m[0], (double)m[1]));
  *cut = PetscMin(m[0] > 0 ? NEWTON_MAX_DPHI / m[0] : PETSC_MAX_REAL, m[1] > 0 ? NEWTON_MAX_DU / m[1] : PETSC_MAX_REAL);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode LimitStep(SNESLineSearch ls, Vec x, Vec y, PetscBool *changed, void *ptr)
{
  Newton   *nt = (Newton *)ptr;
  PetscReal cut;

  PetscFunctionBeginUser;
  (void)ls;
  PetscCall(StepCut(nt, x, y, &cut));
  *changed = (PetscBool)(cut < 1);
  if (cut < 1) PetscCall(VecScale(y, cut));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The norm the pseudo-time step is controlled by: of u = (I - Lap_2/2)^{-2} F_phi / (4c), the
 * update the bulk's stiffness gives F, with the constraint rows. The 2-norm of F is that of its
 * stiffest part: a step that moves the shape leaves a small error in the interface's profile
 * whose c Lap_2^2 makes ||F|| jump several-fold, gone at the next iteration; SER read off ||F||
 * shrinks dt at every such jump (measured: the R = 20 capsule cycled between dt 3e3 and 6e2). */
static PetscErrorCode ControlNorm(Newton *nt, Vec f, PetscReal *norm)
{
  PetscReal lam[NEWTON_SLOTS], uu;
  PetscInt  its;

  PetscFunctionBeginUser;
  PetscCall(Unpack(nt, f, nt->t1, lam));
  PetscCall(VecPointwiseDivide(nt->t1, nt->t1, nt->sqw));
  PetscCall(HelmholtzSolveP(&nt->H, nt->t1, nt->t2, &its));
  PetscCall(VecScale(nt->t2, 1 / (4 * MODEL_BENDING_C)));
  PetscCall(ModelInner(nt->ctx->em, nt->t2, nt->t2, &uu));
  for (PetscInt k = 0; k < NEWTON_SLOTS; k++) uu += lam[k] * lam[k];
  *norm = PetscSqrtReal(uu);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The Lagrangian E + gamma (A - A0) + dp (V - V0) + f . G of energies e at the multipliers lam
 * (relax's augmented energy without penalties): its phi derivative is F's phi rows, so the merit
 * of -newton_merit energy. */
static PetscReal Lagrangian(const Newton *nt, const Energies *e, const PetscReal lam[NEWTON_SLOTS])
{
  Constraints c = Exact(nt, lam);
  return ConstraintsAugmentedEnergy(&c, e);
}

/* -newton_merit energy, a FREE iteration whose step descends the Lagrangian L: back along it, to
 * the minimum of the parabola through L(0), its slope s and L(lambda) (kept within [0.1, 0.5] of
 * lambda), until L falls by at least ARMIJO s lambda (plus round-off). A quadratic model puts that
 * minimum at lambda = 1, so Newton's end game is the full step; far from the minimum the energy
 * along a shape step is not quadratic (measured on the R = 40 capsule with -newton_deflate 4: its
 * minimum at half the step, the full step 1.1e-3 above the start). s is a difference of L over the
 * first SLOPE_STEP of the step, not <F, y>: the compact scheme's residual is the discrete energy's
 * gradient only to truncation error (measured on the R = 20 capsule near its steady state: <F, y>
 * -1.5e-11, L rising by 7.4e-10 along the step). A step with s above -NEWTON_MERIT_MIN L is left to
 * the control norm's rule: uphill (towards a saddle), or so flat that that mismatch may decide
 * (the 3D octant sphere: a step at 4e-6 of the first residual cut to 0.17 for a rise of 1.6e-11,
 * three iterations more). Returns whether it decided; if not, w is the full step. */
#define NEWTON_ARMIJO 1e-4
#define SLOPE_STEP    1e-3
#define NEWTON_MERIT_MIN 1e-6
static PetscErrorCode EnergySearch(Newton *nt, Vec x, Vec y, Vec w, PetscReal *lambda, PetscBool *done)
{
  PetscReal s, lam[NEWTON_SLOTS], L0, L1;

  PetscFunctionBeginUser;
  *done = PETSC_FALSE;
  if (nt->opt.merit != NEWTON_MERIT_ENERGY || nt->mode != NEWTON_FREE) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(Unpack(nt, x, nt->t1, lam));
  L0 = Lagrangian(nt, &nt->e0, lam);
  PetscCall(Update(nt, x, y, SLOPE_STEP, w));
  PetscCall(FormFunction(nt->snes, w, nt->f, nt));
  s = (Lagrangian(nt, &nt->e, lam) - L0) / SLOPE_STEP;
  PetscCall(Update(nt, x, y, *lambda, w));
  if (!(s < -NEWTON_MERIT_MIN * PetscAbsReal(L0))) PetscFunctionReturn(PETSC_SUCCESS);
  for (PetscInt k = 0;; k++) {
    PetscCall(FormFunction(nt->snes, w, nt->f, nt));
    L1 = Lagrangian(nt, &nt->e, lam);
    PetscCall(PetscInfo(nt->snes, "newton: step length %g, Lagrangian %+.3e (slope %.3e), E %+.3e, A %+.3e, V %+.3e\n", (double)*lambda, (double)(L1 - L0), (double)s, (double)(nt->e.E - nt->e0.E), (double)(nt->e.A - nt->e0.A), (double)(nt->e.V - nt->e0.V)));
    if (L1 <= L0 + NEWTON_ARMIJO * *lambda * s + 1e-14 * PetscAbsReal(L0) || k == NEWTON_HALVINGS) break;
    PetscReal t = -s * *lambda * *lambda / (2 * (L1 - L0 - s * *lambda));
    *lambda     = PetscMin(PetscMax(t, 0.1 * *lambda), 0.5 * *lambda);
    PetscCall(Update(nt, x, y, *lambda, w));
  }
  *done = PETSC_TRUE;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* After the energy's search, or instead of it: where the step lands with the control norm risen
 * more than NEWTON_RISE-fold, back along it, halving, a few times (each a residual, where a retry
 * at a smaller dt is a new linear solve; measured on the R = 20 capsule: ten retries in a row at
 * one iteration). */
static PetscErrorCode Backtrack(SNESLineSearch ls, Vec x, Vec y, Vec w, PetscBool *changed_y, PetscBool *changed_w, void *ptr)
{
  Newton   *nt = (Newton *)ptr;
  PetscReal c, lambda = 1;
  PetscBool done;

  PetscFunctionBeginUser;
  (void)ls;
  *changed_y = PETSC_FALSE;
  *changed_w = (PetscBool)(nt->opt.update != NEWTON_UPDATE_LINEAR);
  PetscCall(Update(nt, x, y, lambda, w));
  PetscCall(EnergySearch(nt, x, y, w, &lambda, &done));
  nt->descended = done;
  if (lambda < 1) *changed_w = PETSC_TRUE;
  for (PetscInt k = 0; !done && k < NEWTON_HALVINGS; k++) {
    PetscCall(FormFunction(nt->snes, w, nt->f, nt));
    PetscCall(ControlNorm(nt, nt->f, &c));
    if (c <= NEWTON_RISE * nt->st.fprev) break;
    lambda /= 2;
    PetscCall(Update(nt, x, y, lambda, w));
    *changed_w = PETSC_TRUE;
  }
  PetscCall(PetscInfo(nt->snes, "newton: step length %g\n", (double)lambda));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* One Newton iteration per SNESSolve: the run loop, not SNES, decides when the state is steady. */
static PetscErrorCode OneIteration(SNES snes, PetscInt it, PetscReal xnorm, PetscReal snorm, PetscReal fnorm, SNESConvergedReason *reason, void *ptr)
{
  PetscFunctionBeginUser;
  (void)snes, (void)xnorm, (void)snorm, (void)ptr;
  *reason = SNES_CONVERGED_ITERATING;
  if (PetscIsInfOrNanReal(fnorm)) *reason = SNES_DIVERGED_FNORM_NAN;
  else if (it >= 1) *reason = SNES_CONVERGED_ITS;
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode CreateVectors(Newton *nt)
{
  Vec         tmpl = nt->ctx->R;
  PetscInt    n, kind[NEWTON_SLOTS];
  PetscMPIInt rank;
  MPI_Comm    comm = nt->ctx->em->grid->comm;

  PetscFunctionBeginUser;
  nt->nc = Slots(nt, kind);
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCall(VecGetLocalSize(tmpl, &n));
  PetscCall(VecCreateMPI(comm, n + (rank ? 0 : nt->nc), PETSC_DETERMINE, &nt->x));
  PetscCall(VecDuplicate(nt->x, &nt->f));
  PetscCall(VecDuplicate(nt->x, &nt->f0));
  PetscCall(VecDuplicate(nt->x, &nt->xsave));
  Vec *v[] = {&nt->phi, &nt->r, &nt->sqw, &nt->t1, &nt->t2, &nt->bA, &nt->half, &nt->dgA, &nt->base, &nt->dphi, &nt->nsph};
  for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) PetscCall(VecDuplicate(tmpl, v[i]));
  for (PetscInt k = 0; k < nt->nc; k++) PetscCall(VecDuplicate(tmpl, &nt->Z[kind[k]]));
  for (PetscInt d = 0; d < 3; d++)
    if (nt->im->con.centroid[d]) PetscCall(VecDuplicate(tmpl, &nt->bX[d]));
  PetscCall(VecSet(nt->half, 0.5));
  PetscCall(ModelSqrtWeights(nt->ctx->em, nt->sqw));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The Krylov solver of the shell Jacobian. The residual of a slow shape mode's error is tiny in
 * the 2-norm, so a right-preconditioned solve to 1e-4 still leaves the step wrong along it
 * (measured on the R = 20 capsule: 62 iterations against 31 with exact solves); the left-
 * preconditioned residual weights it by P^{-1}: 30 iterations at 180 Krylov steps each, against
 * 300 to 1e-6 on the right. Left needs a fixed linear P: the Helmholtz pair (the direct solve, or
 * PCG to -solver_tol, nearly so); the factored K solves' CG and the linearized operator's inner
 * FGMRES are not: FGMRES on the right. With the factored P the shape modes' errors are no longer
 * hidden (P^{-1} J is near I on them), and its Krylov counts are small (R = 20: 20 per iteration). The defaults come before SNESSetFromOptions: every -snes_ and -ksp_ option overrides. */
static PetscErrorCode CreateSolver(Newton *nt)
{
  MPI_Comm comm = nt->ctx->em->grid->comm;
  PetscInt n, N;
  KSP            ksp;
  PC             pc;
  SNESLineSearch ls;
  PetscBool      linear = (PetscBool)(nt->opt.pc == NEWTON_PC_HELMHOLTZ);

  PetscFunctionBeginUser;
  PetscCall(SNESCreate(comm, &nt->snes));
  PetscCall(SNESSetFunction(nt->snes, nt->f, FormFunction, nt));
  PetscCall(MatCreateSNESMF(nt->snes, &nt->mffd));
  /* ||x|| of every base point, not the first one's (WP's default): a restart then repeats a run */
  PetscCall(MatMFFDWPSetComputeNormU(nt->mffd, PETSC_TRUE));
  PetscCall(VecGetLocalSize(nt->x, &n));
  PetscCall(VecGetSize(nt->x, &N));
  PetscCall(MatCreateShell(comm, n, n, N, N, nt, &nt->J));
  PetscCall(MatShellSetOperation(nt->J, MATOP_MULT, (void (*)(void))JacobianMult));
  PetscCall(SNESSetJacobian(nt->snes, nt->J, nt->J, FormJacobian, nt));
  PetscCall(SNESSetTolerances(nt->snes, 0, 0, 0, 1, PETSC_DEFAULT));
  PetscCall(SNESSetConvergenceTest(nt->snes, OneIteration, nt, NULL));
  /* a Krylov solve cut at -ksp_max_it still gives a step that lowers the residual's left-
   * preconditioned norm; refusing it shrank dt at every third iteration of the R = 40 capsule,
   * which then crept (257 iterations to 2e-5) where taking it converged (125 to 1e-8) */
  PetscCall(SNESSetMaxLinearSolveFailures(nt->snes, PETSC_MAX_INT));
  /* the full step: the pseudo-time step is the globalization; a backtracking search would fit
   * its model of ||F|| to the unshifted Jacobian and cut the shifted step short */
  PetscCall(SNESGetLineSearch(nt->snes, &ls));
  PetscCall(SNESLineSearchSetType(ls, SNESLINESEARCHBASIC));
  PetscCall(SNESLineSearchSetPreCheck(ls, LimitStep, nt));
  PetscCall(SNESLineSearchSetPostCheck(ls, Backtrack, nt));
  PetscCall(SNESGetKSP(nt->snes, &ksp));
  PetscCall(KSPSetType(ksp, linear ? KSPGMRES : KSPFGMRES));
  PetscCall(KSPGMRESSetRestart(ksp, 200));
  PetscCall(KSPSetTolerances(ksp, NEWTON_KSP_RTOL, PETSC_DEFAULT, PETSC_DEFAULT, 300));
  PetscCall(KSPSetPCSide(ksp, linear ? PC_LEFT : PC_RIGHT));
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(PCSetType(pc, PCSHELL));
  PetscCall(PCShellSetContext(pc, nt));
  PetscCall(PCShellSetApply(pc, nt->opt.deflate > 0 ? PCApplyDeflated : PCApplyBordered));
  PetscCall(PCShellSetName(pc, "vesicle: phi block by the factored c K^2, the Helmholtz pair or the linearized operator, multipliers by their Schur complement"));
  PetscCall(SNESSetFromOptions(nt->snes));
  PetscCall(KSPGetTolerances(ksp, &nt->ksp_rtol, NULL, NULL, NULL)); /* -ksp_rtol's, for LinearTolerance */
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Create(StepContext *ctx, Image *im, const NewtonOptions *o, PetscBool hyperplane, Newton *nt)
{
  const StepOptions *so = &ctx->opt;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(nt, sizeof *nt));
  nt->opt = *o, nt->ctx = ctx, nt->im = im, nt->who = ctx->who;
  nt->hyperplane = hyperplane, nt->mode = hyperplane ? NEWTON_HYPERPLANE : NEWTON_FREE;
  nt->st.dt = so->dt;
  nt->dfl.H = o->deflate;
  PetscCall(CreateVectors(nt));
  PetscCall(HelmholtzCreate(ctx->em->grid, 0.5, so->solver, so->solver_tol, 200, &nt->H));
  if (o->pc == NEWTON_PC_LINEARIZED) PetscCall(LinearizedCreate(&nt->H, ctx->em->m, so->dt * so->M * MODEL_BENDING_C, so->ksp_rtol, ctx->R, &nt->lin));
  if (o->pc == NEWTON_PC_FACTORED) PetscCall(FactoredCreate(&nt->H, ctx->em->m, o->shift, MODEL_BENDING_C, (PetscBool)(o->cycle == NEWTON_CYCLE_K), ctx->R, &nt->fac));
  if (o->jacobian == NEWTON_JACOBIAN_ANALYTIC) PetscCall(SecondVariationCreate(ctx->em, &nt->sv));
  PetscCall(CreateSolver(nt));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode NewtonCreate(StepContext *ctx, Image *im, const NewtonOptions *o, Newton *nt)
{
  PetscFunctionBeginUser;
  PetscCall(Create(ctx, im, o, PETSC_FALSE, nt));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode NewtonCreateHyperplane(StepContext *ctx, Image *im, const NewtonOptions *o, Newton *nt)
{
  PetscFunctionBeginUser;
  PetscCall(Create(ctx, im, o, PETSC_TRUE, nt));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode NewtonDestroy(Newton *nt)
{
  PetscFunctionBeginUser;
  PetscCall(SNESDestroy(&nt->snes));
  PetscCall(MatDestroy(&nt->J));
  PetscCall(MatDestroy(&nt->mffd));
  Vec *v[] = {&nt->x, &nt->f, &nt->f0, &nt->xsave, &nt->phi, &nt->r, &nt->sqw, &nt->t1, &nt->t2, &nt->bA, &nt->half, &nt->dgA, &nt->base, &nt->dphi, &nt->nsph};
  for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) PetscCall(VecDestroy(v[i]));
  for (PetscInt k = 0; k < NEWTON_SLOTS; k++) PetscCall(VecDestroy(&nt->Z[k]));
  for (PetscInt d = 0; d < 3; d++) PetscCall(VecDestroy(&nt->bX[d]));
  PetscCall(LinearizedDestroy(&nt->lin));
  PetscCall(FactoredDestroy(&nt->fac));
  PetscCall(DeflationDestroy(&nt->dfl));
  PetscCall(SecondVariationDestroy(&nt->sv));
  if (nt->H.grid) PetscCall(HelmholtzDestroy(&nt->H));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* HYPERPLANE, after F of the state: the tangent's multiplier that leaves the phi rows normal to
 * tau, mu = -<tau, R>, into x and F (whose phi rows gain mu sqrt(w) tau): the tangent has changed
 * since the last iteration, and the last mu belonged to the old one. */
static PetscErrorCode TangentStart(Newton *nt)
{
  Image    *im = nt->im;
  PetscReal lam[NEWTON_SLOTS], mu, nn = 1;
  Vec       n = nt->tau;

  PetscFunctionBeginUser;
  ImageMultipliers(im, lam);
  if (nt->mode == NEWTON_SPHERE) { /* n = (phi - pivot)/radius, not unit off the sphere: mu by least squares */
    PetscCall(VecWAXPY(nt->nsph, -1.0, nt->pivot, im->phi));
    PetscCall(VecScale(nt->nsph, 1 / nt->radius));
    n = nt->nsph;
    PetscCall(ModelInner(nt->ctx->em, n, n, &nn));
  }
  PetscCall(VecPointwiseDivide(nt->dphi, nt->r, nt->sqw));
  PetscCall(ModelInner(nt->ctx->em, n, nt->dphi, &mu));
  lam[NEWTON_TANGENT] = -mu / nn;
  PetscCall(VecPointwiseMult(nt->dphi, n, nt->sqw));
  PetscCall(VecAXPY(nt->r, lam[NEWTON_TANGENT], nt->dphi));
  PetscCall(Pack(nt, im->phi, lam, nt->x));
  PetscCall(AddPhi(nt, lam[NEWTON_TANGENT], n, nt->f0));
  nt->mu = lam[NEWTON_TANGENT];
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The state the iteration starts from: its energies and residual into the image, and the
 * pseudo-time step grown by the control norm's fall (switched evolution relaxation), capped; a
 * rise that was taken keeps it (the rise is the next iteration's to undo). */
static PetscErrorCode Start(Newton *nt, PetscReal *fnorm)
{
  Image    *im = nt->im;
  PetscReal lam[NEWTON_SLOTS];

  PetscFunctionBeginUser;
  ImageMultipliers(im, lam);
  PetscCall(Pack(nt, im->phi, lam, nt->x));
  if (nt->hyperplane && nt->mode == NEWTON_HYPERPLANE) PetscCall(VecCopy(im->phi, nt->base));
  PetscCall(FormFunction(nt->snes, nt->x, nt->f0, nt));
  if (nt->hyperplane) PetscCall(TangentStart(nt));
  im->e = nt->e0 = nt->e;
  im->Eaug = ConstraintsAugmentedEnergy(&im->con, &im->e);
  PetscCall(VecNorm(nt->r, NORM_2, &im->resnorm));
  PetscCall(ControlNorm(nt, nt->f0, fnorm));
  /* a slow shape mode makes the norm fall by a percent a step at a small dt: SER's ratio alone
   * would keep dt there, so a step that lowered it at least doubles dt */
  if (nt->st.fprev > 0 && *fnorm > 0) {
    PetscReal q = nt->st.fprev / *fnorm;
    if (q >= 1) nt->st.dt = PetscMin(nt->st.dt * PetscMax(q, NEWTON_GROW), nt->opt.dt_max);
    else if (nt->opt.ser_both) nt->st.dt = PetscMax(nt->st.dt * PetscPowReal(q, nt->opt.ser_power), nt->ctx->opt.dt);
  }
  nt->st.fprev = *fnorm;
  PetscCall(PetscInfo(nt->snes, "newton: dt %g control norm %g\n", (double)nt->st.dt, (double)*fnorm));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The Krylov solve's relative tolerance: -ksp_rtol's, or, where the caller stops at a target
 * residual, no tighter than the fraction NEWTON_KSP_TARGET of it needs (Eisenstat and Walker's
 * point: an iteration whose quadratic remainder is already below the target needs its linear
 * step only that far), at most NEWTON_KSP_RTOL_MAX. */
static PetscErrorCode LinearTolerance(Newton *nt)
{
  KSP       ksp;
  PetscReal rtol = nt->ksp_rtol, r = nt->im->resnorm;

  PetscFunctionBeginUser;
  if (nt->target > 0 && r > 0) rtol = PetscMax(rtol, PetscMin(NEWTON_KSP_RTOL_MAX, NEWTON_KSP_TARGET * nt->target / r));
  PetscCall(SNESGetKSP(nt->snes, &ksp));
  PetscCall(KSPSetTolerances(ksp, rtol, PETSC_DEFAULT, PETSC_DEFAULT, PETSC_DEFAULT));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode NewtonTake(Newton *nt)
{
  Image              *im   = nt->im;
  MPI_Comm            comm = nt->ctx->em->grid->comm;
  SNESConvergedReason reason;
  PetscReal           fnorm, fnew, lam[NEWTON_SLOTS];
  PetscInt            slot[CON_SLOTS], m;
  PetscInt            lits;
  Vec                 fvec;
  char                why[128];

  PetscFunctionBeginUser;
  PetscCall(Start(nt, &fnorm));
  PetscCall(LinearTolerance(nt));
  PetscReal dt0 = nt->st.dt;
  im->solves = 0, im->miss = 0;
  for (PetscInt attempt = 0;; attempt++) {
    nt->descended = PETSC_FALSE;
    PetscCall(VecCopy(nt->x, nt->xsave));
    PetscCall(SNESSetInitialFunction(nt->snes, nt->f0));
    PetscCall(SNESSolve(nt->snes, NULL, nt->x));
    PetscCall(SNESGetConvergedReason(nt->snes, &reason));
    PetscCall(SNESGetLinearSolveIterations(nt->snes, &lits));
    PetscCall(SNESGetFunction(nt->snes, &fvec, NULL, NULL));
    PetscCall(ControlNorm(nt, fvec, &fnew));
    im->solves += lits;
    /* a step the energy's search took is kept whatever the control norm did: the energy is the
     * merit, and the rise is the interface profile's error after a shape step, which the next
     * iteration removes; retrying it at dt/4 kept dt from growing (the R = 40 capsule: 24
     * iterations with such retries, 17 without; R = 80: 82 and 64) */
    if (reason > 0 && (fnew <= NEWTON_RISE * fnorm || nt->descended)) break;
    if (reason > 0) PetscCall(PetscSNPrintf(why, sizeof why, "the residual rose %.3g-fold", (double)(fnew / fnorm)));
    else PetscCall(PetscSNPrintf(why, sizeof why, "SNES %s", SNESConvergedReasons[reason]));
    PetscCall(VecCopy(nt->xsave, nt->x)); /* the state is kept: the next try starts from it */
    if (attempt == NEWTON_RETRIES) nt->st.dt = dt0; /* and so is the step, for a restart with other options */
    PetscCheck(attempt < NEWTON_RETRIES, comm, PETSC_ERR_NOT_CONVERGED, "newton: the iteration failed %d times from the same state (last: %s at pseudo-time step %.3g); the state is kept in the checkpoint", (int)attempt + 1, why, (double)(dt0 * PetscPowReal(NEWTON_SHRINK, (PetscReal)attempt)));
    PetscCall(PetscFPrintf(comm, stderr, "%s: newton: %s at pseudo-time step %.3g; retried from the same state at %.3g\n", nt->who, why, (double)nt->st.dt, (double)(NEWTON_SHRINK * nt->st.dt)));
    nt->st.dt *= NEWTON_SHRINK;
  }
  PetscCall(Unpack(nt, nt->x, im->phi, lam));
  m = ConstraintsOn(&im->con, slot);
  for (PetscInt p = 0; p < m; p++) *ConstraintsMultiplier(&im->con, slot[p]) = lam[slot[p]];
  im->con.started = PETSC_TRUE;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode NewtonTakeImage(Newton *nt, Image *im, NewtonMode mode, Vec tau, NewtonState *st)
{
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  PetscCheck(nt->hyperplane == (mode == NEWTON_HYPERPLANE || mode == NEWTON_SPHERE), nt->ctx->em->grid->comm, PETSC_ERR_ARG_WRONGSTATE, "newton: a solver with the tangent's slot takes HYPERPLANE and SPHERE iterations only, and only it");
  PetscCheck(mode == NEWTON_FREE || tau, nt->ctx->em->grid->comm, PETSC_ERR_ARG_NULL, "newton: a string image's iteration needs its tangent");
  nt->im = im, nt->mode = mode, nt->tau = tau, nt->st = *st;
  ierr    = NewtonTake(nt);
  *st     = nt->st; /* a failure leaves the step it ended at (NewtonTake): the run's to report */
  PetscCall(ierr);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode NewtonMeasure(Newton *nt, PetscReal *resnorm, PetscReal g[NEWTON_SLOTS], PetscReal *mu)
{
  Image    *im = nt->im;
  PetscReal lam[NEWTON_SLOTS], r2;

  PetscFunctionBeginUser;
  ImageMultipliers(im, lam);
  PetscCall(Pack(nt, im->phi, lam, nt->x));
  if (nt->hyperplane && nt->mode == NEWTON_HYPERPLANE) PetscCall(VecCopy(im->phi, nt->base));
  PetscCall(FormFunction(nt->snes, nt->x, nt->f0, nt));
  nt->mu = 0;
  if (nt->hyperplane) PetscCall(TangentStart(nt));
  PetscCall(Unpack(nt, nt->f0, nt->t1, g));
  PetscCall(VecNorm(nt->r, NORM_2, &r2));
  *resnorm = r2;
  *mu = nt->mu;
  PetscFunctionReturn(PETSC_SUCCESS);
}
