/* Checks of the string method's iteration (string_method.h) on the 2D Mueller-Brown potential,
 * whose minimum energy path from A to B crosses two saddles and an intermediate minimum: those
 * points (by Newton) and the path (by steepest descent from the saddles), found here without the
 * string code, are the reference. Then the upwind steps and the spline tangent on 41 and 81
 * images, explicit and under two stand-in preconditioners, at time steps the own steps cannot
 * take.
 * usage: test_string_method   (one rank) */
#include "path/string_method.h"
#include "mueller_brown.h"
#include "checks.h"

static CheckCount counts;
#define Check(...) CheckLine(&counts, __VA_ARGS__)

static const char     *point_name[NPOINTS]  = {"minimum A", "minimum B", "intermediate minimum", "saddle 1", "saddle 2"};
static PetscReal       point[NPOINTS][2], point_E[NPOINTS];

/* Newton on grad V = 0 from the published approximate locations; the Hessian's signature says
 * that each one found the kind of point it was meant to (a minimum, or a saddle of index 1). */
static PetscErrorCode StationaryPoints(void)
{
  PetscFunctionBeginUser;
  for (int p = 0; p < NPOINTS; p++) {
    PetscReal *x = point[p], g[2], H[3], V, det, gn = 0;
    PetscInt   it;
    x[0] = point_guess[p][0], x[1] = point_guess[p][1];
    /* until the step is round-off: |grad V| then stalls near 1e-13 (V ~ 100, |H| ~ 1000) */
    for (it = 1; it <= 20; it++) {
      PetscReal dx, dy;
      MuellerBrown(x, &V, g, H);
      det = H[0] * H[2] - H[1] * H[1];
      dx = (H[2] * g[0] - H[1] * g[1]) / det, dy = (H[0] * g[1] - H[1] * g[0]) / det;
      x[0] -= dx, x[1] -= dy;
      if (PetscAbsReal(dx) + PetscAbsReal(dy) < 1e-15) break;
    }
    MuellerBrown(x, &V, g, H);
    gn = PetscSqrtReal(g[0] * g[0] + g[1] * g[1]), det = H[0] * H[2] - H[1] * H[1], point_E[p] = V;
    PetscBool kind = p < SADDLE_1 ? (PetscBool)(det > 0 && H[0] > 0) : (PetscBool)(det < 0);
    Check((PetscBool)(gn < 1e-12 && kind), "Newton: %s at (%.12f, %.12f), V = %.10f, |grad V| = %.1e (need < 1e-12) after %d steps, det H = %.4g (%s)", point_name[p], (double)x[0], (double)x[1], (double)V, (double)gn, (int)it, (double)det, p < SADDLE_1 ? "a minimum" : "a saddle");
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* How the step is preconditioned, delta = -dt K^{-1} r (r: the gradient, its normal part, or the
 * climbing one), standing for the program's steps: */
typedef enum {
  K_NONE,       /* K = I: explicit Euler */
  K_DIAGONAL,   /* K = diag(1, 5): a fixed preconditioner whose own metric has another path */
  K_LINEARIZED, /* K = I + dt |H| (H's eigenvalues made positive): the linearized step */
} Precond;

/* The images, the time step and the preconditioner the step callback works on */
typedef struct {
  Vec      *phi;
  PetscReal dt;
  Precond   K;
} Walk;

/* y = K^{-1} v at x */
static void ApplyKinv(const Walk *w, const PetscReal *x, const PetscReal *v, PetscReal *y)
{
  PetscReal V, g[2], H[3], m, q, l[2], e[2], en, a[3], det;

  if (w->K == K_NONE) {
    y[0] = v[0], y[1] = v[1];
    return;
  }
  if (w->K == K_DIAGONAL) {
    y[0] = v[0], y[1] = v[1] / 5;
    return;
  }
  MuellerBrown(x, &V, g, H);
  m = 0.5 * (H[0] + H[2]), q = PetscSqrtReal(0.25 * PetscSqr(H[0] - H[2]) + H[1] * H[1]);
  l[0] = PetscAbsReal(m + q), l[1] = PetscAbsReal(m - q);
  e[0] = H[1], e[1] = m + q - H[0], en = PetscSqrtReal(e[0] * e[0] + e[1] * e[1]);
  if (en == 0) e[0] = H[0] >= H[2] ? 1 : 0, e[1] = H[0] >= H[2] ? 0 : 1; /* H diagonal already */
  else e[0] /= en, e[1] /= en;
  /* K = I + dt (l0 e e^T + l1 e' e'^T), e' = e turned by 90 degrees */
  a[0] = 1 + w->dt * (l[0] * e[0] * e[0] + l[1] * e[1] * e[1]);
  a[1] = w->dt * (l[0] - l[1]) * e[0] * e[1];
  a[2] = 1 + w->dt * (l[0] * e[1] * e[1] + l[1] * e[0] * e[0]);
  det  = a[0] * a[2] - a[1] * a[1];
  y[0] = (a[2] * v[0] - a[1] * v[1]) / det, y[1] = (a[0] * v[1] - a[1] * v[0]) / det;
}

/* One step of image i as the mode says, delta = -dt K^{-1} r; E and res (|r|, normal for an
 * interior image) of the state it started from. */
static PetscErrorCode Step(void *ctx, PetscInt i, StringMode mode, Vec tau, PetscReal *E, PetscReal *res)
{
  Walk              *w = (Walk *)ctx;
  PetscScalar       *x;
  const PetscScalar *t = NULL;
  PetscReal          g[2], d[2], gt = 0, p[2], y[2];

  PetscFunctionBeginUser;
  PetscCall(VecGetArray(w->phi[i], &x));
  p[0] = PetscRealPart(x[0]), p[1] = PetscRealPart(x[1]);
  MuellerBrown(p, E, g, NULL);
  *res = PetscSqrtReal(g[0] * g[0] + g[1] * g[1]);
  d[0] = g[0], d[1] = g[1];
  if (mode == STRING_NORMAL || mode == STRING_CLIMB) {
    PetscCall(VecGetArrayRead(tau, &t));
    gt = g[0] * t[0] + g[1] * t[1];
    /* normal: the gradient less its tangential part; climbing: that part reversed */
    PetscReal f = mode == STRING_NORMAL ? 1 : 2;
    d[0] -= f * gt * t[0], d[1] -= f * gt * t[1];
    PetscCall(VecRestoreArrayRead(tau, &t));
    if (mode == STRING_NORMAL) *res = PetscSqrtReal(d[0] * d[0] + d[1] * d[1]);
  }
  ApplyKinv(w, p, d, y);
  if (mode != STRING_MEASURE) x[0] -= w->dt * y[0], x[1] -= w->dt * y[1];
  PetscCall(VecRestoreArray(w->phi[i], &x));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Euclid(void *ctx, Vec a, Vec b, PetscReal *ab)
{
  PetscScalar d;

  PetscFunctionBeginUser;
  (void)ctx;
  PetscCall(VecDot(a, b, &d));
  *ab = PetscRealPart(d);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static const Metric euclid = {Euclid, NULL, PETSC_COMM_SELF, 2};

static PetscErrorCode SetImage(Vec v, PetscReal x, PetscReal y)
{
  PetscScalar *a;

  PetscFunctionBeginUser;
  PetscCall(VecGetArray(v, &a));
  a[0] = x, a[1] = y;
  PetscCall(VecRestoreArray(v, &a));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The images' coordinates, n x 2, for the geometry below */
static PetscErrorCode Coordinates(PetscInt n, Vec *phi, PetscReal (*xy)[2])
{
  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < n; i++) {
    const PetscScalar *a;
    PetscCall(VecGetArrayRead(phi[i], &a));
    xy[i][0] = a[0], xy[i][1] = a[1];
    PetscCall(VecRestoreArrayRead(phi[i], &a));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscReal Dist(const PetscReal *a, const PetscReal *b)
{
  return PetscSqrtReal((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]));
}

/* The distance from p to the polygon through the m points xy, and (if at) the arc length along
 * it of the polygon's point nearest p */
static PetscReal PolygonDistance(PetscInt m, PetscReal (*xy)[2], const PetscReal *p, PetscReal *at)
{
  PetscReal best = PETSC_MAX_REAL, s = 0;
  for (PetscInt i = 0; i + 1 < m; i++) {
    PetscReal e[2] = {xy[i + 1][0] - xy[i][0], xy[i + 1][1] - xy[i][1]}, q[2], len = Dist(xy[i], xy[i + 1]);
    PetscReal b    = ((p[0] - xy[i][0]) * e[0] + (p[1] - xy[i][1]) * e[1]) / (len * len);
    b              = PetscMin(PetscMax(b, 0), 1);
    q[0] = xy[i][0] + b * e[0], q[1] = xy[i][1] + b * e[1];
    if (Dist(p, q) < best) {
      best = Dist(p, q);
      if (at) *at = s + b * len;
    }
    s += len;
  }
  return best;
}

/* (max - min) / mean of the segments between images lo .. hi */
static PetscReal SegmentSpread(PetscInt lo, PetscInt hi, PetscReal (*xy)[2])
{
  PetscReal mn = PETSC_MAX_REAL, mx = 0, sum = 0;
  for (PetscInt i = lo; i < hi; i++) {
    PetscReal d = Dist(xy[i], xy[i + 1]);
    mn = PetscMin(mn, d), mx = PetscMax(mx, d), sum += d;
  }
  return (mx - mn) / (sum / (hi - lo));
}

/* max over the interior images of |grad V - (grad V . tau) tau|, tau along x_{i+1} - x_{i-1}:
 * recomputed here from the images, not read from the string's residuals */
static PetscReal NormalGradient(PetscInt n, PetscReal (*xy)[2])
{
  PetscReal worst = 0;
  for (PetscInt i = 1; i < n - 1; i++) {
    PetscReal t[2] = {xy[i + 1][0] - xy[i - 1][0], xy[i + 1][1] - xy[i - 1][1]}, tn = Dist(xy[i + 1], xy[i - 1]), g[2], V, gt;
    MuellerBrown(xy[i], &V, g, NULL);
    t[0] /= tn, t[1] /= tn, gt = g[0] * t[0] + g[1] * t[1];
    worst = PetscMax(worst, PetscSqrtReal(PetscSqr(g[0] - gt * t[0]) + PetscSqr(g[1] - gt * t[1])));
  }
  return worst;
}

static PetscReal GradientNorm(const PetscReal *x)
{
  PetscReal g[2], V;
  MuellerBrown(x, &V, g, NULL);
  return PetscSqrtReal(g[0] * g[0] + g[1] * g[1]);
}

/* The minimum energy path itself, as a reference for the images: steepest descent from each
 * saddle down both sides of its unstable direction, dx/ds = -grad V / |grad V| by RK4 in arc
 * length (ds = 1e-3: the polygon's sag, 1e-6, and RK4's error are far below the distances
 * measured), until V stops falling (within ds of a minimum), closed at the exact minima. A to
 * saddle 1 to the intermediate minimum to saddle 2 to B. */
#define MEP_DS  1e-3
#define MEP_MAX 4000
static PetscReal mep[MEP_MAX][2];
static PetscInt  nmep;

static void Slope(const PetscReal *x, PetscReal *k)
{
  PetscReal g[2], V, n;
  MuellerBrown(x, &V, g, NULL);
  n = PetscSqrtReal(g[0] * g[0] + g[1] * g[1]);
  k[0] = -g[0] / n, k[1] = -g[1] / n;
}

/* Appends the descent from saddle p towards minimum q (the side of the unstable direction that
 * reaches it), reversed if it is to run from q to p, then q or p as the last point. */
static PetscErrorCode Descend(int p, int q, PetscBool reversed)
{
  PetscReal g[2], H[3], V, lam, v[2], x[2], (*run)[2];
  PetscInt  m = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(MEP_MAX, &run));
  MuellerBrown(point[p], &V, g, H);
  lam  = 0.5 * (H[0] + H[2]) - PetscSqrtReal(0.25 * PetscSqr(H[0] - H[2]) + H[1] * H[1]);
  v[0] = H[1], v[1] = lam - H[0]; /* (H - lam) v = 0 */
  if (v[0] * (point[q][0] - point[p][0]) + v[1] * (point[q][1] - point[p][1]) < 0) v[0] = -v[0], v[1] = -v[1];
  x[0] = point[p][0] + MEP_DS * v[0] / PetscSqrtReal(v[0] * v[0] + v[1] * v[1]);
  x[1] = point[p][1] + MEP_DS * v[1] / PetscSqrtReal(v[0] * v[0] + v[1] * v[1]);
  run[m][0] = point[p][0], run[m][1] = point[p][1], m++;
  for (;;) {
    PetscReal k1[2], k2[2], k3[2], k4[2], y[2], xn[2], Vo, Vn;
    PetscCheck(m < MEP_MAX - 1 && nmep + m < MEP_MAX - 1, PETSC_COMM_SELF, PETSC_ERR_PLIB, "the descent from %s did not reach %s", point_name[p], point_name[q]);
    run[m][0] = x[0], run[m][1] = x[1], m++;
    Slope(x, k1);
    y[0] = x[0] + 0.5 * MEP_DS * k1[0], y[1] = x[1] + 0.5 * MEP_DS * k1[1], Slope(y, k2);
    y[0] = x[0] + 0.5 * MEP_DS * k2[0], y[1] = x[1] + 0.5 * MEP_DS * k2[1], Slope(y, k3);
    y[0] = x[0] + MEP_DS * k3[0], y[1] = x[1] + MEP_DS * k3[1], Slope(y, k4);
    for (int d = 0; d < 2; d++) xn[d] = x[d] + MEP_DS / 6 * (k1[d] + 2 * k2[d] + 2 * k3[d] + k4[d]);
    MuellerBrown(x, &Vo, g, NULL);
    MuellerBrown(xn, &Vn, g, NULL);
    if (Vn >= Vo) break;
    x[0] = xn[0], x[1] = xn[1];
  }
  run[m][0] = point[q][0], run[m][1] = point[q][1], m++;
  for (PetscInt i = 0; i < m; i++) {
    PetscInt j = reversed ? m - 1 - i : i;
    if (i == 0 && nmep > 0) continue; /* the point the previous run ended on */
    mep[nmep][0] = run[j][0], mep[nmep][1] = run[j][1], nmep++;
  }
  PetscCall(PetscFree(run));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TraceMEP(void)
{
  PetscFunctionBeginUser;
  nmep = 0;
  PetscCall(Descend(SADDLE_1, MIN_A, PETSC_TRUE));
  PetscCall(Descend(SADDLE_1, MIN_I, PETSC_FALSE));
  PetscCall(Descend(SADDLE_2, MIN_I, PETSC_TRUE));
  PetscCall(Descend(SADDLE_2, MIN_B, PETSC_FALSE));
  PetscFunctionReturn(PETSC_SUCCESS);
}

#define NIMAGES 21
/* The stiffest curvature on the path is 4068 at minimum A (Hessian eigenvalue), so explicit Euler
 * needs dt < 2/4068 = 4.9e-4 (5e-4 diverges at A's end). The normal step has a second limit that
 * falls with the spacing, measured: 21 images run to 4.5e-4, 41 to 3e-4 (2e-4 for cubic), 81 to
 * 5e-5 (3e-5 for cubic); beyond it the string wrinkles, and cubic can lock a fold in. Stepping
 * the interior with the whole gradient instead did not show it (41 to 161 images at 3e-4), so it
 * is the projection on the central tangent, which couples neighbours like a centred advection
 * term; StringMethod.upwind removes it (TestUpwindFine below). 3e-4 keeps a margin on both
 * limits at 21 images, for the own steps tested here. */
#define DT 3e-4
/* The stop test: largest residual (|grad V| at free ends and the climber, the normal part
 * elsewhere) and motion both below TOL; the ends are then within TOL / 410 (A's softest
 * curvature) of the minima. It takes 150-210 iterations (measured), MAXIT is a failure. */
#define TOL   1e-10
#define MAXIT 2000
/* The position a residual below TOL allows: TOL over the point's softest curvature, 410 at A,
 * 544 at B, 490 at saddle 1 (the climbing step turns its -751 into +751) */
#define POINT_TOL 2.5e-13
/* PathResample to this many images draws the path each interpolation represents: its chords are
 * 1/100 of the images' spacing, so their sag (1e-6 at most) is below every distance measured. */
#define DENSE 2001

typedef struct {
  PetscInt     n;
  Vec         *phi;
  Walk         w;
  StringMethod sm;
} String;

/* n images on the straight line from a to b, stepped at dt with the preconditioner K */
static PetscErrorCode StringSetUpWith(String *st, PetscInt n, PetscReal dt, Precond K, PathInterp interp, PetscBool fix_ends, const PetscReal *a, const PetscReal *b)
{
  Vec v;

  PetscFunctionBeginUser;
  st->n = n;
  PetscCall(VecCreateSeq(PETSC_COMM_SELF, 2, &v));
  PetscCall(VecDuplicateVecs(v, st->n, &st->phi));
  PetscCall(VecDestroy(&v));
  for (PetscInt i = 0; i < st->n; i++) {
    PetscReal u = (PetscReal)i / (st->n - 1);
    /* a + 1 (b - a) need not round to b: the last image is set to b itself */
    if (i == st->n - 1) PetscCall(SetImage(st->phi[i], b[0], b[1]));
    else PetscCall(SetImage(st->phi[i], a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])));
  }
  st->w.phi = st->phi, st->w.dt = dt, st->w.K = K;
  PetscCall(StringMethodCreate(st->n, st->phi, &euclid, interp, fix_ends, dt, Step, &st->w, MPI_COMM_SELF, 0, 1, &st->sm));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode StringSetUp(String *st, PathInterp interp, PetscBool fix_ends, const PetscReal *a, const PetscReal *b)
{
  PetscFunctionBeginUser;
  PetscCall(StringSetUpWith(st, NIMAGES, DT, K_NONE, interp, fix_ends, a, b));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode StringTearDown(String *st)
{
  PetscFunctionBeginUser;
  PetscCall(StringMethodDestroy(&st->sm));
  PetscCall(VecDestroyVecs(st->n, &st->phi));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Iterates to the stop test; a run that does not stop within MAXIT fails the Check. */
static PetscErrorCode Relax(String *st, const char *what, PetscInt *it)
{
  StringMethod  *sm = &st->sm;
  PetscLogDouble t0, t1;

  PetscFunctionBeginUser;
  PetscCall(PetscTime(&t0));
  for (*it = 0; *it < MAXIT;) {
    PetscCall(StringIterate(sm));
    ++*it;
    if (sm->res_max < TOL && sm->motion < TOL) break;
  }
  PetscCall(PetscTime(&t1));
  Check((PetscBool)(sm->res_max < TOL && sm->motion < TOL), "%s: stopped after %d iterations (%.1f ms): res_max %.1e, motion %.1e (need < %.0e both within %d)", what, (int)*it, 1e3 * (t1 - t0), (double)sm->res_max, (double)sm->motion, TOL, MAXIT);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The distance from p to the path through the images as interp draws it (the polygon for
 * linear, the spline for cubic) */
static PetscErrorCode PathDistance(String *st, PathInterp interp, const PetscReal *p, PetscReal *d)
{
  Vec *dense;
  PetscReal(*xy)[2], *s;

  PetscFunctionBeginUser;
  PetscCall(VecDuplicateVecs(st->phi[0], DENSE, &dense));
  PetscCall(PetscMalloc2(DENSE, &xy, st->n, &s));
  PetscCall(PathResample(&euclid, interp, st->n, st->phi, DENSE, dense, s));
  PetscCall(Coordinates(DENSE, dense, xy));
  *d = PolygonDistance(DENSE, xy, p, NULL);
  PetscCall(PetscFree2(xy, s));
  PetscCall(VecDestroyVecs(DENSE, &dense));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* What one interpolation's run leaves for the comparisons between runs */
typedef struct {
  PetscReal xy[NIMAGES][2]; /* the images at convergence, before climbing */
  PetscReal saddle_path;    /* saddle 1's distance to the path as the interpolation draws it */
} Result;

/* A string with free ends from near A to near B, to convergence: where its ends, images and
 * path lie, its energies, normal gradient and spacing; then the climbing image on saddle 1, the
 * higher of the two. */
static PetscErrorCode TestFreeEnds(PathInterp interp, Result *r)
{
  const char  *name = PathInterpNames[interp];
  /* off the minima by 0.07 and off the line between them, so the ends have to find them */
  PetscReal    a[2] = {point[MIN_A][0] + 0.05, point[MIN_A][1] - 0.05}, b[2] = {point[MIN_B][0] - 0.05, point[MIN_B][1] + 0.05};
  String       st;
  StringMethod *sm = &st.sm;
  PetscReal(*xy)[2] = r->xy, xc[NIMAGES][2], h, d[NPOINTS], at = 0, off = 0, gperp, dE_image, dE_spline, spread, left, right, dc, gc;
  char what[64];
  PetscInt n = NIMAGES, c, nearest, it;

  PetscFunctionBeginUser;
  PetscCall(StringSetUp(&st, interp, PETSC_FALSE, a, b));
  PetscCall(PetscSNPrintf(what, sizeof what, "%s, free ends", name));
  PetscCall(Relax(&st, what, &it));
  PetscCall(Coordinates(n, st.phi, xy));
  h = sm->length / (n - 1);
  d[MIN_A] = Dist(xy[0], point[MIN_A]), d[MIN_B] = Dist(xy[n - 1], point[MIN_B]);
  Check((PetscBool)(d[MIN_A] < POINT_TOL && d[MIN_B] < POINT_TOL), "%s: the ends on minima A and B to %.1e, %.1e (need < %.1e)", what, (double)d[MIN_A], (double)d[MIN_B], POINT_TOL);
  /* the images are off the minimum energy path by the central tangent's O(h^2) error (times
   * |grad V| over the normal curvature): 0.36 h^2 at most, at images 6 and 7 on the bend below
   * saddle 1 (41 images: 1.97e-3, 3.3 times closer) */
  for (PetscInt i = 0; i < n; i++) off = PetscMax(off, PolygonDistance(nmep, mep, xy[i], NULL));
  Check((PetscBool)(off < 7.5e-3), "%s: the images are within %.3e = %.3f h^2 of the minimum energy path traced from the saddles (need < 7.5e-3)", what, (double)off, (double)(off / (h * h)));
  /* and the polygon between them cuts the path's bends by the chords' sag besides */
  for (int p = MIN_I; p < NPOINTS; p++) d[p] = PolygonDistance(n, xy, point[p], p == SADDLE_1 ? &at : NULL);
  Check((PetscBool)(d[MIN_I] < 2e-3 && d[SADDLE_1] < 7.5e-3 && d[SADDLE_2] < 1.5e-4), "%s: the polygon passes the intermediate minimum at %.3e, saddle 1 at %.3e, saddle 2 at %.3e = %.3f, %.3f, %.4f h^2, h = %.4f (need < 2e-3, 7.5e-3, 1.5e-4)", what, (double)d[MIN_I], (double)d[SADDLE_1], (double)d[SADDLE_2], (double)(d[MIN_I] / (h * h)), (double)(d[SADDLE_1] / (h * h)), (double)(d[SADDLE_2] / (h * h)), (double)h);
  PetscCall(PathDistance(&st, interp, point[SADDLE_1], &r->saddle_path));
  /* the highest image is 0.045 from saddle 1 along the path, where V has fallen by about 0.7 */
  dE_image = point_E[SADDLE_1] - sm->E[sm->highest], dE_spline = PetscAbsReal(sm->E_saddle - point_E[SADDLE_1]);
  Check((PetscBool)(dE_image >= 0 && dE_image < 0.8), "%s: the highest image (%d) at V = %.6f, %.4f below saddle 1 (need 0 <= . < 0.8)", what, (int)sm->highest, (double)sm->E[sm->highest], (double)dE_image);
  Check((PetscBool)(dE_spline < 0.04 && dE_spline < dE_image), "%s: the spline's maximum E_saddle = %.6f is %.4f off saddle 1's V = %.6f (need < 0.04 and < the highest image's %.4f)", what, (double)sm->E_saddle, (double)dE_spline, (double)point_E[SADDLE_1], (double)dE_image);
  Check((PetscBool)(PetscAbsReal(sm->a_saddle - at / sm->length) < 5e-5), "%s: the spline's maximum at alpha = a_saddle = %.6f, saddle 1's nearest point on the polygon at %.6f (need within 5e-5)", what, (double)sm->a_saddle, (double)(at / sm->length));
  gperp  = NormalGradient(n, xy);
  spread = SegmentSpread(0, n - 1, xy);
  /* the residuals the stop test read are of the string before its last step: 2 TOL here */
  Check((PetscBool)(gperp < 2 * TOL), "%s: the normal gradient at the interior images, recomputed from them: max %.1e (need < %.0e)", what, (double)gperp, 2 * TOL);
  Check((PetscBool)(spread < 1e-13), "%s: equal arc length, segment spread (max - min)/mean = %.1e (need < 1e-13)", what, (double)spread);

  PetscCall(StringStartClimbing(sm));
  c = sm->climber;
  PetscCall(PetscSNPrintf(what, sizeof what, "%s, climbing", name));
  nearest = 0;
  for (PetscInt i = 1; i < n; i++)
    if (Dist(xy[i], point[SADDLE_1]) < Dist(xy[nearest], point[SADDLE_1])) nearest = i;
  Check((PetscBool)(c == sm->highest && c == nearest), "%s: the climber is image %d, the highest (%d), and the nearest saddle 1 (%d)", what, (int)c, (int)sm->highest, (int)nearest);
  PetscCall(Relax(&st, what, &it));
  PetscCall(Coordinates(n, st.phi, xc));
  dc = Dist(xc[c], point[SADDLE_1]), gc = GradientNorm(xc[c]);
  Check((PetscBool)(dc < POINT_TOL && sm->res[c] < TOL && gc < TOL), "%s: image %d on saddle 1 to %.1e (need < %.1e), its residual %.1e and |grad V| there %.1e (need < %.0e)", what, (int)c, (double)dc, POINT_TOL, (double)sm->res[c], (double)gc, TOL);
  /* V's round-off at -40.66 is 7e-15 */
  Check((PetscBool)(PetscAbsReal(sm->E_saddle - point_E[SADDLE_1]) < 1e-13), "%s: E_saddle = %.10f, saddle 1's V %.1e off (need < 1e-13)", what, (double)sm->E_saddle, (double)(sm->E_saddle - point_E[SADDLE_1]));
  Check((PetscBool)(PetscAbsReal(sm->a_saddle - sm->s[c] / sm->length) < 1e-12), "%s: a_saddle = %.6f, the climber's arc length fraction s_c / L = %.6f (need within 1e-12)", what, (double)sm->a_saddle, (double)(sm->s[c] / sm->length));
  left = SegmentSpread(0, c, xc), right = SegmentSpread(c, n - 1, xc);
  Check((PetscBool)(left < 1e-13 && right < 1e-13), "%s: equal arc length on either side of the climber, segment spread %.1e, %.1e (segments %.5f, %.5f; need < 1e-13)", what, (double)left, (double)right, (double)Dist(xc[0], xc[1]), (double)Dist(xc[n - 2], xc[n - 1]));
  PetscCall(StringTearDown(&st));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Ends pinned at the exact minima: never stepped (STRING_MEASURE) nor re-placed, and the same
 * path as the free ends found */
static PetscErrorCode TestPinnedEnds(PathInterp interp, const Result *free_ends)
{
  String    st;
  PetscReal xy[NIMAGES][2], gap = 0;
  PetscBool same = PETSC_TRUE;
  char      what[64];
  PetscInt  n = NIMAGES, it;

  PetscFunctionBeginUser;
  PetscCall(StringSetUp(&st, interp, PETSC_TRUE, point[MIN_A], point[MIN_B]));
  PetscCall(PetscSNPrintf(what, sizeof what, "%s, pinned ends", PathInterpNames[interp]));
  PetscCall(Relax(&st, what, &it));
  PetscCall(Coordinates(n, st.phi, xy));
  for (int k = 0; k < 2; k++) same = (PetscBool)(same && xy[0][k] == point[MIN_A][k] && xy[n - 1][k] == point[MIN_B][k]);
  Check(same, "%s: the ends are the minima bit for bit after %d iterations", what, (int)it);
  /* the free ends stopped within POINT_TOL of the minima, and the images between follow them */
  for (PetscInt i = 0; i < n; i++) gap = PetscMax(gap, Dist(xy[i], free_ends->xy[i]));
  Check((PetscBool)(gap < 1e-12), "%s: the images agree with the free ends' to %.1e (need < 1e-12)", what, (double)gap);
  PetscCall(StringTearDown(&st));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The upwind steps (StringMethod.upwind) on 81 images, at time steps where the images' own steps
 * wrinkle the string, and under preconditioners. The own steps' largest stable dt falls with the
 * spacing (measured with tools/bench_string_tangent.c: 4.9e-4 at 21 images, 3.2e-4 at 41, 5.3e-5
 * at 81, explicit or linearized); with the upwind steps it is the explicit limit 4.9e-4 at every
 * size, and the linearized step is not limited at all near the path. The fixed point must stay
 * the central tangent's: no normal gradient, recomputed from the images, and the same images as
 * the unpreconditioned string, however the steps are preconditioned. */
#define NFINE   81
#define DT_FINE 2e-4 /* 3.7 times the own steps' limit at 81 images */
#define NMID    41
/* the linearized step: 9 times the own steps' limit at 41 images. From the straight first path a
 * larger step jumps far in its first iterations (0.5 per iteration at 5e-3), and cubic then locks
 * in a fold there (two images swapped, motion 5e-14, res_max 4.4e-2) whatever the tangent; near
 * the path the upwind steps run to dt 30 (tools/bench_string_tangent.c -warm). */
#define DT_LIN 3e-3

/* A fixed number of iterations; the largest residual they leave */
static PetscErrorCode Iterate(String *st, PetscInt its, PetscReal *res)
{
  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < its; k++) PetscCall(StringIterate(&st->sm));
  *res = st->sm.res_max;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The checks of a converged string of n images that the fixed point is the central tangent's:
 * off the minimum energy path by at most off_tol, no normal gradient, equal chords. */
static void CheckFixedPoint(const char *what, PetscInt n, PetscReal (*xy)[2], PetscReal length, PetscReal off_tol)
{
  PetscReal off = 0, h = length / (n - 1), gperp = NormalGradient(n, xy), spread = SegmentSpread(0, n - 1, xy);

  for (PetscInt i = 0; i < n; i++) off = PetscMax(off, PolygonDistance(nmep, mep, xy[i], NULL));
  Check((PetscBool)(off < off_tol), "%s: the images are within %.3e = %.3f h^2 of the minimum energy path (need < %.1e)", what, (double)off, (double)(off / (h * h)), (double)off_tol);
  Check((PetscBool)(gperp < 2 * TOL), "%s: the normal gradient at the interior images, recomputed from them with the central tangent: max %.1e (need < %.0e)", what, (double)gperp, 2 * TOL);
  Check((PetscBool)(spread < 1e-13), "%s: equal arc length, segment spread %.1e (need < 1e-13)", what, (double)spread);
}

static PetscReal Gap(PetscInt n, PetscReal (*a)[2], PetscReal (*b)[2])
{
  PetscReal gap = 0;
  for (PetscInt i = 0; i < n; i++) gap = PetscMax(gap, Dist(a[i], b[i]));
  return gap;
}

/* Free ends from near A to near B, as TestFreeEnds; xy gets the converged images. */
static PetscErrorCode SetUpFree(String *st, PetscInt n, PetscReal dt, Precond K, PathInterp interp, PetscBool upwind, StringTangent tangent)
{
  PetscReal a[2] = {point[MIN_A][0] + 0.05, point[MIN_A][1] - 0.05}, b[2] = {point[MIN_B][0] - 0.05, point[MIN_B][1] + 0.05};

  PetscFunctionBeginUser;
  PetscCall(StringSetUpWith(st, n, dt, K, interp, PETSC_FALSE, a, b));
  st->sm.upwind = upwind, st->sm.tangent = tangent;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* 81 images at DT_FINE: the own steps stay wrinkled, the upwind steps converge to the central
 * tangent's fixed point, and climb to saddle 1. */
static PetscErrorCode TestUpwindFine(PathInterp interp, PetscReal (*xy)[2])
{
  const char  *name = PathInterpNames[interp];
  String       st;
  StringMethod *sm = &st.sm;
  PetscReal    res = 0, dc;
  PetscReal(*xc)[2];
  PetscInt     it, c;
  char         what[64];

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(NFINE, &xc));
  PetscCall(SetUpFree(&st, NFINE, DT_FINE, K_NONE, interp, PETSC_FALSE, STRING_TANGENT_CENTRAL));
  /* the wrinkles saturate: res_max stays near 100 (measured over 500 iterations) */
  PetscCall(Iterate(&st, 200, &res));
  Check((PetscBool)(res > 1), "%s, %d images, dt %.0e, own steps: still wrinkled after 200 iterations, res_max %.1e (need > 1)", name, NFINE, DT_FINE, (double)res);
  PetscCall(StringTearDown(&st));

  PetscCall(SetUpFree(&st, NFINE, DT_FINE, K_NONE, interp, PETSC_TRUE, STRING_TANGENT_CENTRAL));
  PetscCall(PetscSNPrintf(what, sizeof what, "%s, %d images, dt %.0e, upwind steps", name, NFINE, DT_FINE));
  PetscCall(Relax(&st, what, &it));
  Check((PetscBool)(it < 450), "%s: %d iterations (need < 450; 310-320 measured, about T / dt for the T = 0.06 the 21 images take)", what, (int)it);
  PetscCall(Coordinates(NFINE, st.phi, xy));
  /* 5.2e-4 measured: the central tangent's O(h^2), 3.8 times below 41 images' */
  CheckFixedPoint(what, NFINE, xy, sm->length, 6e-4);

  PetscCall(StringStartClimbing(sm));
  c = sm->climber;
  PetscCall(PetscSNPrintf(what, sizeof what, "%s, %d images, dt %.0e, upwind steps, climbing", name, NFINE, DT_FINE));
  PetscCall(Relax(&st, what, &it));
  PetscCall(Coordinates(NFINE, st.phi, xc));
  dc = Dist(xc[c], point[SADDLE_1]);
  Check((PetscBool)(dc < POINT_TOL && PetscAbsReal(sm->E_saddle - point_E[SADDLE_1]) < 1e-13), "%s: image %d on saddle 1 to %.1e (need < %.1e), E_saddle %.1e off (need < 1e-13)", what, (int)c, (double)dc, POINT_TOL, (double)(sm->E_saddle - point_E[SADDLE_1]));
  PetscCall(StringTearDown(&st));
  PetscCall(PetscFree(xc));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The spline tangent with upwind steps, 81 images, cubic: the same path discretized closer. Its
 * own normal gradient (along the spline's tangent) vanishes, the central one does not. */
static PetscErrorCode TestSplineTangent(PetscReal (*central)[2])
{
  String    st;
  PetscReal(*xy)[2], off = 0, off_c = 0, gperp = 0, *s;
  PetscScalar *W;
  PetscInt  it, n = NFINE;
  char      what[64];

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc3(n, &xy, n, &s, n * n, &W));
  PetscCall(SetUpFree(&st, n, DT_FINE, K_NONE, PATH_CUBIC, PETSC_TRUE, STRING_TANGENT_SPLINE));
  PetscCall(PetscSNPrintf(what, sizeof what, "cubic, %d images, dt %.0e, upwind steps, spline tangent", n, DT_FINE));
  PetscCall(Relax(&st, what, &it));
  PetscCall(Coordinates(n, st.phi, xy));
  PetscCall(PathArcLength(&euclid, n, st.phi, st.sm.tau, s));
  PetscCall(PathSplineSlopeWeights(n, s, W));
  for (PetscInt i = 1; i < n - 1; i++) {
    const PetscScalar *t;
    PetscReal          g[2], V, gt;
    PetscCall(PathSplineTangent(&euclid, n, st.phi, W + i * n, st.sm.tau));
    PetscCall(VecGetArrayRead(st.sm.tau, &t));
    MuellerBrown(xy[i], &V, g, NULL);
    gt    = g[0] * PetscRealPart(t[0]) + g[1] * PetscRealPart(t[1]);
    gperp = PetscMax(gperp, PetscSqrtReal(PetscSqr(g[0] - gt * PetscRealPart(t[0])) + PetscSqr(g[1] - gt * PetscRealPart(t[1]))));
    PetscCall(VecRestoreArrayRead(st.sm.tau, &t));
  }
  for (PetscInt i = 0; i < n; i++) off = PetscMax(off, PolygonDistance(nmep, mep, xy[i], NULL)), off_c = PetscMax(off_c, PolygonDistance(nmep, mep, central[i], NULL));
  Check((PetscBool)(gperp < 2 * TOL), "%s: the normal gradient along the spline's tangent, recomputed from the images: max %.1e (need < %.0e)", what, (double)gperp, 2 * TOL);
  /* 1.23e-5 measured, 42 times closer than the central tangent's 5.2e-4 (21 images: 3.3 times, 41: 5.8) */
  Check((PetscBool)(off < 2e-5 && off < off_c / 20), "%s: the images are within %.2e of the minimum energy path, %.0f times closer than with the central tangent (%.2e; need < 2e-5 and 20 times closer)", what, (double)off, (double)(off_c / off), (double)off_c);
  PetscCall(StringTearDown(&st));
  PetscCall(PetscFree3(xy, s, W));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* 41 images under preconditioners, with upwind steps: a fixed K = diag(1, 5), whose own steepest
 * descent path lies up to 0.12 from the L2 one (a string stepped with the whole preconditioned
 * gradient stops 0.10 from the L2 path and 0.014 from K's, measured), and the linearized step at
 * DT_LIN, where the own steps wrinkle. Both converge to the unpreconditioned string's images. */
static PetscErrorCode TestPreconditioned(void)
{
  String    st;
  PetscReal(*ref)[2], (*xy)[2], res = 0;
  PetscInt  it, n = NMID;
  char      what[80];

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc2(n, &ref, n, &xy));
  PetscCall(SetUpFree(&st, n, 3e-4, K_NONE, PATH_LINEAR, PETSC_TRUE, STRING_TANGENT_CENTRAL));
  PetscCall(PetscSNPrintf(what, sizeof what, "linear, %d images, dt 3e-4, upwind steps", n));
  PetscCall(Relax(&st, what, &it));
  PetscCall(Coordinates(n, st.phi, ref));
  /* 1.97e-3 measured */
  CheckFixedPoint(what, n, ref, st.sm.length, 2.2e-3);
  PetscCall(StringTearDown(&st));

  PetscCall(SetUpFree(&st, n, 6e-4, K_DIAGONAL, PATH_LINEAR, PETSC_TRUE, STRING_TANGENT_CENTRAL));
  PetscCall(PetscSNPrintf(what, sizeof what, "linear, %d images, K = diag(1, 5), dt 6e-4, upwind steps", n));
  PetscCall(Relax(&st, what, &it));
  PetscCall(Coordinates(n, st.phi, xy));
  Check((PetscBool)(Gap(n, xy, ref) < 1e-12 && NormalGradient(n, xy) < 2 * TOL), "%s: the unpreconditioned images to %.1e (need < 1e-12), normal gradient %.1e (need < %.0e)", what, (double)Gap(n, xy, ref), (double)NormalGradient(n, xy), 2 * TOL);
  PetscCall(StringTearDown(&st));

  for (int k = PATH_LINEAR; k <= PATH_CUBIC; k++) {
    const char *name = PathInterpNames[k];
    PetscCall(SetUpFree(&st, n, DT_LIN, K_LINEARIZED, (PathInterp)k, PETSC_FALSE, STRING_TANGENT_CENTRAL));
    PetscCall(Iterate(&st, 200, &res));
    Check((PetscBool)(res > 1), "%s, %d images, K = I + dt |H|, dt %.0e, own steps: still wrinkled after 200 iterations, res_max %.1e (need > 1)", name, n, DT_LIN, (double)res);
    PetscCall(StringTearDown(&st));
    PetscCall(SetUpFree(&st, n, DT_LIN, K_LINEARIZED, (PathInterp)k, PETSC_TRUE, STRING_TANGENT_CENTRAL));
    PetscCall(PetscSNPrintf(what, sizeof what, "%s, %d images, K = I + dt |H|, dt %.0e, upwind steps", name, n, DT_LIN));
    PetscCall(Relax(&st, what, &it));
    PetscCall(Coordinates(n, st.phi, xy));
    /* 66 and 63 iterations measured, where the explicit steps at 3e-4 take 226 */
    Check((PetscBool)(Gap(n, xy, ref) < 1e-12 && it < 100), "%s: the unpreconditioned images to %.1e (need < 1e-12) in %d iterations (need < 100)", what, (double)Gap(n, xy, ref), (int)it);
    PetscCall(StringTearDown(&st));
  }
  PetscCall(PetscFree2(ref, xy));
  PetscFunctionReturn(PETSC_SUCCESS);
}

int main(int argc, char **argv)
{
  Result         r[2];
  PetscReal      gap = 0;
  static PetscReal fine[2][NFINE][2];
  PetscLogDouble t0, t1;

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(PetscTime(&t0));
  PetscCall(StationaryPoints());
  PetscCall(TraceMEP());
  for (int k = PATH_LINEAR; k <= PATH_CUBIC; k++) {
    PetscCall(TestFreeEnds((PathInterp)k, &r[k]));
    PetscCall(TestPinnedEnds((PathInterp)k, &r[k]));
  }
  /* The normal step's fixed point (equal chords, no normal gradient) does not depend on the
   * interpolation: only the path drawn between the images does. */
  for (PetscInt i = 0; i < NIMAGES; i++) gap = PetscMax(gap, Dist(r[PATH_LINEAR].xy[i], r[PATH_CUBIC].xy[i]));
  Check((PetscBool)(gap < 1e-12), "linear and cubic: the same images at convergence, to %.1e (need < 1e-12)", (double)gap);
  /* the spline removes the chords' sag, not the images' own distance from the minimum energy
   * path (6.4e-3 and 6.2e-4 at the images either side of saddle 1) */
  Check((PetscBool)(r[PATH_CUBIC].saddle_path < 0.6 * r[PATH_LINEAR].saddle_path), "saddle 1's distance to the path drawn: cubic spline %.2e, linear polygon %.2e, ratio %.3f (need < 0.6)", (double)r[PATH_CUBIC].saddle_path, (double)r[PATH_LINEAR].saddle_path, (double)(r[PATH_CUBIC].saddle_path / r[PATH_LINEAR].saddle_path));
  for (int k = PATH_LINEAR; k <= PATH_CUBIC; k++) PetscCall(TestUpwindFine((PathInterp)k, fine[k]));
  Check((PetscBool)(Gap(NFINE, fine[PATH_LINEAR], fine[PATH_CUBIC]) < 1e-12), "%d images, upwind steps, linear and cubic: the same images at convergence, to %.1e (need < 1e-12)", NFINE, (double)Gap(NFINE, fine[PATH_LINEAR], fine[PATH_CUBIC]));
  PetscCall(TestSplineTangent(fine[PATH_CUBIC]));
  PetscCall(TestPreconditioned());
  PetscCall(PetscTime(&t1));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "all in %.2f s\n", t1 - t0));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%d passed, %d failed\n", counts.passed, counts.failed));
  PetscCall(PetscFinalize());
  return counts.failed ? 1 : 0;
}
