/* The `-solver fft` direct solve of (I - s Lap_2) u = f with zero-flux walls: DCT-II in every
 * direction (3D), or DCT-II in z and Thomas in r of the r-weighted operator (r-z). It is the same
 * operator helmholtz.c assembles for hypre, solved to round-off instead of to a tolerance. */
#include "solve/helmholtz_fft.h"
#include <fftw3.h>
/* FFTW_ESTIMATE, not MEASURE: a measured plan is picked by timing, so two processes (a restart,
 * another rank count, two runs) may run different plans whose round-off differs; Newton's discrete
 * decisions (step cuts, pseudo-time growth) amplified that to 1e-4 between 1 and 2 ranks of a
 * string in 40 iterations. An estimated plan is the same in every process: bit-for-bit repeats. */
#define FFT_PLANNER FFTW_ESTIMATE

struct HelmholtzFFT {
  PetscInt   dim, N[3], n;
  fftw_plan  fwd, inv;
  double    *buf;
  PetscReal *sym[3];      /* 3D: s times the second-difference symbol along each direction */
  PetscReal *w, *ip, *up; /* r-z: Thomas multipliers and inverse pivots per z-mode, r-rows' super-diagonal */
  PetscReal  norm;        /* FFTW's unnormalised DCT-II/DCT-III pair */
};

/* A zero-flux wall makes the cell-centred second difference the DCT-II's eigenvector family,
 * with eigenvalue -(2 - 2 cos(pi k / N)) / h^2. */
