/* Area and volume constraints by the augmented Lagrangian of the paper: E_aug = E + gamma (A - A0)
 * + M1/2 (A - A0)^2 + dp (V - V0) + M2/2 (V - V0)^2, the multipliers updated every step; or by
 * projection, the exact multipliers that put A and V on target after each step. */
#pragma once
#include "model/functional_derivative.h"

typedef enum { CONSTRAINT_AUGMENTED, CONSTRAINT_PROJECTION } ConstraintMethod;
extern const char *const ConstraintMethodNames[];

/* What the options ask for; targets and penalties not given come from the initial field. */
typedef struct {
  ConstraintMethod method;
  PetscBool        area, volume;
  PetscBool        setA0, setV0, setM1, setM2;
  PetscReal        A0, V0, M1, M2;
} ConstraintOptions;

/* One image's constraint state: what a checkpoint restores. */
typedef struct {
  ConstraintMethod method;
  PetscBool area, volume;   /* which constraints are on */
  PetscReal A0, V0;         /* whole-vesicle targets */
  PetscReal M1, M2;         /* penalties (code units: 8 pi k per eps^4 and per eps^6) */
  PetscReal gamma, dp;      /* multiplier estimates */
  PetscBool started;        /* the multipliers are updated from the second step on */
} Constraints;

/* -constrain, -constraint_method, -A0, -V0, -M1, -M2; a bad value is a one-line user-input error. */
PetscErrorCode ConstraintOptionsFromOptions(MPI_Comm comm, ConstraintOptions *o);
/* E_aug of the energies e. */
PetscReal ConstraintsAugmentedEnergy(const Constraints *c, const Energies *e);
/* Update the multipliers with the constraint errors of the current field (the paper's
 * gamma^{n+1} = gamma^n + M1 (A[phi^{n+1}] - A0)), except before the first step. */
void ConstraintsUpdate(Constraints *c, const Energies *e);
/* |A/A0 - 1| and |V/V0 - 1| of the constraints that are on are both within ctol. */
PetscBool ConstraintsMet(const Constraints *c, const Energies *e, PetscReal ctol);
/* Projection: phi + delta0 + dgamma deltaA + ddp deltaV meets A0 and V0 exactly, where delta0 is
 * the step's solve applied to -dt M times the residual with the current multipliers, and deltaA,
 * deltaV to -dt M times dA/dphi, dV/dphi: a 2 x 2 Newton iteration on the multipliers' increments
 * (V is linear, A nearly so), which are added to gamma and dp. Solving for the increments keeps an
 * inexact solve (FGMRES, PCG) from biasing the fixed point: delta0 = 0 only where R = 0. It stops
 * at the summation round-off of A and V on this grid (ConstraintsProjectTolerance, or a few
 * times it once Newton stalls at the evaluation noise). A target out of one step's reach (a
 * noisy start, far from A0) is not an error: the best of 30 iterates is taken and *miss is its
 * larger relative constraint error (0 when the projection converged), for the caller to report;
 * later steps get there. phi is updated in place; work is a scratch vector. */
PetscErrorCode ConstraintsProject(Constraints *c, EnergyModel *em, const Derivatives *dv, Vec phi, Vec delta0, Vec deltaA, Vec deltaV, Vec work, PetscReal *miss);
/* The relative tolerance of the projection on a grid of n cells: a sum of n positive terms
 * carries a rounding error of about sqrt(n) machine epsilons (a random walk), so a fixed 1e-14
 * is below round-off on large grids; 8 sqrt(n) eps is 1.3e-13 at 5280 cells, 7.3e-12 at 256^3. */
PetscReal ConstraintsProjectTolerance(PetscInt64 n);
/* R = dE/dphi + (gamma + M1 (A - A0)) dA/dphi + (dp + M2 (V - V0)) / 2. */
PetscErrorCode ConstraintsResidual(const Constraints *c, const Energies *e, const Derivatives *dv, Vec R);
