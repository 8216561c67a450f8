/* A minimal energy path traced down from its saddle, point by point (Gonzalez and Schlegel, J.
 * Chem. Phys. 90, 2154, 1989): from the point x_k with downhill direction t_k = -g_k / |g_k| (g
 * the constrained gradient, unit in ModelInner), the next point is the minimizer of the energy with
 * A and V held on the hypersphere of radius ell/2 about the pivot x_k + (ell/2) t_k, so that the
 * arc through the two points is tangent to the gradient at both ends (second order in ell). Each
 * point is an independent constrained minimization started near its answer: no coupling between
 * points, so its Newton iterations do not grow with the vesicle's size, where the string's do.
 * The sphere's multiplier adds (mu / radius) I to the Hessian, which stiffens the soft shape
 * modes (a hyperplane instead lets the points slide off the path along them). */
#pragma once
#include "step/step.h"

/* One point of a branch and what finding it cost (every attempt at it). */
typedef struct {
  PetscBool end; /* the branch's minimum (a free Newton from the last point) */
  PetscReal E, g, mu, step, turn, chord;
  PetscInt  its, kits, tries;
  double    wall;
} TracePoint;

typedef struct {
  PetscReal ell;       /* the largest arc step (0: not given; the caller's choice) */
  PetscReal ell_first; /* the first step from the saddle */
  PetscReal theta;     /* the next step makes the downhill direction turn by about this (rad) */
  PetscReal theta_max; /* a step that turns it more is retried at half */
  PetscInt  halvings;  /* a point not found in this many halvings of its step ends the branch */
  PetscReal rtol;      /* a point is converged when its residual is below this fraction of |g| */
  PetscInt  its;       /* Newton iterations of one attempt at most */
  PetscInt  points;    /* points of one branch at most */
  PetscReal end_rtol;  /* the minimum's residual, relative to the saddle's gradient scale */
  /* called after each point found (the caller's progress lines); NULL: none */
  PetscErrorCode (*monitor)(void *ctx, PetscInt point, const TracePoint *p);
  void *monitor_ctx;
} TraceOptions;

/* What a branch needs, beside its points, to go on from its last one as if it had not stopped
 * (a restart): the loop's state there. The rest (the last gradient, the chords) is in the points'
 * records. */
typedef struct {
  PetscReal ellk;      /* the next step */
  Multipliers mult;    /* the last point's */
  PetscInt  resumes;   /* how often the branch went on from another saddle */
  Vec       t;         /* the downhill direction at the last point, unit */
} TraceState;

typedef struct TraceBranchS {
  PetscInt    n, cap;
  Vec        *x;  /* the points from the saddle out (the saddle not included), the minimum last */
  TracePoint *pt;
  TraceState  s;
  char        why[192]; /* why the branch stopped */
  /* called after each point with the branch as it stands (n points, s their state): the
   * caller keeps it for a restart at its own interval, and always when last (-trace_points
   * reached); NULL: not kept */
  PetscErrorCode (*keep)(void *ctx, const struct TraceBranchS *br, PetscBool last);
  void *keep_ctx;
} TraceBranch;

/* -trace_ell, -trace_theta, -trace_rtol, -trace_its, -trace_points. */
PetscErrorCode TraceOptionsFromOptions(MPI_Comm comm, TraceOptions *o);

/* One branch down from the saddle (a stationary point of im's constraints, which are held) along
 * sign times mode (its unstable direction, any norm), each point by StepTake's SPHERE role on
 * points (a Newton context; each point's iteration starts afresh from its first pseudo-time
 * step), until the sphere's multiplier turns negative at a small gradient: the minimum may be
 * within the step. The branch then tries its lowest mode, downhill: if the first point along it
 * slopes back or lies higher, the last point is in the minimum's basin, which a free Newton on
 * ends from it converges on and joins on; if not, the branch had come to a flat valley or another
 * saddle, and goes on from that point (at most a few times a branch). im
 * is scratch (its constraint targets are the path's); br is TraceBranchCreate's, empty or kept. */
PetscErrorCode TraceDown(StepContext *points, StepContext *ends, Image *im, Vec saddle, Vec mode, PetscReal sign, const TraceOptions *o, TraceBranch *br);
/* An empty branch with room for o's points, like tmpl. Points appended (TraceBranchAppend) with
 * their state in br->s before TraceDown are a branch kept by an earlier run: it goes on from
 * the last of them. */
PetscErrorCode TraceBranchCreate(const TraceOptions *o, Vec tmpl, TraceBranch *br);
PetscErrorCode TraceBranchAppend(TraceBranch *br, Vec phi, const TracePoint *p);
PetscErrorCode TraceBranchDestroy(TraceBranch *br);
