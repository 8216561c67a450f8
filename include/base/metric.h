/* An inner product on distributed vectors, and the local length every vector it measures must
 * have: what the path geometry measures lengths in, without knowing what the vectors hold (the
 * model's volume-weighted L2 for phase fields, the Euclidean one of a test's 2D potential). */
#pragma once
#include "base/petsc_compat.h"
#include <petscvec.h>

typedef struct {
  PetscErrorCode (*inner)(void *ctx, Vec a, Vec b, PetscReal *ab);
  void    *ctx;
  MPI_Comm comm;
  PetscInt nlocal;
} Metric;
