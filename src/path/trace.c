/* A path traced down from its saddle: Gonzalez-Schlegel steps on hyperspheres, their length
 * adapted to the turn of the downhill direction, each point by Newton in the SPHERE role. */
#include "path/trace.h"
#include "analysis/index.h"
#include "base/options.h"

#define USER_CHECK(cond, ...) PetscCheck(cond, comm, PETSC_ERR_USER_INPUT, __VA_ARGS__)
/* a point is the sphere's far stationary point when its chord is at least this much of the step
 * (the near one, the old point's side, has a chord near 0) */
#define TRACE_CHORD_MIN 0.7
/* the blend of the profile predictor: u = atanh(phi) where the three points' |phi| are at most
 * PRED_IN, phi beyond PRED_OUT (the profile update's blend, newton.c) */
#define PRED_IN  0.999
#define PRED_OUT 0.9999
/* no residual, a point's or a minimum's, is asked below its round-off: the residual's fourth
 * derivatives carry about this much relative round-off in each cell, h^-4 times the field, summed
 * over the box (measured, with a margin of 3: tools/report/2026-12-21-residual-floor.md) */
#define TRACE_FLOOR 5e-16
/* how often a branch goes on after its stop rule fired short of the minimum (at another saddle),
 * and the LOBPCG steps (factored) for the unstable mode it goes on along */
#define TRACE_RESUMES    3
#define TRACE_MODE_STEPS 100

