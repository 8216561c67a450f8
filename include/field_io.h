/* Fields in HDF5: phi with the grid it lives on as attributes, so -init can refuse a file
 * written on another grid. Files are written to a temporary name and renamed. */
#pragma once
#include "scene.h"
#include "grid.h"

PetscErrorCode FieldWrite(const Scene *s, Grid *g, Vec phi, const char *path);
/* Read phi from path; a missing, unreadable or mismatched file is a one-line user-input error
 * naming key. */
PetscErrorCode FieldRead(const Scene *s, Grid *g, const char *key, const char *path, Vec phi);
