/* The phase-field energy of the paper: bending E_B (with spontaneous curvature m), Gaussian E_G
 * (Psi_G = 2 g^T adj(H) g), area A and volume V, in units of 8 pi k and eps. */
#pragma once
#include "model/scene.h"
#include "base/grid.h"
#include "model/differences.h"
#include "model/walls.h"
#include "model/gauss_modulus.h"

/* c = k 3/(2 sqrt 2) eps in code units (k = 1/(8 pi)): the bending term's coefficient, the scale
 * of the biharmonic stiffness every step preconditions. */
#define MODEL_BENDING_C (3 / (2 * PETSC_SQRT2) / (8 * PETSC_PI))
/* E_G = k_G / k times this times the quadrature of Psi_G = 2 g^T adj(H) g, in units of 8 pi k */
#define MODEL_GAUSS_C (35 / (16 * PETSC_SQRT2) / (8 * PETSC_PI))
/* and E_G's first variation: mu_G = -k_G / k times this times det H (src/README.md, "The model and its discretization") */
#define MODEL_GAUSS_MU_C (105 / (2 * PETSC_SQRT2) / (8 * PETSC_PI))

/* W''(phi) = 3 phi^2 - 1 + 2 sqrt 2 m phi: the bulk potential's curvature in Psi_B's derivative
 * and in the linearized step's operator. */
static inline PetscReal ModelWpp(PetscReal phi, PetscReal m)
{
  return 3 * phi * phi - 1 + 2 * PETSC_SQRT2 * m * phi;
}

typedef struct {
  PetscReal EB, EG, E, A, V, v;
  PetscReal EW, Acontact; /* the walls' energy (in E) and the area in their adhesive band */
  PetscReal EGunit; /* E_G with k_G / k = 1: the topology diagnostic, evaluated even when k_G = 0 */
  PetscReal X[3];   /* the inside's first moments int x_d (1 + phi)/2 (whole vesicle): the centroid is X / V */
} Energies;

/* The derivatives of phi the model needs, kept so later stages (residuals) can reuse them. */
typedef struct {
  Grid      *grid;
  Diff      *diff;
  PetscReal  kG, m, symfactor;
  Quadrature quadrature;
  PetscReal *wr;      /* quadrature weights along direction 0 (r in axisymmetric runs) */
  WallField  walls;   /* walls.h = NULL: no walls */
  KGField    kf;      /* kf.k = NULL: k_G / k is the constant kG */
  Vec        d1[3], d2[3], mixed[3]; /* phi_d; phi_dd; phi_01, phi_02, phi_12 */
} EnergyModel;

PetscErrorCode EnergyModelCreate(Grid *g, Diff *D, const Scene *s, EnergyModel *em);
PetscErrorCode EnergyModelDestroy(EnergyModel *em);
PetscErrorCode EnergyEvaluate(EnergyModel *em, Vec phi, Energies *e);
/* The Gaussian energy per unit volume with k_G / k = 1, in 8 pi k / eps^3: E_G = k_G times the
 * model's quadrature of dens (times the symmetry factor). Leaves the derivatives of phi in the
 * model (d1: grad phi), for callers that read the field's geometry next. */
PetscErrorCode EnergyGaussianDensity(EnergyModel *em, Vec phi, Vec dens);
/* The derivatives of a mirror-even field u into em's d1, d2 and mixed, as EnergyEvaluate leaves
 * those of phi (the second variation differentiates its direction with them). */
PetscErrorCode EnergyDerivatives(EnergyModel *em, Vec u);
/* A, V and the first moments X[3] (X may be NULL) alone (first derivatives only), for the
 * constraint projection. */
PetscErrorCode EnergyAreaVolume(EnergyModel *em, Vec phi, PetscReal *A, PetscReal *V, PetscReal X[3]);
/* Reduced volume v = 6 sqrt(pi) V / A^(3/2). */
PetscReal ReducedVolume(PetscReal A, PetscReal V);
