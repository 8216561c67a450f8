/* Cosine/sine-transform derivatives. An even mirrored field on the cell-centred grid expands in
 * cos(pi k x / L), k = 0..N-1 (DCT-II), an odd one in sin(pi k x / L), k = 1..N (DST-II); each
 * derivative maps one basis to the other with a symbol per wavenumber: the exact one for the
 * paper's spectral method, the modified wavenumbers of c4 or e2 to cross-check the line solves. */
#include "model/spectral.h"

static void Symbols(SpectralSymbol s, PetscReal kappa, PetscReal h, PetscReal *k1, PetscReal *k2)
{
  PetscReal t = kappa * h;
  switch (s) {
  case SYMBOL_EXACT:
    *k1 = kappa, *k2 = kappa * kappa;
    break;
  case SYMBOL_C4:
    *k1 = 1.5 * PetscSinReal(t) / (1 + 0.5 * PetscCosReal(t)) / h;
    *k2 = 2.4 * (1 - PetscCosReal(t)) / (1 + 0.2 * PetscCosReal(t)) / (h * h);
    break;
  case SYMBOL_E2:
    *k1 = PetscSinReal(t) / h;
    *k2 = 2 * (1 - PetscCosReal(t)) / (h * h);
    break;
  }
}

PetscErrorCode SpectralCreate(PetscInt dim, const PetscInt N[3], const PetscReal L[3], SpectralSymbol sym, Spectral **out)
{
  Spectral *sp;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&sp));
  sp->symbol = sym;
  sp->dim    = dim;
  sp->ntot   = 1;
  for (int d = 0; d < 3; d++) {
    sp->N[d] = d < dim ? N[d] : 1;
    sp->h[d] = (d < dim ? L[d] : 1) / sp->N[d];
    sp->ntot *= sp->N[d];
  }
  sp->buf = fftw_alloc_real((size_t)sp->ntot);
  PetscCheck(sp->buf, PETSC_COMM_SELF, PETSC_ERR_MEM, "cannot allocate the transform buffer");
  for (int d = 0; d < dim; d++) {
    PetscInt     stride = 1, outer = 1;
    for (int e = 0; e < d; e++) stride *= sp->N[e];
    for (int e = d + 1; e < 3; e++) outer *= sp->N[e];
    fftw_iodim   line = {(int)sp->N[d], (int)stride, (int)stride};
    fftw_iodim   many[2] = {{(int)stride, 1, 1}, {(int)outer, (int)(sp->N[d] * stride), (int)(sp->N[d] * stride)}};
    fftw_r2r_kind kf[2] = {FFTW_REDFT10, FFTW_RODFT10}, kb[2] = {FFTW_REDFT01, FFTW_RODFT01};
    for (int p = 0; p < 2; p++) {
      sp->fwd[d][p] = fftw_plan_guru_r2r(1, &line, 2, many, sp->buf, sp->buf, &kf[p], FFTW_ESTIMATE);
      sp->bwd[d][p] = fftw_plan_guru_r2r(1, &line, 2, many, sp->buf, sp->buf, &kb[p], FFTW_ESTIMATE);
      PetscCheck(sp->fwd[d][p] && sp->bwd[d][p], PETSC_COMM_SELF, PETSC_ERR_LIB, "FFTW could not plan a transform");
    }
    PetscCall(PetscMalloc1(sp->N[d] + 1, &sp->k1[d]));
    PetscCall(PetscMalloc1(sp->N[d] + 1, &sp->k2[d]));
    for (PetscInt k = 0; k <= sp->N[d]; k++) Symbols(sym, PETSC_PI * k / (sp->N[d] * sp->h[d]), sp->h[d], &sp->k1[d][k], &sp->k2[d][k]);
  }
  *out = sp;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode SpectralDestroy(Spectral **sp)
{
  PetscFunctionBeginUser;
  if (!*sp) PetscFunctionReturn(PETSC_SUCCESS);
  for (int d = 0; d < (*sp)->dim; d++) {
    for (int p = 0; p < 2; p++) fftw_destroy_plan((*sp)->fwd[d][p]), fftw_destroy_plan((*sp)->bwd[d][p]);
    PetscCall(PetscFree((*sp)->k1[d]));
    PetscCall(PetscFree((*sp)->k2[d]));
  }
  fftw_free((*sp)->buf);
  PetscCall(PetscFree(*sp));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Per line: FFTW coefficients -> amplitudes of the input basis -> amplitudes of the output basis
 * (symbol, and the one-index shift between the cosine index k and the sine index k - 1) ->
 * FFTW coefficients of the inverse transform. */
static void MapLine(const Spectral *sp, PetscInt d, PetscInt order, int odd_in, double *c, PetscInt st)
{
  PetscInt         N  = sp->N[d];
  const PetscReal *k1 = sp->k1[d], *k2 = sp->k2[d];
  double           in0 = 1.0 / (2 * N), in = 1.0 / N; /* FFTW scale to amplitudes */
#define C(i) c[(i) * st]
  if (!odd_in) {
    C(0) *= in0;
    for (PetscInt k = 1; k < N; k++) C(k) *= in;
  } else {
    for (PetscInt j = 0; j < N - 1; j++) C(j) *= in;
    C(N - 1) *= in0;
  }
  int odd_out = order == 1 ? !odd_in : odd_in;
  if (order == 2) {
    if (!odd_in)
      for (PetscInt k = 0; k < N; k++) C(k) *= -k2[k];
    else
      for (PetscInt j = 0; j < N; j++) C(j) *= -k2[j + 1];
  } else if (!odd_in) { /* cos k -> -k1 sin k, sine index k - 1 */
    for (PetscInt k = 1; k < N; k++) C(k - 1) = -k1[k] * C(k);
    C(N - 1) = 0;
  } else { /* sin k -> k1 cos k; cos N vanishes at every cell centre */
    for (PetscInt k = N - 1; k >= 1; k--) C(k) = k1[k] * C(k - 1);
    C(0) = 0;
  }
  if (!odd_out)
    for (PetscInt k = 1; k < N; k++) C(k) *= 0.5;
  else
    for (PetscInt j = 0; j < N - 1; j++) C(j) *= 0.5;
#undef C
}

PetscErrorCode SpectralApply(Spectral *sp, const PetscScalar *in, const PetscInt par[3], PetscInt dir, PetscInt order, PetscScalar *out)
{
  int      odd_in = par[dir] < 0, odd_out = order == 1 ? !odd_in : odd_in;
  PetscInt stride = 1, outer = 1, N = sp->N[dir];

  PetscFunctionBeginUser;
  for (int e = 0; e < dir; e++) stride *= sp->N[e];
  for (int e = dir + 1; e < 3; e++) outer *= sp->N[e];
  for (PetscInt i = 0; i < sp->ntot; i++) sp->buf[i] = in[i];
  fftw_execute(sp->fwd[dir][odd_in]);
  for (PetscInt o = 0; o < outer; o++)
    for (PetscInt q = 0; q < stride; q++) MapLine(sp, dir, order, odd_in, sp->buf + o * N * stride + q, stride);
  fftw_execute(sp->bwd[dir][odd_out]);
  for (PetscInt i = 0; i < sp->ntot; i++) out[i] = sp->buf[i];
  PetscFunctionReturn(PETSC_SUCCESS);
}
