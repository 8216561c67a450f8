/* Initial fields from shapes: exact signed distances (positive inside), combined as a union
 * (the largest distance), and phi = tanh(d / sqrt 2) with lengths in units of eps. */
#pragma once
#include "model/scene.h"
#include "base/grid.h"

PetscReal ShapeDistance(const Shape *s, PetscBool axisymmetric, const PetscReal x[3]);
/* A shape with no cell centre inside the domain, or one whose inside reaches into a solid wall's
 * gap, is a user-input error (checked before any grid); one near a mirror wall (not reaching it)
 * is warned: the wall mirrors it. */
PetscErrorCode ShapesCheckInside(MPI_Comm comm, const Scene *sc);
/* Fill phi from the scene's shapes, plus the scene's -noise perturbation if any. */
PetscErrorCode ShapesFillField(const Scene *sc, Grid *g, Vec phi);
