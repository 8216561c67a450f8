/* The model on its grid in one call: the grid, the differences (with the scene's skip-bulk
 * threshold) and the energy model, set up and torn down in the one order every command, the first
 * path's merge and the tests use. */
#pragma once
#include "base/metric.h"
#include "model/functional_derivative.h"

typedef struct {
  Grid        g; /* unused by ModelCreateOnGrid: its grid is the caller's */
  Diff        D;
  EnergyModel em;
  PetscBool   own_grid;
} Model;

/* The scene's grid on comm (its -da_processors layout), differences and energy model. The model
 * points into itself: it must not be copied or moved. */
PetscErrorCode ModelCreate(MPI_Comm comm, const Scene *s, Model *m);
/* The same on an existing grid, which must outlive the model (a model of other parameters, such
 * as the first path's k_G = 0 merge, on a command's grid). */
PetscErrorCode ModelCreateOnGrid(Grid *g, const Scene *s, Model *m);
/* Frees what was made, also after an error part-way or on a model never created (zeroed). */
PetscErrorCode ModelDestroy(Model *m);
/* The model's volume-weighted L2 inner product (ModelInner) as a Metric. */
Metric ModelMetric(EnergyModel *em);
