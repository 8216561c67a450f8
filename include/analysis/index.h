/* The index of a stationary state: the number of negative eigenvalues of the constrained Hessian,
 * from its few lowest eigenpairs by SLEPc. 0 at a minimum, 1 at a transition state, whose
 * unstable mode and eigenvalue are what a transition-state rate needs. */
#pragma once
#include "step/step.h"

/* the most eigenpairs -index asks for: a block method's cost grows with the square of the block */
#define INDEX_MAX_PAIRS 32
/* eigenpairs computed beyond the K asked for (analysis/index.c, CreateSolver) */
#define INDEX_MARGIN 5

/* An eigenvalue counts as negative below -INDEX_TOL times INDEX_SCALE (README, Newton: "The
 * index"): the bulk's stiffness 4c sets the scale of the operator's low end, and the tolerance
 * sits well above the eigenvalue a zero mode (a translation) shows at a state relaxed to -rtol. */
#define INDEX_TOL   1e-6
#define INDEX_SCALE (4 * MODEL_BENDING_C)

/* -index K: the K lowest eigenpairs (0: none). Bad K is a user-input error naming the key;
 * ncells and nc (the constraints on) bound it by the dimension of the tangent space. */
PetscErrorCode IndexOptionsFromOptions(MPI_Comm comm, PetscInt64 ncells, PetscInt nc, PetscInt *k);

typedef struct {
  PetscInt  k, nconv;                  /* asked for, converged */
  PetscInt  margin;                    /* computed beyond k (INDEX_MARGIN for HessianIndex) */
  PetscInt  index;                     /* converged eigenvalues below -INDEX_TOL INDEX_SCALE */
  PetscBool lower_bound;               /* every converged one was: the index may be larger */
  PetscInt  all;                       /* pairs converged, the margin's included */
  PetscBool complete;                  /* all K + margin converged; else the solver stopped at its
                                          cap and a slow pair (a zero mode) may be missing */
  PetscReal lambda[INDEX_MAX_PAIRS];   /* L2 eigenvalues, ascending */
  PetscReal rayleigh[INDEX_MAX_PAIRS]; /* <v, H v> / <v, v> of each mode, recomputed */
  PetscReal residual[INDEX_MAX_PAIRS]; /* ||H v - lambda v|| / ||v|| in the quadrature norm */
  PetscReal imag;                      /* the largest imaginary part (S is symmetric only to
                                          truncation error: 0 where the pairs are real) */
  PetscReal gamma, dp;                 /* the least-squares multipliers at the state */
  PetscInt  its, applies;              /* the eigensolver's iterations and operator products */
  double    wall;                      /* seconds */
  char      method[32];
  Vec      *modes;                     /* nconv fields, unit in the quadrature norm */
} IndexResult;

/* The lowest k eigenpairs (fewer, res->nconv, and res->complete false, when the solver stops at
 * its iteration cap) of the constrained Hessian at the image's field: H v = d mu v + gamma
 * d(dA/dphi) v on the tangent space of the constraints on (v orthogonal to dA/dphi and dV/dphi in
 * ModelInner), with the least-squares multipliers of StepConstrainedGradient. Uses the context's
 * scratch and model; the image is not changed. */
PetscErrorCode HessianIndex(StepContext *ctx, Image *im, PetscInt k, IndexResult *res);
/* How HessianIndexSolve runs the eigensolver: a start vector (a field, NULL: none; a saddle
 * search's last unstable mode), the pairs computed beyond k, the tolerance and iteration cap, and
 * an options prefix for its -PREFIX_eps_ and -PREFIX_st_ keys (NULL: none). HessianIndex is
 * {NULL, INDEX_MARGIN, 1e-8, 2000, NULL, PETSC_FALSE}; relative: the tolerance is on the residual
 * over |lambda| (SLEPc's EPS_CONV_REL), not on the residual itself. */
typedef struct {
  Vec         start;
  PetscInt    margin;
  PetscReal   tol;
  PetscInt    max_it;
  const char *prefix;
  PetscBool   relative;
} IndexSolveOptions;
PetscErrorCode HessianIndexSolve(StepContext *ctx, Image *im, PetscInt k, const IndexSolveOptions *o, IndexResult *res);
/* <v, H v> / <v, v> of v's part in the constraints' tangent space (H as HessianIndex's) */
PetscErrorCode HessianRayleigh(StepContext *ctx, Image *im, Vec v, PetscReal *rho);
/* The lowest mode near tau, by the single-vector LOBPCG (the Rayleigh quotient minimized over
 * x, the preconditioned residual and the last step) in the scaled unknown, from tau, for at most
 * max_it steps or until the residual is below max(rtol |lambda|, atol); tau becomes it (a field,
 * unit in the quadrature norm, in the constraints' tangent space). The preconditioner is the
 * Helmholtz pair, or with factored the factored c K^2 (newton_factored.h), which sees the shape
 * modes: it resolves a large saddle's unstable mode among them, where the pair does not, but it
 * also jumps between near-lowest modes away from a saddle, where the pair's slow refresh tracks
 * one. Every step's estimate is usable, unlike an eigensolver's unconverged pairs. One product
 * and one preconditioner solve per step. */
typedef struct {
  PetscReal lambda, residual; /* the Rayleigh quotient and ||S x - lambda x|| of the result */
  PetscInt  its, applies;
  double    wall;
} HessianModeResult;
PetscErrorCode HessianModeLOBPCG(StepContext *ctx, Image *im, Vec tau, PetscBool factored, PetscInt max_it, PetscReal rtol, PetscReal atol, HessianModeResult *res);
PetscErrorCode IndexResultDestroy(IndexResult *res);
