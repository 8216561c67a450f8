/* Fields in HDF5: phi with the grid it lives on as attributes, so -init can refuse a file
 * written on another grid. Files are written to a temporary name and renamed. */
#pragma once
#include "scene.h"
#include "grid.h"

typedef struct {
  const char *name;
  PetscReal   value;
} FieldAttr;

PetscErrorCode FieldWrite(const Scene *s, Grid *g, Vec phi, const char *path);
/* The same with extra scalar attributes on /phi (a checkpoint's run state). */
PetscErrorCode FieldWriteWithState(const Scene *s, Grid *g, Vec phi, const char *path, PetscInt nattr, const FieldAttr *attr);
/* Read the named scalar attributes of /phi written by FieldWriteWithState. */
PetscErrorCode FieldReadState(Grid *g, const char *path, PetscInt nattr, FieldAttr *attr);
/* An XDMF side file so ParaView opens h5name (relative to the .xmf) as a mesh at time t. */
PetscErrorCode XdmfWrite(Grid *g, const char *xmf, const char *h5name, PetscReal t);
/* Check, before any grid is built, that path holds a field written by vesicle on the scene's
 * geometry and grid; anything else is a one-line user-input error naming key. */
PetscErrorCode FieldCheck(MPI_Comm comm, const Scene *s, const char *key, const char *path);
/* Load phi from a file FieldCheck accepted. */
PetscErrorCode FieldRead(Grid *g, const char *path, Vec phi);
