/* Topology diagnostics of a field: connected components of phi > 0 and the Euler characteristic
 * read off the Gaussian integral, both for the whole vesicle with its mirror images. */
#pragma once
#include "model/scene.h"
#include "base/grid.h"

/* Components of phi > 0 (face neighbours); a component counts 2^(declared symmetry planes it
 * does not touch), since its mirror image across such a plane is a separate component. */
PetscErrorCode TopologyComponents(const Scene *s, Grid *g, Vec phi, PetscInt *ncomp);
/* chi = 4 E_G k / k_G, from E_G evaluated with k_G / k = 1. */
PetscReal TopologyEuler(PetscReal EG_unit);