static PetscErrorCode Symbol(PetscInt N, PetscReal h, PetscReal s, PetscReal **sym)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(N, sym));
  for (PetscInt k = 0; k < N; k++) (*sym)[k] = s * (2 - 2 * PetscCosReal(PETSC_PI * k / N)) / (h * h);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode SetUp3D(const Grid *g, PetscReal s, HelmholtzFFT *F)
{
  PetscFunctionBeginUser;
  for (int d = 0; d < 3; d++) PetscCall(Symbol(g->N[d], g->h[d], s, &F->sym[d]));
  F->norm = 1.0 / (8.0 * g->N[0] * g->N[1] * g->N[2]);
  /* FFTW is row-major and the field is x-fastest: the slowest direction goes first */
  F->fwd = fftw_plan_r2r_3d((int)g->N[2], (int)g->N[1], (int)g->N[0], F->buf, F->buf, FFTW_REDFT10, FFTW_REDFT10, FFTW_REDFT10, FFT_PLANNER);
  F->inv = fftw_plan_r2r_3d((int)g->N[2], (int)g->N[1], (int)g->N[0], F->buf, F->buf, FFTW_REDFT01, FFTW_REDFT01, FFTW_REDFT01, FFT_PLANNER);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The r-rows are divided by r_i (same solution, no weighting of the right-hand side); they stay
 * diagonally dominant, so Thomas without pivoting is stable. The factors depend on the z-mode
 * only through the diagonal, and are kept so that a solve is two sweeps. */
static PetscErrorCode SetUpRZ(const Grid *g, PetscReal s, HelmholtzFFT *F)
{
  PetscInt      nr = g->N[0], nz = g->N[1];
  int           n = (int)nz;
  fftw_r2r_kind k10 = FFTW_REDFT10, k01 = FFTW_REDFT01;
  PetscReal     hr2 = g->h[0] * g->h[0], *lo, *mu;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(nr * nz, &F->w));
  PetscCall(PetscMalloc1(nr * nz, &F->ip));
  PetscCall(PetscMalloc1(nr, &F->up));
  PetscCall(PetscMalloc1(nr, &lo));
  PetscCall(Symbol(nz, g->h[1], s, &mu));
  for (PetscInt i = 0; i < nr; i++) {
    PetscReal r = g->x[0][i]; /* the weight helmholtz.c assembles with: same operator to the bit */
    lo[i]       = -s * (i * g->h[0]) / (r * hr2); /* zero at the axis: r_{-1/2} = 0 */
    F->up[i]    = i == nr - 1 ? 0 : -s * ((i + 1) * g->h[0]) / (r * hr2);
  }
  for (PetscInt m = 0; m < nz; m++) {
    PetscReal *w = F->w + m * nr, *ip = F->ip + m * nr;
    for (PetscInt i = 0; i < nr; i++) {
      PetscReal d = 1 + mu[m] - lo[i] - F->up[i];
      w[i]        = i ? lo[i] * ip[i - 1] : 0;
      if (i) d -= w[i] * F->up[i - 1];
      ip[i] = 1 / d;
    }
  }
  PetscCall(PetscFree(lo));
  PetscCall(PetscFree(mu));
  F->norm = 1.0 / (2.0 * nz);
  F->fwd  = fftw_plan_many_r2r(1, &n, (int)nr, F->buf, NULL, (int)nr, 1, F->buf, NULL, (int)nr, 1, &k10, FFT_PLANNER);
  F->inv  = fftw_plan_many_r2r(1, &n, (int)nr, F->buf, NULL, (int)nr, 1, F->buf, NULL, (int)nr, 1, &k01, FFT_PLANNER);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode HelmholtzFFTCreate(const Grid *g, PetscReal s, HelmholtzFFT **F)
{
  HelmholtzFFT *f;

  PetscFunctionBeginUser;
  PetscCheck(g->nlocal == g->N[0] * g->N[1] * g->N[2], g->comm, PETSC_ERR_ARG_WRONG, "the FFT Helmholtz solve needs the whole grid on one rank");
  PetscCall(PetscNew(&f));
  *F     = f; /* before anything can fail, so that HelmholtzFFTDestroy frees a partial set-up */
  f->dim = g->dim, f->n = g->nlocal;
  for (int d = 0; d < 3; d++) f->N[d] = g->N[d];
  f->buf = fftw_malloc(sizeof(double) * (size_t)f->n);
  PetscCheck(f->buf, PETSC_COMM_SELF, PETSC_ERR_MEM, "fftw_malloc failed");
  if (g->axisymmetric) PetscCall(SetUpRZ(g, s, f));
  else PetscCall(SetUp3D(g, s, f));
  PetscCheck(f->fwd && f->inv, PETSC_COMM_SELF, PETSC_ERR_LIB, "FFTW could not plan the transforms");
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode HelmholtzFFTDestroy(HelmholtzFFT **F)
{
  HelmholtzFFT *f = *F;

  PetscFunctionBeginUser;
  if (!f) PetscFunctionReturn(PETSC_SUCCESS);
  if (f->fwd) fftw_destroy_plan(f->fwd);
  if (f->inv) fftw_destroy_plan(f->inv);
  if (f->buf) fftw_free(f->buf);
  for (int d = 0; d < 3; d++) PetscCall(PetscFree(f->sym[d]));
  PetscCall(PetscFree(f->w));
  PetscCall(PetscFree(f->ip));
  PetscCall(PetscFree(f->up));
  PetscCall(PetscFree(*F));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static void DivideSymbols3D(HelmholtzFFT *F)
{
  const PetscReal *sx = F->sym[0], *sy = F->sym[1], *sz = F->sym[2];
  double          *x  = F->buf;

  for (PetscInt k = 0; k < F->N[2]; k++)
    for (PetscInt j = 0; j < F->N[1]; j++, x += F->N[0])
      for (PetscInt i = 0; i < F->N[0]; i++) x[i] *= F->norm / (1 + sx[i] + sy[j] + sz[k]);
}

/* The transform's normalisation is folded into the forward sweep: one pass less over the field. */
static void ThomasRZ(HelmholtzFFT *F)
{
  PetscInt nr = F->N[0];

  for (PetscInt m = 0; m < F->N[1]; m++) {
    double          *x = F->buf + m * nr;
    const PetscReal *w = F->w + m * nr, *ip = F->ip + m * nr;
    x[0] *= F->norm;
    for (PetscInt i = 1; i < nr; i++) x[i] = F->norm * x[i] - w[i] * x[i - 1];
    x[nr - 1] *= ip[nr - 1];
    for (PetscInt i = nr - 2; i >= 0; i--) x[i] = (x[i] - F->up[i] * x[i + 1]) * ip[i];
  }
}

/* Through the plans' own buffer: FFTW's SIMD codelets were chosen for its alignment, which a
 * PETSc array need not have; the copies also make f == u safe. */
PetscErrorCode HelmholtzFFTSolve(HelmholtzFFT *F, Vec f, Vec u)
{
  const PetscScalar *a;
  PetscScalar       *y;

  PetscFunctionBeginUser;
  PetscCall(VecGetArrayRead(f, &a));
  PetscCall(PetscArraycpy(F->buf, a, F->n));
  PetscCall(VecRestoreArrayRead(f, &a));
  fftw_execute(F->fwd);
  if (F->dim == 3) DivideSymbols3D(F);
  else ThomasRZ(F);
  fftw_execute(F->inv);
  PetscCall(VecGetArray(u, &y));
  PetscCall(PetscArraycpy(y, F->buf, F->n));
  PetscCall(VecRestoreArray(u, &y));
  PetscFunctionReturn(PETSC_SUCCESS);
}
