/* What the fission branch of a path says about the proteins that could drive it (paper,
 * Discussion): the energy still needed to reach the saddle against the neck radius, its slope (the
 * constriction force) and the mean force f_p = Delta E / (r_n - r_0), in k_BT, nm and pN. */
#pragma once
#include "base/petsc_compat.h"

/* k_B T in pN nm at 298.15 K: the paper's f_p = 0.91 k pN / k_BT = 0.33 (8 pi k) / 37.4 nm */
#define PROTEIN_KT_PN_NM 4.1164

typedef struct {
  PetscReal eps_nm;   /* eps in nm (the paper: 6 eps = 5 nm, the bilayer's thickness) */
  PetscReal kappa_kT; /* k in k_BT; energies are in 8 pi k */
} ProteinUnits;

typedef struct {
  PetscInt   n;        /* images on the fission branch, from the saddle to the fused end */
  PetscInt  *image;
  PetscReal *r_nm;     /* neck radius r_n */
  PetscReal *dE_kT;    /* Delta E(r_n) = E_saddle - E(r_n) >= 0: what the fission still needs */
  PetscReal *slope_pN; /* d Delta E / d r_n, central differences along the path (positive: constrictive) */
  PetscReal *fp_pN;    /* Delta E / (r_n - r_0); NAN at the saddle */
  PetscReal  r0_nm, rmax_nm, delta_r_nm; /* the saddle's and the fused end's neck, and their difference */
  PetscReal  fp_mean_pN;                 /* barrier_backward / delta_r */
} ProteinCurve;

/* -eps_nm and -kappa_kT; a bad value is a one-line user-input error. */
PetscErrorCode ProteinUnitsFromOptions(MPI_Comm comm, ProteinUnits *u);
/* The curve of the path's n images with energies E (8 pi k) and neck radii rn (eps, NAN where
 * there is no neck), saddle the saddle's image. The fused end is the end with a neck; with none,
 * or no neck at the saddle, the curve is empty (n = 0) and its figures NAN. */
PetscErrorCode ProteinForceCurve(PetscInt n, const PetscReal E[], const PetscReal rn[], PetscInt saddle, ProteinUnits u, ProteinCurve *pc);
PetscErrorCode ProteinCurveDestroy(ProteinCurve *pc);
