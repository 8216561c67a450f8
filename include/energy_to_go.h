/* How far a relaxation still has to fall: a steady-state test on the energy change per step and
 * the residual is local, and a slow shape mode (a torus' cross-section) passes it long before the
 * end. Aitken's extrapolation of the energy history estimates the decrease still to come. */
#pragma once
#include "petsc_compat.h"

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
