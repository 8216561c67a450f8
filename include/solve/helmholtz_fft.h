/* The direct solve of (I - s Lap_2) u = f with zero-flux walls on one rank: cosine transforms
 * diagonalise the mirror-walled second differences (3D), or the z-differences only, leaving one
 * tridiagonal r-system per z-mode (r-z). The `-solver fft` of the relaxation. */
#pragma once
#include "base/grid.h"

typedef struct HelmholtzFFT HelmholtzFFT;

/* FFTW_MEASURE plans, made once here; g must hold the whole grid (one rank). */
PetscErrorCode HelmholtzFFTCreate(const Grid *g, PetscReal s, HelmholtzFFT **F);
PetscErrorCode HelmholtzFFTDestroy(HelmholtzFFT **F);
/* u = (I - s Lap_2)^{-1} f to round-off; f and u may be the same vector. */
PetscErrorCode HelmholtzFFTSolve(HelmholtzFFT *F, Vec f, Vec u);
