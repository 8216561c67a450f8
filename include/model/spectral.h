/* Cosine/sine-transform derivatives of the mirrored field (FFTW, one rank): the paper's spectral
 * method, and, with the compact or central symbols, the modified-wavenumber form of those schemes. */
#pragma once
#include "base/petsc_compat.h"
#include <fftw3.h>

typedef enum { SYMBOL_EXACT, SYMBOL_C4, SYMBOL_E2 } SpectralSymbol;

typedef struct {
  SpectralSymbol symbol;
  PetscInt       dim, N[3];
  PetscReal      h[3];
  PetscInt       ntot;
  double        *buf;
  fftw_plan      fwd[3][2], bwd[3][2]; /* direction, parity (0 even: cosine, 1 odd: sine) */
  PetscReal     *k1[3], *k2[3];        /* symbols of d/dx and -d2/dx2 at wavenumber pi j / L */
} Spectral;

PetscErrorCode SpectralCreate(PetscInt dim, const PetscInt N[3], const PetscReal L[3], SpectralSymbol sym, Spectral **sp);
PetscErrorCode SpectralDestroy(Spectral **sp);
/* out = derivative of in (whole grid, x fastest) along dir; par is the parity of in per direction. */
PetscErrorCode SpectralApply(Spectral *sp, const PetscScalar *in, const PetscInt par[3], PetscInt dir, PetscInt order, PetscScalar *out);
