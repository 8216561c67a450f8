/* A reproducible random perturbation of the initial field for stability tests: each cell's value
 * is a hash of (seed, global cell index), so it does not depend on the number of ranks or on the
 * order in which cells are visited. */
#pragma once
#include "model/scene.h"
#include "base/grid.h"

/* Uniform in [-1, 1), a pure function of its arguments. */
PetscReal NoiseUnit(PetscInt64 seed, PetscInt64 cell);
/* phi += a u(seed, cell) with the scene's amplitude a and seed; nothing when a = 0. */
PetscErrorCode NoiseAdd(const Scene *sc, Grid *g, Vec phi);
