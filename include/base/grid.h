/* Cell-centred grids with mirror walls, distributed over MPI ranks with a PETSc DMDA.
 * Axisymmetric grids are (r, z) with the axis on the face r = 0; Cartesian grids are (x, y, z).
 * Wall ghost cells are filled by the parity rule: ghost f_{-1-k} = p f_k, p = +-1 per direction. */
#pragma once
#include <petscdmda.h>
#include "base/petsc_compat.h"

typedef struct {
  MPI_Comm    comm;
  PetscInt    dim;         /* 2 or 3 */
  PetscBool   axisymmetric;
  PetscInt    N[3];        /* global cells; N[2] = 1 when dim = 2 */
  PetscReal   L[3], h[3];
  DM          da;
  PetscInt    xs[3], xm[3];   /* owned start and size per direction */
  PetscInt    gxs[3], gxm[3]; /* same with ghosts */
  PetscMPIInt P[3], coord[3]; /* ranks per direction, and this rank's place */
  MPI_Comm    line[3];        /* the ranks sharing this rank's grid lines along each direction */
  PetscInt   *start[3];       /* start index of every rank along each direction (P[d] + 1 entries) */
  PetscReal  *x[3];           /* owned cell-centre coordinates per direction */
  PetscInt    nlocal;         /* owned cells */
} Grid;

/* Every rank must own at least this many cells per direction (the exact tridiagonal solve needs
 * a first and a last cell that differ). */
#define GRID_MIN_CELLS_PER_RANK 2

/* Ranks per direction asked for by -da_processors_x, _y, _z (0: free), for the caller to pass
 * to GridCreate: the grid itself reads no option, so it can live on any communicator. */
PetscErrorCode GridLayoutFromOptions(PetscInt layout[3]);
/* A user-input error when the grid cannot give every rank GRID_MIN_CELLS_PER_RANK cells (or
 * cannot follow layout on more than one rank). */
PetscErrorCode GridCheckLayout(MPI_Comm comm, PetscInt dim, const PetscInt N[3], const PetscInt layout[3]);
/* layout: ranks per direction (0 or NULL: free), honoured only on more than one rank. */
PetscErrorCode GridCreate(MPI_Comm comm, PetscInt dim, PetscBool axisymmetric, const PetscInt N[3], const PetscReal L[3], const PetscInt layout[3], Grid *g);
PetscErrorCode GridDestroy(Grid *g);
/* Scatter a global vector into a ghosted local one and fill the wall ghosts with parity par[d]. */
PetscErrorCode GridGlobalToLocal(Grid *g, Vec global, const PetscInt par[3], Vec local);
