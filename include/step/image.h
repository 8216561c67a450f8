/* One state a step moves: its field, its constraint state, its Anderson history, its step
 * method's own state of it, and what its last step measured. A step takes a shared context
 * (step/step.h) and one image; relax holds one image, a path many. */
#pragma once
#include "model/constraints.h"
#include "solve/anderson.h"

typedef struct {
  Vec         phi;
  Constraints con;
  Anderson    acc;
  /* the step method's state of this image (Newton's pseudo-time step and its history), made by
   * the method on the image's first step or checkpoint, freed with the image */
  void *state;
  PetscErrorCode (*state_free)(void **state);
  /* the last step's figures, for the log and the stop tests */
  Energies  e;       /* energies of the field the step started from */
  PetscReal Eaug;    /* its augmented energy */
  PetscReal resnorm; /* volume-weighted L2 norm of its constrained residual */
  PetscInt  solves;  /* linear-solver work of the step: PCG iterations, or direct solves */
  PetscReal miss;    /* the projection's constraint error when it could not converge, else 0 */
  PetscReal mu;      /* the multiplier of the role's own constraint (NORMAL, SPHERE), else 0 */
} Image;

/* phi is a new vector laid out like tmpl; anderson is the mixing depth (0: none). */
PetscErrorCode ImageCreate(Vec tmpl, PetscInt anderson, Image *im);
PetscErrorCode ImageDestroy(Image *im);
/* Drop the method's state: the image's next step starts its method afresh. */
PetscErrorCode ImageResetState(Image *im);
