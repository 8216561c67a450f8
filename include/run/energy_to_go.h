/* How far a relaxation still has to fall: a steady-state test on the energy change per step and
 * the residual is local, and a slow shape mode (a torus' cross-section) passes it long before the
 * end. Two estimates of what is still to come: Aitken's extrapolation of the energy history (an
 * informed guess for the user, E_to_go), and one from the residual's rate of decay, which binds
 * the steady state: the energy often approaches its end from below (the R_h / grad E_h gap), which
 * fools any extrapolation of E alone, while the residual falls geometrically to the end. */
#pragma once
#include "base/petsc_compat.h"

#define ENERGY_HISTORY 1024

/* E at every stride-th step since the run (or restart) began; the stride doubles when full. */
typedef struct {
  PetscReal E[ENERGY_HISTORY];
  PetscInt  n, stride, seen;
} EnergyHistory;

void EnergyHistoryInit(EnergyHistory *h);
void EnergyHistoryAdd(EnergyHistory *h, PetscReal E);
/* The decrease still to come relative to |E| and its time scale (dt: time per step). Returns
 * PETSC_FALSE when the history does not decay geometrically (rising, oscillating, too short). */
PetscBool EnergyToGo(const EnergyHistory *h, PetscReal dt, PetscReal *rel, PetscReal *tau);

#define RESIDUAL_HISTORY 1024

/* The residual at every stride-th step and the largest |E(n) - E(n-1)| of the steps since the
 * sample before; the stride doubles when full (pairs merge, keeping the later residual). */
typedef struct {
  PetscReal res[RESIDUAL_HISTORY], dEmax[RESIDUAL_HISTORY];
  PetscInt  n, stride, seen;
  PetscReal pending; /* the largest |dE| of the steps not yet sampled */
} ResidualHistory;

void ResidualHistoryInit(ResidualHistory *h);
void ResidualHistoryAdd(ResidualHistory *h, PetscReal residual, PetscReal dE);
/* The energy still to come relative to |E|, from the residual's rate over the last tenth of the
 * history (at least 20 steps): q = (r_n / r_(n-W))^(1/W) per step and est = max |dE| over the
 * window times q / (1 - q). PETSC_FALSE (no estimate: not steady) while the residual does not
 * fall (q >= 1) or the history is shorter than 21 steps. Measured on the validation scenes
 * (linearized, stabilized and Anderson steps): the energy error is linear in the residual, and
 * est < 1e-8 never stopped a run more than 8.6e-8 from its end, where the local test alone
 * stopped 1.8e-4 short on a merging dumbbell and 5.6e-2 short on a pair that Anderson mixing
 * drove towards a saddle. */
PetscBool ResidualToGo(const ResidualHistory *h, PetscReal E, PetscReal *est);
