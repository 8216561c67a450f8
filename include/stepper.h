/* The semi-implicit step in correction form: P delta = -dt M R_h(phi^n), phi^{n+1} = phi^n + delta,
 * P = (I - s Lap_2)^2, s = sqrt(beta dt M c), c = k 3/(2 sqrt 2) eps. delta = 0 exactly when
 * R_h = 0, so the steady state is the compact-FD one whatever dt, beta or the solver tolerance. */
#pragma once
#include "constraints.h"
#include "helmholtz.h"

typedef struct {
  PetscReal    dt, M, beta;
  EnergyModel *em;
  Derivatives  dv;
  Constraints *con;
  Helmholtz    H;
  Vec          R, delta, deltaA, deltaV, work;
  /* x = K^{-1} b for the step's operator K: P (the default) or a linearized operator, which
   * sets these two hooks; prepare is called with phi^n before the solves of a step */
  PetscErrorCode (*solve)(void *ctx, Vec b, Vec x, PetscInt *its);
  PetscErrorCode (*prepare)(void *ctx, Vec phi);
  void          *ctx;
  /* results of the last step, for the log */
  Energies     e;          /* energies of the field the step started from */
  PetscReal    Eaug;       /* its augmented energy */
  PetscReal    resnorm;    /* volume-weighted L2 norm of R */
  PetscInt     its;        /* PCG iterations summed over the step's solves */
  double       t_model, t_solve; /* wall seconds spent in the model (energies, R_h) and in K^{-1},
                                    summed over the run: the profile that says where a step goes */
} Stepper;

PetscErrorCode StepperCreate(EnergyModel *em, Constraints *con, PetscReal dt, PetscReal M, PetscReal beta, HelmholtzSolver solver, PetscReal tol, Stepper *st);
PetscErrorCode StepperDestroy(Stepper *st);
/* Energies (and derivatives) of phi without stepping. */
PetscErrorCode StepperEvaluate(Stepper *st, Vec phi);
/* One step of phi in place. */
PetscErrorCode StepperStep(Stepper *st, Vec phi);
/* dt M <g, P^{-1} g> for g = dA/dphi or dV/dphi of phi: the scale that sets default penalties. */
PetscErrorCode StepperConstraintScale(Stepper *st, Vec phi, PetscReal *sA, PetscReal *sV);
