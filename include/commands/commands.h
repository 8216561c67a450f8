/* The commands of the program; each reads its keys from the options database. */
#pragma once
#include "base/petsc_compat.h"

PetscErrorCode DriverEnergy(MPI_Comm comm);
PetscErrorCode DriverRelax(MPI_Comm comm);
PetscErrorCode DriverString(MPI_Comm comm);
PetscErrorCode DriverForces(MPI_Comm comm);
