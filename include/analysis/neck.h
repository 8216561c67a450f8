/* The neck of an axisymmetric vesicle (paper, Eq. neck_energy): the z-chunk around the narrowest
 * waist of the phi = 0 contour where the Gaussian energy density is positive (the Gaussian
 * curvature negative), its phase-field Gaussian energy and the sharp-interface value read off the
 * contour at the chunk's boundary. */
#pragma once
#include "model/energy.h"

typedef struct {
  PetscBool found;   /* r-z only; no waist with negative Gaussian curvature: no neck */
  PetscReal r, z;    /* neck radius r_n (the waist of the phi = 0 contour) and its height, eps */
  PetscReal Z[2];    /* the chunk's lower and upper boundary (the lower one mirrored at a plane) */
  PetscReal EG;      /* E_G^neck = 35/(16 sqrt 2) eps^3 int_chunk 2 pi r k_G psi_G dr dz, 8 pi k */
  PetscReal EGsharp; /* its Canham-Helfrich counterpart from the contour at the boundaries, 8 pi k
                      (NAN with k_G a field, which has no boundary form) */
} Neck;

/* The neck of phi; dens is the Gaussian density of phi with k_G / k = 1 (EnergyGaussianDensity),
 * and the model must hold phi's derivatives (that call leaves them). Collective; the result is
 * the same on every rank. */
PetscErrorCode NeckMeasure(EnergyModel *em, const Scene *s, Vec phi, Vec dens, Neck *nk);
