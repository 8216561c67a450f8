/* The linearly implicit step: (I + beta dt M c L^2) delta = -dt M R_h(phi^n), L = Lap_2 - W''(phi^n),
 * W'' = 3 phi^2 - 1 + 2 sqrt 2 m phi, solved by FGMRES preconditioned with the stabilized step's
 * P^{-1} = (I - s Lap_2)^{-2}. The frozen bending Jacobian lets the slow modes (translation, neck
 * growth, shape) move at large dt; the correction form keeps the steady state R_h = 0 exact. */
#pragma once
#include "stepper.h"
#include <petscksp.h>

typedef struct {
  Stepper  *st;
  Mat       A;
  KSP       ksp;
  Vec       w, t1, t2;
  PetscReal a;     /* beta dt M c */
  PetscInt  its;   /* Krylov iterations of the last step */
} Linearized;

PetscErrorCode LinearizedCreate(Stepper *st, PetscReal rtol, Linearized *ls);
PetscErrorCode LinearizedDestroy(Linearized *ls);
/* Installs the linearized operator as the Stepper's K; StepperStep then takes linearized steps. */
