/* Small dense linear systems (the multipliers' blocks: at most a handful of unknowns), by Gaussian
 * elimination with partial pivoting: too small for LAPACK's call to pay. */
#pragma once
#include <petscsys.h>

/* The largest system DenseSolve takes. */
#define DENSE_MAX 8

/* Solves a x = b for the n x n row-major a (overwritten); b becomes x. Returns PETSC_FALSE, b
 * untouched past the elimination, when a pivot is exactly 0. */
PetscBool DenseSolve(PetscInt n, PetscReal a[], PetscReal b[]);
