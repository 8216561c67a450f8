/* Area and volume constraints by the augmented Lagrangian of the paper: E_aug = E + gamma (A - A0)
 * + M1/2 (A - A0)^2 + dp (V - V0) + M2/2 (V - V0)^2, the multipliers updated every step; or by
 * projection, the exact multipliers that put A and V on target after each step. A held centroid
 * adds G_d = int (x_d - c_d)(1 + phi)/2 = 0 along each direction no symmetry fixes (projection). */
#pragma once
#include "model/functional_derivative.h"
#include "model/field_io.h"
#include "model/scene.h"

typedef enum { CONSTRAINT_AUGMENTED, CONSTRAINT_PROJECTION } ConstraintMethod;
/* The constrained functionals by slot: A, V and the centroid along grid directions 0, 1, 2. */
enum { CON_AREA, CON_VOLUME, CON_CENTROID, CON_SLOTS = CON_CENTROID + 3 };
extern const char *const ConstraintMethodNames[];

/* What the options ask for; targets and penalties not given come from the initial field. */
typedef struct {
  ConstraintMethod method;
  PetscBool        area, volume, centroid;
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
  PetscBool centroid[3];    /* the grid directions whose centroid is held */
  PetscReal c0[3];          /* the held centroid (eps) */
  PetscReal f[3];           /* its multipliers: minus the force that holds the vesicle there */
} Constraints;

/* -constrain, -constraint_method, -A0, -V0, -M1, -M2; a bad value is a one-line user-input error. */
PetscErrorCode ConstraintOptionsFromOptions(MPI_Comm comm, ConstraintOptions *o);
/* The centroid's directions and target for a new run: every grid direction of a scene whose lower
 * face is no symmetry plane (r-z: z), at the centroid X/V of the energies e (0 where V = 0: a
 * restart reads it). An error when every direction is held already. */
PetscErrorCode ConstraintsSetCentroid(MPI_Comm comm, Constraints *c, const ConstraintOptions *o, const Scene *s, const Energies *e);
/* The slots that are on, in order, into slot; returns their number. */
PetscInt ConstraintsOn(const Constraints *c, PetscInt slot[CON_SLOTS]);
/* A slot's error (A - A0, V - V0, G_d) and the scale that makes it relative (A0, V0, V0^(4/3)). */
PetscReal ConstraintsError(const Constraints *c, const Energies *e, PetscInt slot);
PetscReal ConstraintsScale(const Constraints *c, PetscInt slot);
/* The relative error itself: A/A0 - 1, V/V0 - 1, G_d / V0^(4/3) (the forms of the rows Newton
 * solves, kept bit for bit from before the slots). */
PetscReal ConstraintsRelative(const Constraints *c, const Energies *e, PetscInt slot);
/* A slot's multiplier (gamma, dp, f_d). */
PetscReal *ConstraintsMultiplier(Constraints *c, PetscInt slot);
/* Every slot's multiplier, kept to put back: a retried solve starts from the old point's. */
typedef struct {
  PetscReal m[CON_SLOTS];
} Multipliers;
void ConstraintsMultipliersGet(Constraints *c, Multipliers *m);
void ConstraintsMultipliersSet(Constraints *c, const Multipliers *m);
/* m as checkpoint attributes: gamma, dp, and f_d of each direction c holds (named as
 * ConstraintsCentroidAttrs names them). */
void ConstraintsMultipliersAttrs(const Constraints *c, PetscBool axisymmetric, Multipliers *m, StateAttrs *t);
/* A slot's derivative in phi (dA/dphi, 1/2, (x_d - c_d)/2) into out. */
PetscErrorCode ConstraintsGradient(const Constraints *c, EnergyModel *em, const Derivatives *dv, PetscInt slot, Vec out);
/* A held centroid's state as checkpoint attributes (c0_z, f_z per held direction, named by its
 * grid direction), after the flags are set: a restart reads what the run wrote. */
void ConstraintsCentroidAttrs(Constraints *c, PetscBool axisymmetric, StateAttrs *t);
/* E_aug of the energies e. */
PetscReal ConstraintsAugmentedEnergy(const Constraints *c, const Energies *e);
/* Update the multipliers with the constraint errors of the current field (the paper's
 * gamma^{n+1} = gamma^n + M1 (A[phi^{n+1}] - A0)), except before the first step. */
void ConstraintsUpdate(Constraints *c, const Energies *e);
/* The relative errors of the constraints that are on (|A/A0 - 1|, |V/V0 - 1|, |G_d|/V0^(4/3)) are
 * all within ctol. */
PetscBool ConstraintsMet(const Constraints *c, const Energies *e, PetscReal ctol);
/* Projection: phi + delta0 + sum_k dlambda_k corr[k] meets the targets exactly, where delta0 is
 * the step's solve applied to -dt M times the residual with the current multipliers, and corr[k]
 * (k a slot that is on) to -dt M times the slot's gradient: a Newton iteration on the multipliers'
 * increments (V and G are linear, A nearly so), which are added to the multipliers. Solving for the increments keeps an
 * inexact solve (FGMRES, PCG) from biasing the fixed point: delta0 = 0 only where R = 0. It stops
 * at the summation round-off of A and V on this grid (ConstraintsProjectTolerance, or a few
 * times it once Newton stalls at the evaluation noise). A target out of one step's reach (a
 * noisy start, far from A0) is not an error: the best of 30 iterates is taken and *miss is its
 * larger relative constraint error (0 when the projection converged), for the caller to report;
 * later steps get there. phi is updated in place; work is a scratch vector. */
PetscErrorCode ConstraintsProject(Constraints *c, EnergyModel *em, const Derivatives *dv, Vec phi, Vec delta0, Vec corr[CON_SLOTS], Vec work, PetscReal *miss);
/* The relative tolerance of the projection on a grid of n cells: a sum of n positive terms
 * carries a rounding error of about sqrt(n) machine epsilons (a random walk), so a fixed 1e-14
 * is below round-off on large grids; 8 sqrt(n) eps is 1.3e-13 at 5280 cells, 7.3e-12 at 256^3. */
PetscReal ConstraintsProjectTolerance(PetscInt64 n);
/* R = dE/dphi + (gamma + M1 (A - A0)) dA/dphi + (dp + M2 (V - V0)) / 2 + sum_d f_d (x_d - c_d)/2. */
PetscErrorCode ConstraintsResidual(const Constraints *c, EnergyModel *em, const Energies *e, const Derivatives *dv, Vec R);
