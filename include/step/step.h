/* The one step interface. Every way an image moves is a method behind StepTake: the flows
 * (stabilized, linearized: flow.h) and Newton (newton_method.h), each told the image's role on a
 * path: free, held normal to the path's tangent, or climbing along it. A StepContext holds what
 * every image on one grid and communicator shares (model, Helmholtz set-up, scratch, timers) and
 * the method with its data; an Image (image.h) holds the field and each method's state of it. */
#pragma once
#include "step/image.h"
#include "step/newton_options.h"
#include "solve/helmholtz.h"
#include "model/field_io.h"

/* A measured state's constraint rows: the constraints' by slot (constraints.h), then its role's. */
#define STEP_ROLE_ROW CON_SLOTS
#define STEP_ROWS     (CON_SLOTS + 1)

typedef struct StepMethod  StepMethod;
typedef struct StepContext StepContext;

/* The numerics of a step, read once from the options (-step, -dt, -mobility, -beta, -solver,
 * -solver_tol, -ksp_step_rtol, -anderson and Newton's keys). */
typedef struct {
  const StepMethod *method;
  PetscReal         dt, M, beta;
  PetscBool         solver_auto; /* -solver auto: the direct solve on a context of one rank, PFMG on more */
  HelmholtzSolver   solver;
  PetscReal         solver_tol, ksp_rtol;
  PetscInt          anderson; /* depth of each image's Anderson mixing (0: off) */
  NewtonOptions     newton;
} StepOptions;

/* What the path asks of one image's step. */
typedef enum {
  STEP_FREE,   /* the whole constrained gradient: relax, a string's free end */
  STEP_NORMAL, /* its part normal to the unit tangent tau: a string's interior image */
  STEP_CLIMB,  /* reflected along tau: the climbing image, which rises to the saddle */
  STEP_SPHERE, /* held on the hypersphere |phi - pivot| = radius: a point of a traced path */
} StepRole;
extern const char *const StepRoleNames[];

/* A role and what it needs: the unit tangent tau in ModelInner (NORMAL, CLIMB), the sphere's
 * centre and radius (SPHERE); for CLIMB also the curvature <tau, H tau> along tau where the path
 * knows it (a saddle search's mode: a method may keep the climb ascending where it is positive;
 * 0: unknown); and the residual the caller stops at, where it has one (0: none), which a method
 * need not solve its step far below. */
typedef struct {
  StepRole  role;
  Vec       tau;
  Vec       pivot;
  PetscReal radius;
  PetscReal rho;
  PetscReal target;
} StepAsk;

/* What a path knows of its own convergence before an iteration's steps, for a method's policy:
 * the iteration, the largest residual over its images at the last one, and at its first. */
typedef struct {
  PetscInt  iteration;
  PetscReal res, res0;
} StepProgress;

struct StepMethod {
  const char *name;
  PetscBool   time_history; /* its steps follow a time history (relax's energy-to-come reads it) */
  PetscBool   exact_multipliers; /* it solves for the multipliers: -constraint_method projection only */
  PetscBool   failure_keeps_state; /* a failed step leaves the image as it was (worth a checkpoint) */
  PetscErrorCode (*create)(StepContext *ctx);
  PetscErrorCode (*destroy)(StepContext *ctx);
  /* optional: before a path iteration's steps (progress), or before steps of an image alone (NULL) */
  PetscErrorCode (*prepare)(StepContext *ctx, const StepProgress *progress);
  PetscErrorCode (*take)(StepContext *ctx, Image *im, const StepAsk *ask);
  /* optional: the image's figures in a role without a step (NULL: FREE alone, by StepMeasure) */
  PetscErrorCode (*measure)(StepContext *ctx, Image *im, const StepAsk *ask, PetscReal cons[STEP_ROWS]);
  /* the time one step advances (a path measures its images' motion per unit of it) */
  PetscReal (*time)(const StepContext *ctx);
  /* optional: the checkpoint attributes of the method's own state, and of its state of an image
   * (made here if the image has none yet, so that a restart can read into it) */
  PetscErrorCode (*attrs)(StepContext *ctx, StateAttrs *t);
  PetscErrorCode (*image_attrs)(StepContext *ctx, Image *im, StateAttrs *t);
};

struct StepContext {
  StepOptions  opt; /* solver resolved on the context's communicator */
  EnergyModel *em;
  const char  *who; /* the command, for the messages of a step */
  Derivatives  dv;  /* the derivatives of the image being stepped */
  Helmholtz    H;
  Vec          R, delta, work, normal;
  Vec          corr[CON_SLOTS]; /* a projected flow's corrections by slot (the centroid's made when held) */
  PetscReal    along;            /* what a flow step removes of the tangential part: 1 (normal), 2 (climbing) */
  double       t_model, t_solve; /* wall seconds in the model (energies, R_h) and in solves, summed
                                    over every step taken: where a step's time goes */
  void        *data;             /* the method's */
};

