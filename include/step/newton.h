/* The Newton-Krylov iteration on PETSc's SNES for stationary states of the constrained energy,
 * globalized by pseudo-transient continuation: the solver under -step newton (newton_method.h,
 * which decides which mode serves which role and keeps each image's NewtonState). One call of
 * NewtonTake is one Newton iteration. */
#pragma once
#include "step/step.h"
#include "step/newton_deflation.h"
#include "step/newton_factored.h"
#include "solve/linearized.h"
#include <petscsnes.h>

/* An image's pseudo-time state, which a checkpoint restores for an exact restart: the pseudo-time
 * step and the control norm its growth is measured against. */
typedef struct {
  PetscReal dt, fprev;
} NewtonState;

/* What is solved for. FREE: a stationary point of the constrained energy (relax, a string's free
 * end). HYPERPLANE: a string image, held to the hyperplane through where it started normal to the
 * unit tangent tau: a third multiplier mu, R + gamma dA/dphi + dp/2 + mu tau = 0, whose zeros are
 * exactly the zeros of the L2 normal gradient (StepNormalGradient), the L2 minimal energy path's
 * condition, not a preconditioner's. CLIMB: a stationary point again, with the pseudo-time shift
 * reflected along tau, (I - 2 tau tau^T) / dt: the climbing image's flow, which rises along the
 * path to the saddle while dt is small, and is Newton on the saddle once dt is large. */
typedef enum { NEWTON_FREE, NEWTON_HYPERPLANE, NEWTON_CLIMB, NEWTON_SPHERE } NewtonMode;
/* SPHERE (a traced path's point, Gonzalez-Schlegel): a stationary point of the energy with A and V held and
 * on the hypersphere |phi - pivot| = radius (ModelInner's norm): the third multiplier mu, R + gamma
 * dA/dphi + dp/2 + mu (phi - pivot)/radius = 0, c = (|phi - pivot|^2 - radius^2)/(2 radius) = 0; the
 * constraint's row and column (phi - pivot)/radius are those of the Jacobian's base point, and the
 * phi block gains (mu/radius) I. mu starts every iteration at its least-squares value (as the
 * hyperplane's). Takes a solver created with the tangent's slot. */

/* The bordered unknown's multipliers by slot: the constraints' (constraints.h), then the
 * tangent's or the sphere's. */
#define NEWTON_TANGENT CON_SLOTS
#define NEWTON_SLOTS   (CON_SLOTS + 1)

typedef struct {
  NewtonOptions opt;
  NewtonState   st;
  StepContext  *ctx;  /* model, derivatives and timers shared with relax */
  Image        *im;   /* the image being solved for (targets, multipliers) */
  PetscInt      nc;   /* multipliers in the bordered unknown: the constraints', the tangent's, on rank 0 */
  PetscBool     hyperplane; /* created with the tangent's slot: HYPERPLANE only */
  NewtonMode    mode;
  PetscBool     descended; /* the last step passed the energy's search (EnergySearch) */
  Vec           tau;        /* HYPERPLANE, CLIMB: the unit tangent (ModelInner), not owned */
  PetscReal     climb_flip; /* CLIMB: -climb_flip tau tau^T added to the Jacobian: a saddle search sets
                               2 max(rho, 0), rho = <tau, H tau>, so that the shifted Jacobian's tau
                               row is -(1/dt + |rho|) whatever rho's sign, an ascent along tau at every
                               dt (without it the climb turns downhill where the start's curvature
                               along tau is positive) */
  Vec           base, dphi; /* HYPERPLANE: phi where the iteration started; scratch */
  Vec           pivot;      /* SPHERE: the sphere's centre, not owned */
  PetscReal     radius;     /* SPHERE: its radius */
  PetscReal     target;     /* the residual the caller stops at (0: none): the linear solve's tolerance follows it */
  PetscReal     ksp_rtol;   /* the linear solve's relative tolerance otherwise (-ksp_rtol) */
  Vec           nsph;       /* SPHERE: (phi - pivot)/radius at the Jacobian's base point (tau points here) */
  const char   *who;        /* the command that names a retry on stderr */
  SNES          snes;
  Mat           J, mffd;
  Vec           x, f, f0, xsave;           /* bordered: the unknown, F, F at the start, a copy */
  Vec           phi, r, sqw, bA, half, t1, t2; /* fields: sqrt(w), dA/dphi, dV/dphi = 1/2 */
  Vec           bX[3];                     /* the held centroid's columns (x_d - c_d)/2 */
  Vec           Z[NEWTON_SLOTS];           /* P^{-1} of each slot's column */
  Vec           dgA;                       /* the second variation of dA/dphi along v */
  SecondVariation sv;                      /* NEWTON_JACOBIAN_ANALYTIC */
  PetscReal     lam[NEWTON_SLOTS];         /* the multipliers at the Jacobian's base point */
  PetscReal     pshift;                    /* SPHERE: max(0, mu/radius), the Helmholtz pair's extra shift */
  PetscReal     mu;                        /* the tangent's or sphere's multiplier where the last iteration started */
  PetscReal     S[NEWTON_SLOTS][NEWTON_SLOTS]; /* the Schur complement C P^{-1} B of the multipliers */
  Helmholtz     H;       /* (I - Lap_2 / 2): the bulk of L^2 = (Lap_2 - W'')^2 */
  Linearized    lin;     /* NEWTON_PC_LINEARIZED: (I + a L^2) solved by FGMRES */
  Factored      fac;     /* NEWTON_PC_FACTORED: c K^2, two CG solves of K */
  Energies      e;       /* of the last residual evaluated */
  Energies      e0;      /* of the state the iteration started from */
  Deflation     dfl;     /* -newton_deflate: the shape modes, exact in the preconditioner */
} Newton;

/* ctx and im must outlive the solver; the constraints of im decide the multipliers. */
/* Newton's keys (newton_options.h), checked against the step's -dt. */
PetscErrorCode NewtonOptionsFromOptions(MPI_Comm comm, const StepOptions *so, NewtonOptions *o);
PetscErrorCode NewtonCreate(StepContext *ctx, Image *im, const NewtonOptions *o, Newton *nt);
/* The same with the tangent's slot: for a string's interior images (NewtonTakeImage, HYPERPLANE). */
PetscErrorCode NewtonCreateHyperplane(StepContext *ctx, Image *im, const NewtonOptions *o, Newton *nt);
PetscErrorCode NewtonDestroy(Newton *nt);
/* One pseudo-transient Newton iteration of the image in place. im->e, Eaug and resnorm are those
 * of the state the iteration started from (as StepTake's), im->solves its Krylov iterations. A
 * failed iteration is retried from the same state at a smaller pseudo-time step; when that runs
 * out, a PETSC_ERR_NOT_CONVERGED error names SNES's reason and the state is left as it was. */
PetscErrorCode NewtonTake(Newton *nt);
/* One solver for many images: NewtonTake of image im in the given mode (tau: NULL for FREE), its
 * pseudo-time state st swapped in and out, so each image keeps its own. */
PetscErrorCode NewtonTakeImage(Newton *nt, Image *im, NewtonMode mode, Vec tau, NewtonState *st);
/* The bound image's residual without a step, in the mode last set (HYPERPLANE, SPHERE: with the
 * least-squares mu, returned in *mu; else 0): resnorm, the 2-norm of F's phi rows (the
 * volume-weighted residual), and the constraint rows alone by slot (A, V, the centroid's, the
 * tangent's or sphere's; 0 where off). */
PetscErrorCode NewtonMeasure(Newton *nt, PetscReal *resnorm, PetscReal g[NEWTON_SLOTS], PetscReal *mu);
