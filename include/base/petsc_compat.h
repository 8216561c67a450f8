/* Keeps the sources on the PETSc 3.19+ spelling while building against Debian 12's PETSc 3.18. */
#pragma once
#include <petscsys.h>
#if PETSC_VERSION_LT(3, 19, 0)
  #define PETSC_SUCCESS 0
#endif
