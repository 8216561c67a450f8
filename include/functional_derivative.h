/* The functional derivatives of the model (the paper's Appendix C) with the compact scheme:
 * mu_B, mu_G, dA/dphi, dV/dphi, pointwise per unit volume of the whole vesicle. */
#pragma once
#include "energy.h"

typedef struct {
  Vec muE; /* mu_B + mu_G: dE/dphi */
  Vec gA;  /* dA/dphi (the area functional's derivative) */
  Vec work[3];
} Derivatives;

PetscErrorCode DerivativesCreate(EnergyModel *em, Derivatives *dv);
PetscErrorCode DerivativesDestroy(Derivatives *dv);
/* Energies and derivatives of phi in one pass over the derivatives of phi. With k_G = 0 the
 * Gaussian term of mu is not added; E_G is still evaluated (the topology diagnostic). */
PetscErrorCode DerivativesEvaluate(EnergyModel *em, Vec phi, Derivatives *dv, Energies *e);
/* <a, b> over the whole vesicle: the model's quadrature times the symmetry factor. */
PetscErrorCode ModelInner(EnergyModel *em, Vec a, Vec b, PetscReal *ab);
