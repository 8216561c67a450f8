/* The implicit part of a step: (I - s Lap_2) u = f with the second-order 5/7-point Laplacian
 * (r-z: finite-volume, r-weighted, so the matrix is symmetric) and mirror walls, solved by hypre
 * structured multigrid on the DMDA's boxes, or directly by cosine transforms on one rank
 * (helmholtz_fft.h). Set up once per run; every solve reuses it. */
#pragma once
#include "base/grid.h"
#include "solve/helmholtz_fft.h"
#include <HYPRE_struct_ls.h>

/* PCG with a PFMG, SMG or Jacobi preconditioner, or the FFT direct solve (one rank) */
typedef enum { SOLVER_PFMG, SOLVER_SMG, SOLVER_JACOBI, SOLVER_FFT } HelmholtzSolver;
extern const char *const HelmholtzSolverNames[];
/* -solver's choices: auto (the direct solve on one rank, PFMG on more), then the solvers in order */
extern const char *const HelmholtzSolverChoices[];

typedef struct {
  Grid               *grid;
  PetscReal           s;
  HelmholtzSolver     type;
  PetscReal           tol;
  PetscInt            maxit;
  HYPRE_StructGrid    hgrid;
  HYPRE_StructStencil stencil;
  HYPRE_StructMatrix  A;
  HYPRE_StructVector  b, x;
  HYPRE_StructSolver  pcg, pre;
  HYPRE_Int           lo[3], hi[3];
  PetscReal          *rowscale; /* r_i in r-z (the symmetrising weight), 1 in 3D */
  double             *buf;
  HelmholtzFFT       *fft; /* SOLVER_FFT only; A stays assembled for HelmholtzApply */
} Helmholtz;

/* PCG preconditioned by one V-cycle of PFMG or SMG (or Jacobi), to relative tolerance tol; or,
 * with SOLVER_FFT, the direct solve (tol and maxit unused), a user-input error on more than one
 * rank. */
PetscErrorCode HelmholtzCreate(Grid *g, PetscReal s, HelmholtzSolver type, PetscReal tol, PetscInt maxit, Helmholtz *H);
PetscErrorCode HelmholtzDestroy(Helmholtz *H);
/* Re-assemble the matrix as r_i (c_i - s Lap_2), c a cell-varying coefficient, and set its cycle
 * up again (PFMG, SMG or Jacobi, not the transform). HelmholtzApply and Laplacian then see it. */
PetscErrorCode HelmholtzSetDiagonal(Helmholtz *H, Vec c);
/* y = (I - s Lap_2) x (the assembled operator, for matrix-free products with Lap_2). */
PetscErrorCode HelmholtzApply(Helmholtz *H, Vec x, Vec y);
/* y = Lap_2 x = (x - (I - s Lap_2) x) / s, from the assembled operator (x and y distinct). */
PetscErrorCode HelmholtzLaplacian(Helmholtz *H, Vec x, Vec y);
/* u = (I - s Lap_2)^{-1} f (f and u may be the same vector); *its = PCG iterations, or 1 for
 * the direct solve (one exact application, so mg_its in a run's log counts its solves). */
PetscErrorCode HelmholtzSolve(Helmholtz *H, Vec f, Vec u, PetscInt *its);
/* u ~ (I - s Lap_2)^{-1} f by one cycle of the PCG's preconditioner (PFMG, SMG or Jacobi): a
 * fixed symmetric linear map, the preconditioner of an outer CG; the direct solve with SOLVER_FFT. */
PetscErrorCode HelmholtzPrecondition(Helmholtz *H, Vec f, Vec u);
/* u = P^{-1} f, P = (I - s Lap_2)^2: the stabilized step's operator, two solves (f and u may be
 * the same vector); *its sums both solves' counts. */
PetscErrorCode HelmholtzSolveP(Helmholtz *H, Vec f, Vec u, PetscInt *its);
