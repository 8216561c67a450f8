/* The relaxation step in correction form: K delta = -dt M R_h(phi^n), phi^{n+1} = phi^n + delta,
 * with K = P = (I - s Lap_2)^2, s = sqrt(beta dt M c) (stabilized), or the linearized operator
 * (solve/linearized.h). delta = 0 exactly when R_h = 0, so the steady state is the compact-FD one
 * whatever dt, beta or the solver tolerance. A StepContext holds what every image on one grid
 * and communicator shares (model, Helmholtz set-up, Krylov solver, scratch); a step takes the
 * context and one Image (image.h) and nothing else. */
#pragma once
#include "step/image.h"
#include "solve/helmholtz.h"
#include "solve/linearized.h"

/* STEP_NEWTON is relax's only: its iteration is newton.h's, not a step of this file */
typedef enum { STEP_STABILIZED, STEP_LINEARIZED, STEP_NEWTON } StepKind;
extern const char *const StepKindNames[];

/* The numerics of a step, read from -step, -dt, -mobility, -beta, -solver, -solver_tol,
 * -ksp_step_rtol and -anderson. */
typedef struct {
  StepKind        kind;
  PetscReal       dt, M, beta;
  HelmholtzSolver solver;
  PetscReal       solver_tol, ksp_rtol;
  PetscInt        anderson; /* depth of each image's Anderson mixing (0: off) */
} StepOptions;

typedef struct {
  StepOptions  opt;
  EnergyModel *em;
  Derivatives  dv;  /* the derivatives of the image being stepped */
  Helmholtz    H;
  Linearized   lin; /* STEP_LINEARIZED only */
  Vec          R, delta, deltaA, deltaV, work, normal;
  PetscReal    along; /* what a string step removes of the tangential part: 1 (normal), 2 (climbing) */
  double       t_model, t_solve; /* wall seconds in the model (energies, R_h) and in K^{-1}, summed
                                    over every step taken: where a step's time goes */
} StepContext;

/* solver auto is the direct solve on one rank of comm, PFMG on more. -step newton is a user-input
 * error here (a merge's or a test's steps); relax and string, whose runs can iterate by
 * newton.h's Newton-Krylov, read the options with StepOptionsFromOptionsNewton. */
PetscErrorCode StepOptionsFromOptions(MPI_Comm comm, StepOptions *o);
PetscErrorCode StepOptionsFromOptionsNewton(MPI_Comm comm, StepOptions *o);
PetscErrorCode StepContextCreate(EnergyModel *em, const StepOptions *o, StepContext *ctx);
PetscErrorCode StepContextDestroy(StepContext *ctx);
/* Energies and derivatives of the image's field, and its E_aug, without stepping. */
PetscErrorCode StepEvaluate(StepContext *ctx, Image *im);
/* StepEvaluate, then the constrained residual's norm with the current multipliers: the figures
 * of a state that is not stepped from (a run's final row). */
PetscErrorCode StepMeasure(StepContext *ctx, Image *im);
/* One step of the image in place (multiplier update, solves, Anderson mixing). */
PetscErrorCode StepTake(StepContext *ctx, Image *im);
/* The step of a string image: the residual's L2 component along the unit tangent tau (unit in
 * ModelInner) is removed before the correction, and with exact constraints that of the directions
 * dA/dphi and dV/dphi too, so that the fixed points are the L2 minimal energy path, not the path
 * of the preconditioner's metric (project first, then precondition); resnorm is then the norm of
 * the normal residual. */
PetscErrorCode StepTakeNormal(StepContext *ctx, Image *im, Vec tau);
/* The step of a climbing image: the residual's L2 component along tau reversed instead of
 * removed (and with exact constraints that of dA/dphi and dV/dphi too: the same reflection of
 * every direction, so the multipliers still put A and V on target), so the image climbs the path
 * to its saddle: the reflection is invertible, so its fixed point is a stationary point of the
 * constrained energy. resnorm is then the norm of the whole constrained residual. */
PetscErrorCode StepTakeClimbing(StepContext *ctx, Image *im, Vec tau);
/* The L2 norm of the part of the constrained gradient normal to tau (tau NULL: of all of it),
 * with the multipliers that make it smallest (least squares over dA/dphi and dV/dphi), from the
 * image's field alone: no step, no multiplier of a step. What vanishes at every interior image
 * of an L2 minimal energy path (and at a stationary point), independently of how the path was
 * found. Uses the context's scratch. */
PetscErrorCode StepNormalGradient(StepContext *ctx, Image *im, Vec tau, PetscReal *g);
/* The same constrained gradient itself, into out (NULL: the context's residual vector), with the
 * least-squares multipliers in the code's convention, mult = {gamma, dp} (R = dE/dphi + gamma
 * dA/dphi + dp dV/dphi; 0 for a constraint that is off), and its norm g: the force field's
 * dEbar/dphi (forces.h). Leaves the derivatives of the image's field in the model. */
PetscErrorCode StepConstrainedGradient(StepContext *ctx, Image *im, Vec tau, Vec out, PetscReal mult[2], PetscReal *g);
/* dt M <g, P^{-1} g> for g = dA/dphi and dV/dphi of the image's field: the scales that set the
 * default penalties. */
PetscErrorCode StepConstraintScale(StepContext *ctx, Image *im, PetscReal *sA, PetscReal *sV);