/* The vectors ctx->corr of the slots c holds, made on first use. */
PetscErrorCode StepCorrections(StepContext *ctx, const Constraints *c);

/* The methods, by name (-step's choices), NULL-terminated. */
const char *const *StepMethodNames(void);
PetscErrorCode     StepMethodFind(MPI_Comm comm, const char *name, const StepMethod **m);

/* Every step key, checked; -solver auto stays unresolved until a context is made. */
PetscErrorCode StepOptionsFromOptions(MPI_Comm comm, StepOptions *o);
PetscErrorCode StepContextCreate(EnergyModel *em, const StepOptions *o, const char *who, StepContext *ctx);
PetscErrorCode StepContextDestroy(StepContext *ctx);

/* Steps of images alone (progress NULL) or of a path's iteration (optional for a method). */
PetscErrorCode StepPrepare(StepContext *ctx, const StepProgress *progress);
/* One step of the image in place, in the role asked. im->e, Eaug and resnorm are those of the
 * state the step started from, im->solves its linear-solver work, im->miss the projection's
 * constraint error when it could not converge. A role the method cannot take is an error. */
PetscErrorCode StepTake(StepContext *ctx, Image *im, const StepAsk *ask);
PetscReal      StepTime(const StepContext *ctx);
/* The steps follow a time history (not Anderson's nor Newton's iterates). */
PetscBool      StepTimeHistory(const StepContext *ctx);
/* The method's checkpoint attributes (method-wide, and of one image), appended to t. */
PetscErrorCode StepAttrs(StepContext *ctx, StateAttrs *t);
PetscErrorCode StepImageAttrs(StepContext *ctx, Image *im, StateAttrs *t);
/* -constraint_method against the method: a one-line user-input error if it cannot serve it. */
PetscErrorCode StepCheckConstraints(MPI_Comm comm, const StepOptions *o, PetscBool projection);

/* Energies and derivatives of the image's field, and its E_aug, without stepping. */
PetscErrorCode StepEvaluate(StepContext *ctx, Image *im);
/* StepEvaluate, then the constrained residual's norm with the current multipliers: the figures
 * of a state that is not stepped from (a run's final row). */
PetscErrorCode StepMeasure(StepContext *ctx, Image *im);
/* A state's figures in the role asked, without a step: im->e, im->resnorm (its residual with the
 * image's multipliers and the role's own at its least-squares value), cons the relative errors of
 * the constraints by slot (0 where off) and in cons[STEP_ROLE_ROW] the role's own constraint
 * (SPHERE: (|phi - pivot|^2 - radius^2) / (2 radius); 0 for FREE), im->mu the role's multiplier.
 * What a traced path's point is converged by. */
PetscErrorCode StepMeasureAsk(StepContext *ctx, Image *im, const StepAsk *ask, PetscReal cons[STEP_ROWS]);
/* ctx->R = the constrained residual of the evaluated image with its current multipliers (its
 * part normal to tau when tau is given; ctx->along decides how much of the tangential part goes)
 * and im->resnorm its norm: what a flow step corrects. */
PetscErrorCode StepResidual(StepContext *ctx, Image *im, Vec tau);
/* out = v - along <v, tau> tau (out may be v). */
PetscErrorCode StepNormal(StepContext *ctx, Vec tau, Vec v, Vec out);
/* The L2 norm of the part of the constrained gradient normal to tau (tau NULL: of all of it),
 * with the multipliers that make it smallest (least squares over the gradients of the constraints
 * that are on), from the
 * image's field alone: no step, no multiplier of a step. What vanishes at every interior image
 * of an L2 minimal energy path (and at a stationary point), independently of how the path was
 * found. Uses the context's scratch. */
PetscErrorCode StepNormalGradient(StepContext *ctx, Image *im, Vec tau, PetscReal *g);
/* The same constrained gradient itself, into out (NULL: the context's residual vector), with the
 * least-squares multipliers by slot (constraints.h) in the code's convention, mult = {gamma, dp,
 * f_0, f_1, f_2} (R = dE/dphi + gamma dA/dphi + dp dV/dphi + sum f_d dG_d/dphi; 0 for a constraint
 * that is off), and its norm g: the force field's
 * dEbar/dphi (analysis/forces.h). Leaves the derivatives of the image's field in the model. */
PetscErrorCode StepConstrainedGradient(StepContext *ctx, Image *im, Vec tau, Vec out, PetscReal mult[CON_SLOTS], PetscReal *g);
/* dt M <g, P^{-1} g> for g = dA/dphi and dV/dphi of the image's field: the scales that set the
 * default penalties. */
PetscErrorCode StepConstraintScale(StepContext *ctx, Image *im, PetscReal *sA, PetscReal *sV);
