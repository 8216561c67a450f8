/* Gaussian elimination with partial pivoting for the multipliers' small systems. */
#include "base/dense.h"

PetscBool DenseSolve(PetscInt n, PetscReal a[], PetscReal b[])
{
  for (PetscInt c = 0; c < n; c++) {
    PetscInt piv = c;
    for (PetscInt p = c + 1; p < n; p++)
      if (PetscAbsReal(a[p * n + c]) > PetscAbsReal(a[piv * n + c])) piv = p;
    if (a[piv * n + c] == 0) return PETSC_FALSE;
    for (PetscInt q = 0; q < n; q++) {
      PetscReal t = a[c * n + q];
      a[c * n + q] = a[piv * n + q], a[piv * n + q] = t;
    }
    PetscReal t = b[c];
    b[c] = b[piv], b[piv] = t;
    for (PetscInt p = c + 1; p < n; p++) {
      PetscReal m = a[p * n + c] / a[c * n + c];
      for (PetscInt q = c; q < n; q++) a[p * n + q] -= m * a[c * n + q];
      b[p] -= m * b[c];
    }
  }
  for (PetscInt p = n - 1; p >= 0; p--) {
    PetscReal t = b[p];
    for (PetscInt q = p + 1; q < n; q++) t -= a[p * n + q] * b[q];
    b[p] = t / a[p * n + p];
  }
  return PETSC_TRUE;
}
