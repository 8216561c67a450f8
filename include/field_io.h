/* Fields in HDF5: phi with the grid it lives on as attributes, so -init can refuse a file
 * written on another grid. Files are written to a temporary name and renamed. */
#pragma once
#include "scene.h"
#include "grid.h"

PetscErrorCode FieldWrite(const Scene *s, Grid *g, Vec phi, const char *path);
/* Check, before any grid is built, that path holds a field written by vesicle on the scene's
 * geometry and grid; anything else is a one-line user-input error naming key. */
PetscErrorCode FieldCheck(MPI_Comm comm, const Scene *s, const char *key, const char *path);
/* Load phi from a file FieldCheck accepted. */
PetscErrorCode FieldRead(Grid *g, const char *path, Vec phi);
