/* The force field of a state (paper, Methods "Force fields computation"): f = -(dEbar/dphi) grad
 * phi, the external force per unit volume that holds the state in equilibrium against its elastic
 * reaction, with Ebar the constrained energy, and its component normal to the phi isolines. */
#pragma once
#include "step/step.h"

typedef struct {
  DM        da3;   /* the grid's layout with 3 components per cell */
  Vec       f;     /* f on da3: (f_r, f_z, 0) in r-z, (f_x, f_y, f_z) in 3D, 8 pi k / eps^4 */
  Vec       fn;    /* f . grad phi / |grad phi| = -(dEbar/dphi) |grad phi| */
  Vec       R;     /* dEbar/dphi, 8 pi k / eps^3 */
  Vec       dens;  /* the Gaussian energy density with k_G / k = 1 (energy.h), for the neck */
  PetscReal gamma, dp;   /* the multipliers of Ebar: the least-squares ones (StepConstrainedGradient) */
  PetscReal hold[3];     /* a held centroid's multipliers f_d (0 where not held) */
  PetscReal resnorm;     /* ||dEbar/dphi||, volume-weighted L2 */
  PetscReal fmax, fnorm; /* max |f| and its volume-weighted L2 norm */
  Vec       fw;          /* with walls: the force the walls exert, (dE_W/dphi) grad phi, on da3 */
  PetscReal Fw[3];       /* its integral over the whole vesicle (0 across a symmetry plane) */
  PetscBool symmetry[3]; /* the scene's symmetry planes */
} ForceField;

/* With the scene's walls, also the walls' force. */
PetscErrorCode ForceFieldCreate(Grid *g, const Scene *s, ForceField *ff);
PetscErrorCode ForceFieldDestroy(ForceField *ff);
/* The force field of the image's field. The multipliers are those that make dEbar/dphi smallest,
 * so a steady state has f = 0 to its residual and any state's f is what the constraints cannot
 * absorb; leaves the Gaussian density in ff->dens and the derivatives of phi in the model. */
PetscErrorCode ForceFieldCompute(StepContext *ctx, Image *im, ForceField *ff);
