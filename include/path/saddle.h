/* A saddle found from a nearby state by minimum-mode following: Newton in the CLIMB role along
 * tau, the lowest mode of the constrained Hessian, refreshed before every iteration by a few
 * single-vector LOBPCG steps from the last one (analysis/index.h). The climb's reflection along
 * tau rises to the index-1 saddle while the pseudo-time step is small; once it is large the
 * iteration is Newton's on the saddle. What the Newton context needs for it (two-way pseudo-time
 * steps, the curvature along tau) is set by SaddleContextOptions and the step's ask. */
#pragma once
#include "step/step.h"

typedef struct {
  Vec       tau;       /* the unstable-mode estimate, unit in ModelInner */
  Vec       old;       /* its last value (the refresh's sign) */
  PetscReal rho;       /* its Rayleigh quotient at the last refresh */
  PetscReal residual;  /* the refresh's eigen-residual */
  PetscInt  eig_its;   /* LOBPCG steps over every refresh */
  double    eig_s;     /* and their seconds */
} SaddleSearch;

/* The step options of a saddle search's context from the command's: Newton, its first
 * pseudo-time step dt, the step following the control norm both ways. */
PetscErrorCode SaddleContextOptions(const StepOptions *so, PetscReal dt, StepOptions *o);
/* tau and old laid out like like; the caller fills tau with the first estimate. */
PetscErrorCode SaddleSearchCreate(Vec like, SaddleSearch *ss);
PetscErrorCode SaddleSearchDestroy(SaddleSearch *ss);
/* One iteration of the image: tau refreshed from its last value, then one Newton CLIMB along it
 * (im->e, resnorm: the state the iteration started from). */
PetscErrorCode SaddleSearchStep(StepContext *ctx, Image *im, SaddleSearch *ss);
/* At the converged saddle: tau refined by LOBPCG under the factored preconditioner, which
 * resolves the unstable mode among a large vesicle's soft shape modes (the refresh's Helmholtz
 * pair, which the climb needs, does not), until rho settles; ss's rho and residual are its. */
PetscErrorCode SaddleModeRefine(StepContext *ctx, Image *im, SaddleSearch *ss);