PetscErrorCode TraceOptionsFromOptions(MPI_Comm comm, TraceOptions *o)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(o, sizeof *o));
  PetscBool set;
  PetscCall(OptGetReal(comm, "-trace_ell", &o->ell, &set));
  USER_CHECK(!set || o->ell > 0, "-trace_ell: expected a largest arc step > 0, got %g", (double)o->ell);
  PetscCall(OptGetReal(comm, "-trace_theta", &o->theta, NULL));
  USER_CHECK(o->theta > 0 && o->theta < 1, "-trace_theta: expected a turn per step in (0, 1) radians, got %g", (double)o->theta);
  PetscCall(OptGetReal(comm, "-trace_rtol", &o->rtol, NULL));
  USER_CHECK(o->rtol > 0 && o->rtol < 1, "-trace_rtol: expected a fraction of the gradient in (0, 1), got %g", (double)o->rtol);
  PetscCall(OptGetInt(comm, "-trace_its", &o->its, NULL));
  USER_CHECK(o->its >= 1, "-trace_its: expected at least 1 Newton iteration a point, got %d", (int)o->its);
  PetscCall(OptGetInt(comm, "-trace_points", &o->points, NULL));
  USER_CHECK(o->points >= 1, "-trace_points: expected at least 1 point a branch, got %d", (int)o->points);
  o->ell_first = o->ell / 4, o->halvings = 8, o->theta_max = 0.5, o->end_rtol = 1e-9;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode TraceBranchCreate(const TraceOptions *o, Vec tmpl, TraceBranch *br)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(br, sizeof *br));
  br->cap = o->points + 1;
  PetscCall(PetscCalloc2(br->cap, &br->x, br->cap, &br->pt));
  PetscCall(VecDuplicate(tmpl, &br->s.t));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode TraceBranchAppend(TraceBranch *br, Vec phi, const TracePoint *p)
{
  PetscFunctionBeginUser;
  PetscCheck(br->n < br->cap, PETSC_COMM_SELF, PETSC_ERR_PLIB, "trace: more points than room");
  PetscCall(VecDuplicate(phi, &br->x[br->n]));
  PetscCall(VecCopy(phi, br->x[br->n]));
  br->pt[br->n++] = *p;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode TraceBranchDestroy(TraceBranch *br)
{
  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < br->n; i++) PetscCall(VecDestroy(&br->x[i]));
  PetscCall(PetscFree2(br->x, br->pt));
  PetscCall(VecDestroy(&br->s.t));
  br->n = br->cap = 0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Norm(EnergyModel *em, Vec a, PetscReal *n)
{
  PetscFunctionBeginUser;
  PetscCall(ModelInner(em, a, a, n));
  *n = PetscSqrtReal(*n);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The quadratic through three points (arc parameters s0 < s1 < s2) at s, cell by cell in u =
 * atanh(phi) inside the interface, where a displacement of the interface is linear, and in phi in
 * the bulk: a quadratic in phi of three shifted tanh profiles is no tanh profile, and its residual
 * is the stiff profile modes' (at R* = 20 it cost the secant start two Newton iterations more). */
static PetscErrorCode ProfileExtrapolate(Vec x0, Vec x1, Vec x2, PetscReal s0, PetscReal s1, PetscReal s2, PetscReal s, Vec out)
{
  const PetscScalar *a, *b, *c;
  PetscScalar       *o;
  PetscInt           n;
  PetscReal l0 = (s - s1) * (s - s2) / ((s0 - s1) * (s0 - s2)), l1 = (s - s0) * (s - s2) / ((s1 - s0) * (s1 - s2)), l2 = (s - s0) * (s - s1) / ((s2 - s0) * (s2 - s1));

  PetscFunctionBeginUser;
  PetscCall(VecGetLocalSize(out, &n));
  PetscCall(VecGetArrayRead(x0, &a));
  PetscCall(VecGetArrayRead(x1, &b));
  PetscCall(VecGetArrayRead(x2, &c));
  PetscCall(VecGetArray(out, &o));
  for (PetscInt i = 0; i < n; i++) {
    PetscReal m = PetscMax(PetscAbsReal(a[i]), PetscMax(PetscAbsReal(b[i]), PetscAbsReal(c[i])));
    PetscReal lin = l0 * a[i] + l1 * b[i] + l2 * c[i], t = (PRED_OUT - m) / (PRED_OUT - PRED_IN);
    PetscReal w = t <= 0 ? 0 : t >= 1 ? 1 : t * t * (3 - 2 * t);
    o[i]        = lin;
    if (w > 0) o[i] = w * PetscTanhReal(l0 * PetscAtanhReal(a[i]) + l1 * PetscAtanhReal(b[i]) + l2 * PetscAtanhReal(c[i])) + (1 - w) * lin;
  }
  PetscCall(VecRestoreArray(out, &o));
  PetscCall(VecRestoreArrayRead(x2, &c));
  PetscCall(VecRestoreArrayRead(x1, &b));
  PetscCall(VecRestoreArrayRead(x0, &a));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* TRACE_FLOOR sqrt(the box's volume in ModelInner's weights) / h^4 */
static PetscReal RoundoffFloor(const EnergyModel *em)
{
  const Grid *g   = em->grid;
  PetscReal   vol = g->axisymmetric ? PETSC_PI * g->L[0] * g->L[0] * g->L[1] : g->L[0] * g->L[1] * (g->dim == 3 ? g->L[2] : 1), h = g->h[0];

  for (PetscInt d = 1; d < g->dim; d++) h = PetscMin(h, g->h[d]);
  return TRACE_FLOOR * PetscSqrtReal(vol * em->symfactor) / (h * h * h * h);
}

/* Newton iterations of im in the role asked until its residual is at most tol and its
 * constraints are met (the sphere's relative to its radius), at most maxits; *ok false when they
 * did not get there or an iteration failed (its retries ran out): the caller tries a shorter step.
 * Each attempt starts the method afresh: its pseudo-time step is the context's first. */
static PetscErrorCode SolvePoint(StepContext *ctx, Image *im, const StepAsk *ask, PetscReal tol, PetscInt maxits, PetscBool *ok, PetscInt *its, PetscInt *kits)
{
  PetscReal ctol = ConstraintsProjectTolerance(ctx->em->grid->N[0] * ctx->em->grid->N[1] * ctx->em->grid->N[2]) * 100, cons[STEP_ROWS];

  PetscFunctionBeginUser;
  *its = *kits = 0, *ok = PETSC_FALSE;
  PetscCall(ImageResetState(im));
  for (;;) {
    PetscErrorCode ierr;
    PetscCall(StepMeasureAsk(ctx, im, ask, cons));
    PetscReal scale = ask->role == STEP_SPHERE ? ask->radius : 1;
    PetscBool met = (PetscBool)(PetscAbsReal(cons[STEP_ROLE_ROW]) <= ctol * scale);
    for (PetscInt k = 0; k < CON_SLOTS; k++) met = (PetscBool)(met && PetscAbsReal(cons[k]) <= ctol);
    if (im->resnorm <= tol && met) {
      *ok = PETSC_TRUE;
      break;
    }
    if (*its >= maxits || PetscIsInfOrNanReal(im->resnorm)) break;
    PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
    ierr = StepTake(ctx, im, ask);
    PetscCall(PetscPopErrorHandler());
    (*its)++, *kits += im->solves;
    if (ierr == PETSC_ERR_NOT_CONVERGED) break; /* the state is as it was */
    PetscCall(ierr);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The constrained gradient of im's field into g, its norm gn. */
static PetscErrorCode Gradient(StepContext *ctx, Image *im, Vec g, PetscReal *gn)
{
  PetscReal mult[CON_SLOTS];

  PetscFunctionBeginUser;
  PetscCall(StepConstrainedGradient(ctx, im, NULL, g, mult, gn));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The scratch of a branch: the pivot, the gradient, a difference; t is the branch's downhill
 * direction (br->s.t). */
typedef struct {
  Vec pivot, t, g, d;
} Scratch;

/* The start of the next point: x + step t, or the profile's quadratic through the last three
 * points, put on the sphere. */
static PetscErrorCode Predict(EnergyModel *em, Vec xprev2, Vec xprev, Vec xcur, PetscReal dprev, PetscReal dcur, PetscReal step, PetscReal radius, Scratch *sc, Vec out)
{
  PetscReal d;

  PetscFunctionBeginUser;
  PetscCall(VecWAXPY(out, step, sc->t, xcur));
  if (!xprev2) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(ProfileExtrapolate(xprev2, xprev, xcur, -dprev - dcur, -dcur, 0, step, out));
  PetscCall(VecAXPY(out, -1.0, sc->pivot));
  PetscCall(Norm(em, out, &d));
  PetscCall(VecAYPX(out, radius / d, sc->pivot));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The branch's minimum: a free Newton from its last point xcur, to a residual end_rtol of the
 * saddle's gradient scale, into im->phi; p its record (the chord from xcur). */
static PetscErrorCode FreeMinimum(StepContext *ends, Image *im, Vec xcur, PetscReal gscale, const TraceOptions *o, Vec work, TracePoint *p)
{
  MPI_Comm  comm = ends->em->grid->comm;
  double    t0   = MPI_Wtime();
  PetscBool ok;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(p, sizeof *p));
  p->end = PETSC_TRUE;
  PetscCall(VecCopy(xcur, im->phi));
  PetscReal tol = PetscMax(o->end_rtol * gscale, RoundoffFloor(ends->em));
  PetscCall(SolvePoint(ends, im, &(StepAsk){.role = STEP_FREE}, tol, 200, &ok, &p->its, &p->kits));
  PetscCheck(ok, comm, PETSC_ERR_NOT_CONVERGED, "trace: the branch's minimum did not converge (residual %.3e after %d Newton iterations)", (double)im->resnorm, (int)p->its);
  PetscCall(VecWAXPY(work, -1.0, xcur, im->phi));
  PetscCall(Norm(ends->em, work, &p->chord));
  p->E = im->e.E, p->g = im->resnorm, p->wall = MPI_Wtime() - t0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The lowest mode near the Newton step from im's field into t, unit, signed along downhill; rho
 * its curvature. The Newton step weighs each mode of the gradient by the inverse of its curvature,
 * so it points along the flattest (a valley's floor), where the downhill direction itself is
 * nearly a stiff mode, from which LOBPCG does not move (tools/report/2026-12-24-paper-path.md).
 * im's field is as it was. */
static PetscErrorCode DownhillMode(StepContext *ctx, Image *im, Vec downhill, Vec t, PetscReal *rho)
{
  HessianModeResult hm;
  PetscReal         along, n;
  PetscInt          its, kits;
  PetscBool         ok;
  Vec               x;
  Multipliers       m0;

  PetscFunctionBeginUser;
  ConstraintsMultipliersGet(&im->con, &m0);
  PetscCall(VecDuplicate(im->phi, &x));
  PetscCall(VecCopy(im->phi, x));
  PetscCall(SolvePoint(ctx, im, &(StepAsk){.role = STEP_FREE}, 0, 1, &ok, &its, &kits));
  PetscCall(VecWAXPY(t, -1.0, x, im->phi));
  PetscCall(VecCopy(x, im->phi));
  ConstraintsMultipliersSet(&im->con, &m0);
  PetscCall(Norm(ctx->em, t, &n));
  if (!(n > 0)) PetscCall(VecCopy(downhill, t)); /* the Newton step failed */
  PetscCall(HessianModeLOBPCG(ctx, im, t, PETSC_TRUE, TRACE_MODE_STEPS, 0, 0, &hm));
  PetscCall(ModelInner(ctx->em, t, downhill, &along));
  PetscCall(VecScale(t, along < 0 ? -1 : 1));
  *rho = hm.lambda;
  PetscCall(PetscInfo(NULL, "trace: the lowest mode from a Newton step %.4g long (%d Krylov): curvature %.3e, %.3f of it downhill\n", (double)n, (int)kits, (double)hm.lambda, (double)PetscAbsReal(along)));
  PetscCall(VecDestroy(&x));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* A branch's walk down: its last three points, the step, and what the stop rule has seen. */
typedef struct {
  EnergyModel *em;
  Scratch      sc;
  Vec          xcur, xprev, xprev2; /* the last points (the saddle counts as one) */
  PetscReal    dcur, dprev;         /* their chords */
  PetscReal    gcur, gmax;          /* the last point's gradient, the branch's largest */
  PetscReal    ellk;                /* the next step */
  PetscBool    fresh;               /* the next point is the first off a saddle or a corner */
  PetscReal    eprobe;              /* after a resume, the energy its first point must be below */
  PetscInt     resumes;
  PetscInt     tries, fits, fkits; /* the attempts at the next point so far, their iterations */
  double       fwall;
  PetscInt     far_at; /* the free Newton from this point landed beyond a step: */
  TracePoint   far;    /* its end, kept */
  Vec          farx;
  Multipliers  far_mult;
} Walk;

/* what an attempt at the next point found */
typedef enum { NEXT_POINT, NEXT_HALVED, NEXT_INSIDE, NEXT_MINIMUM, NEXT_NONE } Next;

/* The walk from the saddle along sign times its mode, or from a kept branch's last point. */
static PetscErrorCode WalkStart(EnergyModel *em, Image *im, Vec saddle, Vec mode, PetscReal sign, const TraceOptions *o, TraceBranch *br, Walk *w)
{
  PetscInt  k = br->n;
  PetscReal nm;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(w, sizeof *w));
  w->em = em, w->sc.t = br->s.t, w->xcur = saddle, w->ellk = o->ell_first, w->fresh = (PetscBool)!k, w->eprobe = PETSC_MAX_REAL, w->far_at = -1;
  Vec *v[] = {&w->sc.pivot, &w->sc.g, &w->sc.d};
  for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) PetscCall(VecDuplicate(saddle, v[i]));
  if (k) { /* a kept branch: the state after its last point */
    for (PetscInt i = 0; i < k; i++) w->gmax = PetscMax(w->gmax, br->pt[i].g);
    w->gcur = br->pt[k - 1].g, w->dcur = br->pt[k - 1].chord, w->dprev = k > 1 ? br->pt[k - 2].chord : 0;
    w->xcur = br->x[k - 1], w->xprev = k > 1 ? br->x[k - 2] : saddle, w->xprev2 = k > 2 ? br->x[k - 3] : k > 1 ? saddle : NULL;
    w->ellk = br->s.ellk, w->resumes = br->s.resumes;
    ConstraintsMultipliersSet(&im->con, &br->s.mult);
  } else {
    PetscCall(Norm(em, mode, &nm));
    PetscCall(VecAXPBY(w->sc.t, sign / nm, 0, mode)); /* off the saddle: its unstable mode */
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode WalkDestroy(Walk *w)
{
  PetscFunctionBeginUser;
  Vec *v[] = {&w->sc.pivot, &w->sc.g, &w->sc.d, &w->farx};
  for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) PetscCall(VecDestroy(v[i]));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* One attempt at point k + 1 at the step w->ellk: the start predicted on the sphere about the
 * pivot x_k + (step/2) t, its far side, then Newton. NEXT_POINT: found and kept to, im->phi is
 * it and *p its record; otherwise im is back at x_k, and br->why says why when the branch stops
 * here. */
static PetscErrorCode Attempt(StepContext *points, Image *im, const TraceOptions *o, PetscInt k, TraceBranch *br, Walk *w, Next *next, TracePoint *p)
{
  EnergyModel *em = w->em;
  Scratch     *sc = &w->sc;
  double       t0 = MPI_Wtime();
  PetscReal    step = w->ellk, radius = step / 2, gn, cth, th, chord;
  PetscInt     its, kits;
  PetscBool    ok;
  Multipliers  m0; /* a retry starts from the old point's */

  PetscFunctionBeginUser;
  ConstraintsMultipliersGet(&im->con, &m0);
  PetscCall(VecWAXPY(sc->pivot, radius, sc->t, w->xcur));
  PetscCall(Predict(em, w->xprev2, w->xprev, w->xcur, w->dprev, w->dcur, step, radius, sc, im->phi));
  /* converged at rtol of the gradient being left; off the saddle, whose gradient is round-off,
   * of the start's */
  if (w->fresh) PetscCall(Gradient(points, im, sc->g, &w->gcur));
  PetscReal tol = PetscMax(o->rtol * w->gcur, RoundoffFloor(em));
  /* the Krylov solves only as tight as the point's tolerance needs (StepAsk.target); where
   * that fails (in a flat valley), the same step with full ones before a halving */
  PetscCall(SolvePoint(points, im, &(StepAsk){.role = STEP_SPHERE, .pivot = sc->pivot, .radius = radius, .target = tol}, tol, o->its, &ok, &its, &kits));
  if (!ok) {
    w->fits += its, w->fkits += kits;
    PetscCall(Predict(em, w->xprev2, w->xprev, w->xcur, w->dprev, w->dcur, step, radius, sc, im->phi));
    ConstraintsMultipliersSet(&im->con, &m0);
    PetscCall(SolvePoint(points, im, &(StepAsk){.role = STEP_SPHERE, .pivot = sc->pivot, .radius = radius}, tol, o->its, &ok, &its, &kits));
  }
  PetscReal mu = im->mu;
  PetscCall(Gradient(points, im, sc->g, &gn));
  PetscCall(VecWAXPY(sc->d, -1.0, w->xcur, im->phi));
  PetscCall(Norm(em, sc->d, &chord));
  PetscCall(ModelInner(em, sc->t, sc->g, &cth)); /* the turn of the downhill direction over the step */
  cth = -cth / gn, th = PetscAcosReal(PetscMax(-1, PetscMin(1, cth)));
  w->fits += its, w->fkits += kits, w->fwall += MPI_Wtime() - t0, w->tries++;
  /* found: converged on the sphere's far side. The minimum within the step: the multiplier <= 0
   * (the gradient points back at the pivot) at a small gradient; at a large one it is another
   * stationary point on the sphere, and the step is too long. Not read on the first point
   * off a saddle. */
  PetscBool found  = (PetscBool)(ok && chord >= TRACE_CHORD_MIN * step);
  PetscBool inside = (PetscBool)(found && !(mu > 0) && !w->fresh && gn < 0.5 * w->gmax && gn < 4 * w->gcur);
  /* the turn is not read on a fresh point either: at a stationary point the downhill direction
   * is not defined, and the path may turn a corner there (into a flat valley) */
  PetscBool good = (PetscBool)(found && (inside || (mu > 0 && (w->fresh || th <= o->theta_max))));
  /* a resume's first point: if the far side slopes back at a small gradient (or lies higher),
   * the last point is in the minimum's basin */
  PetscBool minimum = (PetscBool)(found && w->fresh && w->eprobe < PETSC_MAX_REAL && ((!(mu > 0) && gn < 0.5 * w->gmax && gn < 4 * br->pt[k - 1].g) || im->e.E >= w->eprobe));
  PetscCall(PetscInfo(NULL, "trace: point %d: step %.4g E %.10f |g| %.3e mu %+.3e chord %.4f turn %.3f; %d Newton, %d Krylov%s\n", (int)(k + 1), (double)step, (double)im->e.E, (double)gn, (double)mu, (double)chord, (double)th, (int)its, (int)kits, good ? "" : " (retried at half the step)"));
  if (good && !inside && !minimum) {
    *p       = (TracePoint){PETSC_FALSE, im->e.E, gn, mu, step, th, chord, w->fits, w->fkits, w->tries, w->fwall};
    w->fits = w->fkits = w->tries = 0, w->fwall = 0;
    *next = NEXT_POINT;
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  PetscCall(VecCopy(w->xcur, im->phi));
  ConstraintsMultipliersSet(&im->con, &m0);
  if (minimum) {
    PetscCall(PetscSNPrintf(br->why, sizeof br->why, "the minimum within the step after %d points (along its lowest mode the energy rises)", (int)k));
    *next = NEXT_MINIMUM;
  } else if (inside) {
    PetscCall(PetscSNPrintf(br->why, sizeof br->why, "the minimum within the step after %d points (the sphere's multiplier %.2e <= 0)", (int)k, (double)mu));
    *next = NEXT_INSIDE;
  } else if (w->tries > o->halvings) {
    PetscCall(PetscSNPrintf(br->why, sizeof br->why, "point %d not found in %d halvings of its step, down to %.3g", (int)(k + 1), (int)o->halvings, (double)w->ellk));
    *next = NEXT_NONE;
  } else w->ellk /= 2, *next = NEXT_HALVED;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The point found (im->phi, record p) appended as point k + 1, the walk moved to it: the
 * downhill direction there, the next step from the turn. */
static PetscErrorCode Advance(Image *im, const TraceOptions *o, TracePoint *p, TraceBranch *br, Walk *w)
{
  PetscInt k;

  PetscFunctionBeginUser;
  PetscCall(TraceBranchAppend(br, im->phi, p));
  k = br->n, w->fresh = PETSC_FALSE;
  if (o->monitor) PetscCall(o->monitor(o->monitor_ctx, k, p));
  w->xprev2 = w->xprev, w->xprev = w->xcur, w->xcur = br->x[br->n - 1], w->gcur = p->g, w->gmax = PetscMax(w->gmax, p->g);
  w->dprev = w->dcur, w->dcur = p->chord;
  PetscCall(VecAXPBY(w->sc.t, -1 / p->g, 0, w->sc.g));
  w->ellk = PetscMin(o->ell, w->ellk * PetscMin(2, PetscMax(0.5, o->theta / PetscMax(p->turn, 1e-12))));
  br->s.ellk = w->ellk, br->s.resumes = w->resumes;
  ConstraintsMultipliersGet(&im->con, &br->s.mult);
  if (br->keep) PetscCall(br->keep(br->keep_ctx, br, k == o->points));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The stop rule fired after point k. Its picture, the minimum within the ball, needs every
 * curvature positive; where the gradient has fallen nearly to 0 the branch may instead have come
 * to a flat valley (or another saddle) that the step crossed, its minimum far down, where a free
 * Newton is costly. The lowest curvature decides; where it is positive and the free Newton still
 * goes beyond a step, the valley curves up: the branch goes on too. *on: it goes on along the
 * mode (w->sc.t); otherwise im->phi is the minimum and *end its record. */
static PetscErrorCode LowestModeDecides(StepContext *points, StepContext *ends, Image *im, const TraceOptions *o, PetscInt k, TraceBranch *br, Walk *w, PetscBool *on, TracePoint *end)
{
  PetscReal   rho;
  Multipliers m0;

  PetscFunctionBeginUser;
  ConstraintsMultipliersGet(&im->con, &m0);
  PetscCall(DownhillMode(points, im, w->sc.t, w->sc.d, &rho));
  *on = (PetscBool)!(rho > 0);
  if (!*on) {
    PetscCall(FreeMinimum(ends, im, w->xcur, w->gmax, o, w->sc.g, end));
    *on = (PetscBool)(end->chord > o->ell);
    if (*on) { /* kept: should the branch end at this point after all, this is its end */
      if (!w->farx) PetscCall(VecDuplicate(w->xcur, &w->farx));
      PetscCall(VecCopy(im->phi, w->farx));
      w->far = *end, w->far_at = k;
      ConstraintsMultipliersGet(&im->con, &w->far_mult);
      PetscCall(PetscInfo(NULL, "trace: the free Newton from point %d landed %.4g away, beyond the largest step\n", (int)k, (double)end->chord));
      PetscCall(VecCopy(w->xcur, im->phi));
      ConstraintsMultipliersSet(&im->con, &m0);
    }
  }
  PetscCall(PetscInfo(NULL, "trace: after point %d the stop rule fired; the lowest curvature there %.3e%s\n", (int)k, (double)rho, *on ? ", the branch goes on along it" : ""));
  if (*on) { /* along the mode, as from a saddle */
    PetscCall(VecCopy(w->sc.d, w->sc.t));
    w->ellk = o->ell_first, w->xprev2 = NULL, w->fresh = PETSC_TRUE, w->resumes++, w->eprobe = br->pt[k - 1].E, w->tries = 0;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode TraceDown(StepContext *points, StepContext *ends, Image *im, Vec saddle, Vec mode, PetscReal sign, const TraceOptions *o, TraceBranch *br)
{
  MPI_Comm    comm = points->em->grid->comm;
  PetscInt    k    = br->n;
  Walk        w;
  Multipliers m0;

  PetscFunctionBeginUser;
  ConstraintsMultipliersGet(&im->con, &m0);
  PetscCall(WalkStart(points->em, im, saddle, mode, sign, o, br, &w));
  for (;;) {
    Next       next = NEXT_POINT;
    TracePoint p, end;
    PetscBool  on = PETSC_FALSE;
    PetscCall(PetscSNPrintf(br->why, sizeof br->why, "-trace_points %d reached", (int)o->points));
    if (!w.fresh) w.eprobe = PETSC_MAX_REAL;
    while (k < o->points) {
      PetscCall(Attempt(points, im, o, k, br, &w, &next, &p));
      if (next == NEXT_HALVED) continue;
      if (next != NEXT_POINT) break;
      PetscCall(Advance(im, o, &p, br, &w));
      k++;
    }
    if (!k) ConstraintsMultipliersSet(&im->con, &m0);
    PetscCheck(k > 0, comm, PETSC_ERR_NOT_CONVERGED, "trace: no point found off the saddle (%s); a shorter -trace_ell?", br->why);
    PetscCheck(next != NEXT_POINT, comm, PETSC_ERR_NOT_CONVERGED, "trace: -trace_points %d reached at E %.10f, |g| %.3e, short of the minimum; the branch is kept: restart with a larger -trace_points", (int)o->points, (double)br->pt[k - 1].E, (double)w.gcur);
    if (next == NEXT_INSIDE && w.resumes < TRACE_RESUMES) {
      PetscCall(LowestModeDecides(points, ends, im, o, k, br, &w, &on, &end));
      if (on) continue;
    } else if (w.far_at == k) { /* the free Newton from here is known */
      PetscCall(VecCopy(w.farx, im->phi));
      end = w.far;
      ConstraintsMultipliersSet(&im->con, &w.far_mult);
    } else PetscCall(FreeMinimum(ends, im, w.xcur, w.gmax, o, w.sc.d, &end));
    PetscCall(TraceBranchAppend(br, im->phi, &end));
    break;
  }
  PetscCall(WalkDestroy(&w));
  PetscFunctionReturn(PETSC_SUCCESS);
}
