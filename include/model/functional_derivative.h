/* The functional derivatives of the model (the paper's Appendix C) with the compact scheme:
 * mu_B, mu_G, dA/dphi, dV/dphi, pointwise per unit volume of the whole vesicle. */
#pragma once
#include "model/energy.h"

typedef struct {
  Vec muE; /* mu_B + mu_G: dE/dphi */
  Vec gA;  /* dA/dphi (the area functional's derivative) */
  Vec work[3];
} Derivatives;

PetscErrorCode DerivativesCreate(EnergyModel *em, Derivatives *dv);
PetscErrorCode DerivativesDestroy(Derivatives *dv);
/* Energies and derivatives of phi in one pass over the derivatives of phi. With k_G = 0 the
 * Gaussian term of mu is not added; E_G is still evaluated (the topology diagnostic). With k_G's
 * field the Gaussian term has its gradient's terms (KGFieldTerm). */
PetscErrorCode DerivativesEvaluate(EnergyModel *em, Vec phi, Derivatives *dv, Energies *e);
/* The walls' part of dE/dphi alone into out (0 without walls), for the wall's force. */
PetscErrorCode DerivativesWalls(EnergyModel *em, Vec phi, Vec out);
/* <a, b> over the whole vesicle: the model's quadrature times the symmetry factor. */
PetscErrorCode ModelInner(EnergyModel *em, Vec a, Vec b, PetscReal *ab);
/* sqrt of ModelInner's weight of every owned cell, into sqw. */
PetscErrorCode ModelSqrtWeights(EnergyModel *em, Vec sqw);

/* The second variation: the exact linearization of DerivativesEvaluate's mu (mu_B + mu_G) and
 * dA/dphi about a base point, for the Newton step's Jacobian. d Psi_B = Lap v - W'' v,
 * d mu_B = c (Lap d Psi_B - W'' d Psi_B - W''' v Psi_B), d mu_G = -k_G c_G tr(adj(H) dH) (r-z:
 * det H = (phi_r / r)(phi_rr phi_zz - phi_rz^2)), d(dA/dphi) = c_A ((3 phi^2 - 1) v - Lap v).
 * With k_G's field, d mu_G is KGFieldTermVariation's. */
typedef struct {
  EnergyModel *em;
  Vec          phi, psi;             /* the base point and its Psi_B */
  Vec          b1[3], b2[3], bm[3];  /* its derivatives, as EnergyEvaluate leaves them */
  Vec          dpsi, ddet, tmp;
} SecondVariation;

PetscErrorCode SecondVariationCreate(EnergyModel *em, SecondVariation *sv);
PetscErrorCode SecondVariationDestroy(SecondVariation *sv);
/* Overwrites em's derivatives. */
PetscErrorCode SecondVariationSetBase(SecondVariation *sv, Vec phi);
/* dmu = (d mu / d phi) v, dgA = (d (dA/dphi) / d phi) v (dgA may be NULL); overwrites em's
 * derivatives. */
PetscErrorCode SecondVariationApply(SecondVariation *sv, Vec v, Vec dmu, Vec dgA);

