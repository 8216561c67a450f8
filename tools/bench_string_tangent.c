/* Measures tangent and step variants of the string method's normal step on the Mueller-Brown
 * potential (the figures in include/path/string_method.h): the largest stable time step, the
 * iterations to converge there and a margin below, the converged images' distance from the
 * minimum energy path (traced from the saddles as in tests/test_string_method.c) and their normal
 * gradient along the central tangent, and the climbing image's saddle error at the largest step
 * it converges with. The iteration of src/path/string_method.c on one group is restated here so that
 * the variants need no hooks in the library (the re-placement is the library's); -lib runs the
 * library's StringIterate instead (-tangent central|spline, -update none|sweep), on every rank
 * one group (mpiexec -n 2: the same images bit for bit).
 *   -n 21 -interp linear|cubic -dt 3e-4 | -scan [-hi 4.9e-4 -lo 1e-6 -factor 1.25] -climb 1
 *   -tangent central|upwind|spline|smooth|upwind2|mix [-beta b]: the central difference, the
 *      Henkelman-Jonsson upwind tangent (energies of the previous iteration; -lagE 0: current),
 *      the cubic spline's, the central ones smoothed 1-2-1, the one-sided second-order one
 *      uphill, (1 - b) central + b upwind
 *   -update none|upwind [-beta b]|supg [-beta b]|blend [-wup a -wdown b]|sweep [-sf f]|full|
 *      addback [-c one|tangent|normal]: own steps; (1 - b) d_i + b d_uphill; d_i + b/2 (d_up -
 *      d_down); three-point blends; the implicit upwind sweep (string_method.h, f scales sigma);
 *      the whole gradient; the normal step plus -dt c (g.tau) tau
 *   -K identity|diag [-k1 1 -k2 5]|implicit: delta = -dt K^{-1} r with K = I, diag(k1, k2), or
 *      I + dt |H| (the linearized step's stand-in); with diag, K's own path is traced too
 *   -warm: start near the path (relaxed at an explicit 2e-4 with the sweep, each interior image
 *      then moved by up to -pert 1e-2) instead of the straight line
 *   -strip, -kproj: the normal images' steps without their part along tau, or kept normal to tau
 *      by a multiplier on tau inside the K solve; -v 1|2: iterations, failures, sigma's estimate
 */
#include "path/string_method.h"
#include "../tests/mueller_brown.h"

static PetscReal       point[NPOINTS][2], point_E[NPOINTS];

static void StationaryPoints(void)
{
  for (int p = 0; p < NPOINTS; p++) {
    PetscReal *x = point[p], g[2], H[3], V;
    x[0] = point_guess[p][0], x[1] = point_guess[p][1];
    for (int it = 0; it < 30; it++) {
      PetscReal det, dx, dy;
      MuellerBrown(x, &V, g, H);
      det = H[0] * H[2] - H[1] * H[1];
      dx = (H[2] * g[0] - H[1] * g[1]) / det, dy = (H[0] * g[1] - H[1] * g[0]) / det;
      x[0] -= dx, x[1] -= dy;
      if (PetscAbsReal(dx) + PetscAbsReal(dy) < 1e-15) break;
    }
    MuellerBrown(x, &point_E[p], g, NULL);
  }
}

static PetscReal Dist(const PetscReal *a, const PetscReal *b)
{
  return PetscSqrtReal((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]));
}

static void Unit(PetscReal *t)
{
  PetscReal n = PetscSqrtReal(t[0] * t[0] + t[1] * t[1]);
  t[0] /= n, t[1] /= n;
}

static PetscReal PolygonDistance(PetscInt m, PetscReal (*xy)[2], const PetscReal *p)
{
  PetscReal best = PETSC_MAX_REAL;
  for (PetscInt i = 0; i + 1 < m; i++) {
    PetscReal e[2] = {xy[i + 1][0] - xy[i][0], xy[i + 1][1] - xy[i][1]}, q[2], len = Dist(xy[i], xy[i + 1]);
    PetscReal b    = ((p[0] - xy[i][0]) * e[0] + (p[1] - xy[i][1]) * e[1]) / (len * len);
    b              = PetscMin(PetscMax(b, 0), 1);
    q[0] = xy[i][0] + b * e[0], q[1] = xy[i][1] + b * e[1];
    best = PetscMin(best, Dist(p, q));
  }
  return best;
}

/* the minimum energy path by steepest descent from the saddles (as in the test) */
#define MEP_DS  1e-3
#define MEP_MAX 4000
static PetscReal mep[MEP_MAX][2], kmep[MEP_MAX][2], (*cur)[2] = mep;
static PetscInt  nmep, nkmep, *ncur = &nmep;
static PetscReal mk[2] = {1, 1}; /* the metric the path is steepest in: diag(mk) */

static void Slope(const PetscReal *x, PetscReal *k)
{
  PetscReal g[2], V, n;
  MuellerBrown(x, &V, g, NULL);
  g[0] /= mk[0], g[1] /= mk[1];
  n = PetscSqrtReal(g[0] * g[0] + g[1] * g[1]);
  k[0] = -g[0] / n, k[1] = -g[1] / n;
}

/* the descent from x until V stops falling: m points into run */
static PetscInt DescendFrom(const PetscReal *x0, PetscReal (*run)[2], PetscInt m)
{
  PetscReal x[2] = {x0[0], x0[1]}, g[2];
  for (;;) {
    PetscReal k1[2], k2[2], k3[2], k4[2], y[2], xn[2], Vo, Vn;
    if (m >= MEP_MAX - 2) break;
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
  return m;
}

/* from saddle p down the side of its unstable direction (of K^{-1} H) that ends nearest q */
static void Descend(int p, int q, PetscBool reversed)
{
  static PetscReal run[MEP_MAX][2], alt[MEP_MAX][2];
  PetscReal        g[2], H[3], V, lam, v[2], x[2];
  PetscInt         m, ma;

  MuellerBrown(point[p], &V, g, H);
  {
    PetscReal A00 = H[0] / mk[0], A01 = H[1] / mk[0], A10 = H[1] / mk[1], A11 = H[2] / mk[1], tr = A00 + A11, det = A00 * A11 - A01 * A10;
    lam  = 0.5 * tr - PetscSqrtReal(0.25 * tr * tr - det);
    v[0] = A01, v[1] = lam - A00;
    Unit(v);
  }
  run[0][0] = alt[0][0] = point[p][0], run[0][1] = alt[0][1] = point[p][1];
  x[0] = point[p][0] + MEP_DS * v[0], x[1] = point[p][1] + MEP_DS * v[1];
  m    = DescendFrom(x, run, 1);
  x[0] = point[p][0] - MEP_DS * v[0], x[1] = point[p][1] - MEP_DS * v[1];
  ma   = DescendFrom(x, alt, 1);
  if (Dist(alt[ma - 1], point[q]) < Dist(run[m - 1], point[q])) {
    for (PetscInt i = 0; i < ma; i++) run[i][0] = alt[i][0], run[i][1] = alt[i][1];
    m = ma;
  }
  run[m][0] = point[q][0], run[m][1] = point[q][1], m++;
  for (PetscInt i = 0; i < m; i++) {
    PetscInt j = reversed ? m - 1 - i : i;
    if (i == 0 && *ncur > 0) continue;
    cur[*ncur][0] = run[j][0], cur[*ncur][1] = run[j][1], (*ncur)++;
  }
}

static void TraceMEP(void)
{
  *ncur = 0;
  Descend(SADDLE_1, MIN_A, PETSC_TRUE);
  Descend(SADDLE_1, MIN_I, PETSC_FALSE);
  Descend(SADDLE_2, MIN_I, PETSC_TRUE);
  Descend(SADDLE_2, MIN_B, PETSC_FALSE);
}

/* ---------------------------------------------------------------- variants */
typedef enum { T_CENTRAL, T_UPWIND, T_SPLINE, T_SMOOTH, T_UPWIND2, T_MIX } Tangent;
static const char *const tangent_names[] = {"central", "upwind", "spline", "smooth", "upwind2", "mix", NULL};
/* none: the images take their own steps; upwind: each interior image on a monotone stretch takes
 * (1 - beta) of its own step and beta of its uphill neighbour's; addback: the tangential part
 * -dt c (g.tau) tau added to the normal step */
typedef enum { U_NONE, U_UPWIND, U_ADDBACK, U_FULL, U_SUPG, U_BLEND, U_SWEEP } Update;
static const char *const update_names[] = {"none", "upwind", "addback", "full", "supg", "blend", "sweep", NULL};
/* identity; diag: K = diag(k1, k2) fixed; implicit: K = I + dt |H| (a linearized step) */
typedef enum { K_IDENTITY, K_DIAG, K_IMPLICIT } Prec;
static const char *const prec_names[] = {"identity", "diag", "implicit", NULL};
/* addback's c: 1, tau.K^{-1}tau, or n.K^{-1}n */
typedef enum { C_ONE, C_TANGENT, C_NORMAL } AddC;
static const char *const addc_names[] = {"one", "tangent", "normal", NULL};

typedef struct {
  PetscInt   n;
  PathInterp interp;
  Tangent    tangent;
  Update     update;
  Prec       prec;
  AddC       addc;
  PetscReal  beta, k1, k2, dt;
  PetscReal  wup, wdown; /* blend: D_i = (1 - wup - wdown) d_i + wup d_up + wdown d_down */
  PetscReal  sf;         /* sweep: sigma = sf * mobility * |dE/ds| / ds */
  PetscBool  mob_full;   /* the mobility from the whole displacement, not its normal part */
  PetscBool  strip;      /* the normal images' steps without their tangential part */
  PetscBool  kproj;      /* the normal images' steps K-projected normal to the tangent */
  PetscBool  lagE; /* tangent from the energies of the previous iteration, as string_method.c has */
  PetscBool  blend_any; /* the blend may take an end's or the climber's step, not only a normal image's */
  PetscBool  blend_lag; /* the blend's uphill side from the previous iteration's energies */
  PetscInt   maxit;
} Config;

typedef struct {
  PetscBool converged;
  PetscInt  it, it_climb;
  PetscReal res_max, motion;
  PetscReal off_mep;  /* largest image distance from the traced MEP */
  PetscReal off_kmep; /* from the K-metric path */
  PetscReal gperp;    /* largest |g - (g.tau) tau| with the central tangent, recomputed */
  PetscReal saddle;   /* climbing image distance from saddle 1 */
  PetscReal dE;       /* climbing E - saddle 1's */
  PetscBool climb_ok;
  PetscReal xy[256][2];
} Outcome;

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


/* derivative at the knots of the not-a-knot cubic spline through x against the chord length */
static void SplineTangents(PetscInt n, PetscReal (*x)[2], PetscReal (*t)[2])
{
  PetscReal h[256], a[256], b[256], c[256], r[256][2];
  for (PetscInt i = 0; i + 1 < n; i++) h[i] = Dist(x[i], x[i + 1]);
  for (int d = 0; d < 2; d++) {
    PetscReal del[256];
    for (PetscInt i = 0; i + 1 < n; i++) del[i] = (x[i + 1][d] - x[i][d]) / h[i];
    a[0] = 0, b[0] = h[1], c[0] = h[0] + h[1];
    r[0][d] = ((h[0] + 2 * c[0]) * h[1] * del[0] + h[0] * h[0] * del[1]) / c[0];
    for (PetscInt i = 1; i < n - 1; i++) {
      a[i] = h[i], b[i] = 2 * (h[i - 1] + h[i]), c[i] = h[i - 1];
      r[i][d] = 3 * (h[i] * del[i - 1] + h[i - 1] * del[i]);
    }
    PetscReal s = h[n - 3] + h[n - 2];
    a[n - 1] = s, b[n - 1] = h[n - 3], c[n - 1] = 0;
    r[n - 1][d] = (h[n - 2] * h[n - 2] * del[n - 3] + (2 * s + h[n - 2]) * h[n - 3] * del[n - 2]) / s;
  }
  /* Thomas on rows (a: sub, b: diag, c: super) */
  PetscReal cp[256], dp[256][2];
  cp[0] = c[0] / b[0], dp[0][0] = r[0][0] / b[0], dp[0][1] = r[0][1] / b[0];
  for (PetscInt i = 1; i < n; i++) {
    PetscReal m = b[i] - a[i] * cp[i - 1];
    cp[i]       = c[i] / m;
    for (int d = 0; d < 2; d++) dp[i][d] = (r[i][d] - a[i] * dp[i - 1][d]) / m;
  }
  for (int d = 0; d < 2; d++) t[n - 1][d] = dp[n - 1][d];
  for (PetscInt i = n - 2; i >= 0; i--)
    for (int d = 0; d < 2; d++) t[i][d] = dp[i][d] - cp[i] * t[i + 1][d];
  for (PetscInt i = 0; i < n; i++) Unit(t[i]);
}

/* up = +1 if E rises monotonically through i towards i + 1, -1 towards i - 1, 0 at an extremum */
static int Uphill(const PetscReal *E, PetscInt i)
{
  if (E[i + 1] > E[i] && E[i] > E[i - 1]) return 1;
  if (E[i + 1] < E[i] && E[i] < E[i - 1]) return -1;
  return 0;
}

static void Tangents(const Config *cf, PetscReal (*x)[2], const PetscReal *E, PetscReal (*t)[2])
{
  PetscInt n = cf->n;
  if (cf->tangent == T_SPLINE) {
    SplineTangents(n, x, t);
    return;
  }
  for (PetscInt i = 1; i < n - 1; i++) {
    PetscReal tp[2] = {x[i + 1][0] - x[i][0], x[i + 1][1] - x[i][1]}, tm[2] = {x[i][0] - x[i - 1][0], x[i][1] - x[i - 1][1]};
    int       up    = Uphill(E, i);
    t[i][0] = tp[0] + tm[0], t[i][1] = tp[1] + tm[1];
    switch (cf->tangent) {
    case T_UPWIND:
      if (up > 0) t[i][0] = tp[0], t[i][1] = tp[1];
      else if (up < 0) t[i][0] = tm[0], t[i][1] = tm[1];
      else {
        PetscReal dp = PetscAbsReal(E[i + 1] - E[i]), dm = PetscAbsReal(E[i - 1] - E[i]), dmax = PetscMax(dp, dm), dmin = PetscMin(dp, dm);
        PetscReal wp = E[i + 1] > E[i - 1] ? dmax : dmin, wm = E[i + 1] > E[i - 1] ? dmin : dmax;
        Unit(tp), Unit(tm);
        t[i][0] = wp * tp[0] + wm * tm[0], t[i][1] = wp * tp[1] + wm * tm[1];
        if (wp + wm == 0) t[i][0] = tp[0] + tm[0], t[i][1] = tp[1] + tm[1];
      }
      break;
    case T_UPWIND2:
      if (up > 0 && i + 2 <= n - 1)
        for (int d = 0; d < 2; d++) t[i][d] = -3 * x[i][d] + 4 * x[i + 1][d] - x[i + 2][d];
      else if (up < 0 && i - 2 >= 0)
        for (int d = 0; d < 2; d++) t[i][d] = 3 * x[i][d] - 4 * x[i - 1][d] + x[i - 2][d];
      break;
    case T_MIX:
      if (up != 0)
        for (int d = 0; d < 2; d++) t[i][d] = (1 - cf->beta) * 0.5 * (tp[d] + tm[d]) + cf->beta * (up > 0 ? tp[d] : tm[d]);
      break;
    default:
      break;
    }
    Unit(t[i]);
  }
  if (cf->tangent == T_SMOOTH) {
    PetscReal s[256][2];
    for (PetscInt i = 1; i < n - 1; i++)
      for (int d = 0; d < 2; d++) s[i][d] = 2 * t[i][d] + (i > 1 ? t[i - 1][d] : t[i][d]) + (i < n - 2 ? t[i + 1][d] : t[i][d]);
    for (PetscInt i = 1; i < n - 1; i++) t[i][0] = s[i][0], t[i][1] = s[i][1], Unit(t[i]);
  }
}

/* y = K^{-1} v at x; |H|: the Hessian with its eigenvalues' signs dropped */
static void ApplyKinv(const Config *cf, const PetscReal *x, const PetscReal *v, PetscReal *y)
{
  if (cf->prec == K_IDENTITY) y[0] = v[0], y[1] = v[1];
  else if (cf->prec == K_DIAG) y[0] = v[0] / cf->k1, y[1] = v[1] / cf->k2;
  else {
    PetscReal V, g[2], H[3], m, q, l1, l2, e1[2], K[3], det;
    MuellerBrown(x, &V, g, H);
    m = 0.5 * (H[0] + H[2]), q = PetscSqrtReal(0.25 * PetscSqr(H[0] - H[2]) + H[1] * H[1]);
    l1 = m + q, l2 = m - q;
    e1[0] = H[1], e1[1] = l1 - H[0];
    if (PetscAbsReal(e1[0]) + PetscAbsReal(e1[1]) < 1e-300) e1[0] = 1, e1[1] = 0;
    Unit(e1);
    /* |H| = |l1| e1 e1^T + |l2| e2 e2^T */
    PetscReal a1 = PetscAbsReal(l1), a2 = PetscAbsReal(l2);
    K[0] = 1 + cf->dt * (a1 * e1[0] * e1[0] + a2 * e1[1] * e1[1]);
    K[1] = cf->dt * (a1 - a2) * e1[0] * e1[1];
    K[2] = 1 + cf->dt * (a1 * e1[1] * e1[1] + a2 * e1[0] * e1[0]);
    det  = K[0] * K[2] - K[1] * K[1];
    y[0] = (K[2] * v[0] - K[1] * v[1]) / det, y[1] = (K[0] * v[1] - K[1] * v[0]) / det;
  }
}

typedef struct {
  Vec      *phi, *work;
  PetscReal s[256];
} Strand;

static PetscErrorCode Reparam(Strand *G, const Config *cf, PetscInt climber, PetscReal (*x)[2])
{
  PetscInt n = cf->n;
  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < n; i++) {
    PetscScalar *a;
    PetscCall(VecGetArray(G->phi[i], &a));
    a[0] = x[i][0], a[1] = x[i][1];
    PetscCall(VecRestoreArray(G->phi[i], &a));
  }
  if (climber < 0) PetscCall(PathReparametrize(&euclid, cf->interp, n, G->phi, G->work, G->s));
  else {
    PetscCall(PathReparametrize(&euclid, cf->interp, climber + 1, G->phi, G->work, G->s));
    PetscCall(PathReparametrize(&euclid, cf->interp, n - climber, G->phi + climber, G->work, G->s));
  }
  for (PetscInt i = 0; i < n; i++) {
    const PetscScalar *a;
    PetscCall(VecGetArrayRead(G->phi[i], &a));
    x[i][0] = a[0], x[i][1] = a[1];
    PetscCall(VecRestoreArrayRead(G->phi[i], &a));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

#define TOL 1e-10
static PetscInt  verbose = 0;
static PetscBool warm = PETSC_FALSE, lib = PETSC_FALSE;
static PetscReal pert = 1e-2;

/* Iterates the string x to the stop test (or failure); E holds the energies of the last
 * iteration (for a lagged tangent). Returns converged. */
static PetscErrorCode Relax(Strand *G, const Config *cf, PetscInt climber, PetscReal (*x)[2], PetscReal *E, PetscInt *its, PetscBool *ok, PetscReal *res_max_out, PetscReal *motion_out)
{
  PetscInt  n = cf->n;
  PetscReal t[256][2], d[256][2], xn[256][2], Ecur[256], g[256][2], gt[256], resi[256], res_max = 0, motion = 0;
  PetscInt  stall = 0;

  PetscFunctionBeginUser;
  *ok = PETSC_FALSE;
  for (*its = 0; *its < cf->maxit;) {
    PetscReal L = 0, dmax = 0;
    for (PetscInt i = 0; i < n; i++) MuellerBrown(x[i], &Ecur[i], g[i], NULL);
    Tangents(cf, x, cf->lagE ? E : Ecur, t);
    res_max = 0;
    for (PetscInt i = 0; i < n; i++) {
      PetscReal r[2] = {g[i][0], g[i][1]}, y[2], res;
      gt[i] = 0;
      if (i > 0 && i < n - 1) {
        PetscReal f = i == climber ? 2 : 1;
        gt[i]       = g[i][0] * t[i][0] + g[i][1] * t[i][1];
        if (cf->update == U_FULL && i != climber) f = 0;
        r[0] -= f * gt[i] * t[i][0], r[1] -= f * gt[i] * t[i][1];
      }
      if (i > 0 && i < n - 1 && i != climber) {
        PetscReal rn[2] = {g[i][0] - gt[i] * t[i][0], g[i][1] - gt[i] * t[i][1]};
        res             = PetscSqrtReal(rn[0] * rn[0] + rn[1] * rn[1]);
      } else res = PetscSqrtReal(g[i][0] * g[i][0] + g[i][1] * g[i][1]);
      res_max = PetscMax(res_max, res), resi[i] = res;
      ApplyKinv(cf, x[i], r, y);
      /* kproj: the step kept normal to tau by a multiplier on tau in the preconditioned solve */
      if (cf->kproj && i > 0 && i < n - 1 && i != climber) {
        PetscReal T[2], a = y[0] * t[i][0] + y[1] * t[i][1], tt;
        ApplyKinv(cf, x[i], t[i], T);
        tt = T[0] * t[i][0] + T[1] * t[i][1];
        y[0] -= a / tt * T[0], y[1] -= a / tt * T[1];
      }
      d[i][0] = -cf->dt * y[0], d[i][1] = -cf->dt * y[1];
      if (cf->update == U_ADDBACK && i > 0 && i < n - 1 && i != climber) {
        PetscReal c = 1, kt[2], nn[2] = {-t[i][1], t[i][0]};
        if (cf->addc == C_TANGENT) ApplyKinv(cf, x[i], t[i], kt), c = kt[0] * t[i][0] + kt[1] * t[i][1];
        if (cf->addc == C_NORMAL) ApplyKinv(cf, x[i], nn, kt), c = kt[0] * nn[0] + kt[1] * nn[1];
        d[i][0] -= cf->dt * c * gt[i] * t[i][0], d[i][1] -= cf->dt * c * gt[i] * t[i][1];
      }
    }
    /* strip: the normal images' steps lose their part along the tangent they were given */
    if (cf->strip)
      for (PetscInt i = 1; i < n - 1; i++)
        if (i != climber) {
          PetscReal a = d[i][0] * t[i][0] + d[i][1] * t[i][1];
          d[i][0] -= a * t[i][0], d[i][1] -= a * t[i][1];
        }
    for (PetscInt i = 0; i < n; i++) xn[i][0] = x[i][0] + d[i][0], xn[i][1] = x[i][1] + d[i][1];
    if (cf->update == U_UPWIND)
      for (PetscInt i = 1; i < n - 1; i++) {
        int up = i == climber ? 0 : Uphill(cf->blend_lag ? E : Ecur, i);
        if (up && !cf->blend_any && (i + up == 0 || i + up == n - 1 || i + up == climber)) up = 0;
        if (up)
          for (int k = 0; k < 2; k++) xn[i][k] += cf->beta * (d[i + up][k] - d[i][k]);
      }
    /* supg: d_i + (beta/2) (d_up - d_down), the step's derivative along the uphill direction */
    if (cf->update == U_SUPG)
      for (PetscInt i = 1; i < n - 1; i++) {
        int up = i == climber ? 0 : Uphill(cf->blend_lag ? E : Ecur, i);
        if (up && !cf->blend_any && (i - 1 == 0 || i + 1 == n - 1 || i + 1 == climber || i - 1 == climber)) up = 0;
        if (up)
          for (int k = 0; k < 2; k++) xn[i][k] += 0.5 * cf->beta * (d[i + up][k] - d[i - up][k]);
      }
    if (cf->update == U_BLEND)
      for (PetscInt i = 1; i < n - 1; i++) {
        int up = i == climber ? 0 : Uphill(cf->blend_lag ? E : Ecur, i);
        if (up && !cf->blend_any && (i - 1 == 0 || i + 1 == n - 1 || i + 1 == climber || i - 1 == climber)) up = 0;
        if (up)
          for (int k = 0; k < 2; k++) xn[i][k] += cf->wup * (d[i + up][k] - d[i][k]) + cf->wdown * (d[i - up][k] - d[i][k]);
      }
    /* sweep: D_i = (d_i + sigma_i D_up) / (1 + sigma_i), the images in falling energy so that
     * D_up is final when image i reads it */
    if (cf->update == U_SWEEP) {
      PetscInt   order[256];
      PetscReal *Es = cf->blend_lag ? E : Ecur, ds = 0;
      for (PetscInt i = 1; i < n; i++) ds += Dist(x[i], x[i - 1]);
      ds /= n - 1;
      for (PetscInt i = 0; i < n; i++) order[i] = i;
      for (PetscInt a = 1; a < n; a++)
        for (PetscInt b = a; b > 0 && Es[order[b]] > Es[order[b - 1]]; b--) {
          PetscInt tmp = order[b];
          order[b] = order[b - 1], order[b - 1] = tmp;
        }
      for (PetscInt k = 0; k < n; k++) {
        PetscInt i = order[k];
        if (i == 0 || i == n - 1 || i == climber) continue;
        int up = Uphill(Es, i);
        if (!up || (!cf->blend_any && (i + up == 0 || i + up == n - 1))) continue;
        /* the mobility the normal step showed: its displacement normal to the tangent over the residual */
        PetscReal dn[2] = {d[i][0], d[i][1]}, dtau = d[i][0] * t[i][0] + d[i][1] * t[i][1];
        if (!cf->mob_full) dn[0] -= dtau * t[i][0], dn[1] -= dtau * t[i][1];
        PetscReal mob = resi[i] > 0 ? PetscSqrtReal(dn[0] * dn[0] + dn[1] * dn[1]) / resi[i] : 0;
        PetscReal sig = cf->sf * mob * PetscAbsReal(Es[i + 1] - Es[i - 1]) / (2 * ds * ds), w = sig / (1 + sig);
        if (verbose > 1 && i % 10 == 0) {
          PetscReal nn[2] = {-t[i][1], t[i][0]}, kn[2];
          ApplyKinv(cf, x[i], nn, kn);
          PetscReal mu = cf->dt * (kn[0] * nn[0] + kn[1] * nn[1]);
          PetscCall(PetscPrintf(PETSC_COMM_SELF, "    image %d: sigma est %.4g, true mu_n |g.tau| / ds %.4g (mobility est %.4g true %.4g; dE/ds est %.4g true %.4g)\n", (int)i, (double)(sig / cf->sf), (double)(mu * PetscAbsReal(gt[i]) / ds), (double)mob, (double)mu, (double)(PetscAbsReal(Es[i + 1] - Es[i - 1]) / (2 * ds)), (double)PetscAbsReal(gt[i])));
        }
        for (int c = 0; c < 2; c++) xn[i][c] += w * ((xn[i + up][c] - x[i + up][c]) - d[i][c]);
      }
    }
    for (PetscInt i = 0; i < n; i++) E[i] = Ecur[i];
    if (verbose) PetscCall(PetscPrintf(PETSC_COMM_SELF, "  it %d res_max %.3e motion %.3e\n", (int)*its, (double)res_max, (double)motion));
    if (!(res_max < 1e6) || PetscIsInfOrNanReal(xn[0][0])) {
      if (verbose) PetscCall(PetscPrintf(PETSC_COMM_SELF, "  blew up\n"));
      break;
    }
    {
      PetscErrorCode ierr;
      PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
      ierr = Reparam(G, cf, climber, xn);
      PetscCall(PetscPopErrorHandler());
      if (ierr) {
        if (verbose) PetscCall(PetscPrintf(PETSC_COMM_SELF, "  re-placement refused (coinciding images)\n"));
        break;
      }
    }
    for (PetscInt i = 0; i < n; i++) dmax = PetscMax(dmax, Dist(xn[i], x[i]));
    for (PetscInt i = 0; i < n; i++) x[i][0] = xn[i][0], x[i][1] = xn[i][1];
    for (PetscInt i = 1; i < n; i++) L += Dist(x[i], x[i - 1]);
    motion = dmax / (cf->dt * L);
    ++*its;
    /* the full and added-back steps stop at a fixed point whose normal residual need not vanish */
    if ((res_max < TOL || cf->update == U_FULL || cf->update == U_ADDBACK) && motion < TOL) {
      *ok = PETSC_TRUE;
      break;
    }
    /* a fold that has settled: no motion, a residual that stays */
    stall = motion < 1e-3 * TOL && res_max > 1e3 * TOL && cf->update != U_FULL && cf->update != U_ADDBACK ? stall + 1 : 0;
    if (stall > 200) break;
  }
  *res_max_out = res_max, *motion_out = motion;
  if (verbose && !*ok)
    for (PetscInt i = 0; i < n; i++)
      if (resi[i] > 1e3 * TOL) PetscCall(PetscPrintf(PETSC_COMM_SELF, "  left: image %d%s res %.3e E %.5f at (%.5f, %.5f) step (%.2e, %.2e) tangent (%.3f, %.3f)\n", (int)i, i == climber ? " (climber)" : "", (double)resi[i], (double)Ecur[i], (double)x[i][0], (double)x[i][1], (double)d[i][0], (double)d[i][1], (double)t[i][0], (double)t[i][1]));
  PetscFunctionReturn(PETSC_SUCCESS);
}


/* ---------------------------------------------------------------- the library's iteration */
typedef struct {
  const Config *cf;
  Vec          *phi;
} LibCtx;

static PetscErrorCode LibStep(void *ctx, PetscInt i, StringMode mode, Vec tau, PetscReal *E, PetscReal *res)
{
  LibCtx            *lc = (LibCtx *)ctx;
  PetscScalar       *x;
  const PetscScalar *t;
  PetscReal          g[2], r[2], y[2], p[2];

  PetscFunctionBeginUser;
  PetscCall(VecGetArray(lc->phi[i], &x));
  p[0] = PetscRealPart(x[0]), p[1] = PetscRealPart(x[1]);
  MuellerBrown(p, E, g, NULL);
  r[0] = g[0], r[1] = g[1];
  *res = PetscSqrtReal(g[0] * g[0] + g[1] * g[1]);
  if (mode == STRING_NORMAL || mode == STRING_CLIMB) {
    PetscReal gt, f = mode == STRING_NORMAL ? 1 : 2;
    PetscCall(VecGetArrayRead(tau, &t));
    gt = g[0] * PetscRealPart(t[0]) + g[1] * PetscRealPart(t[1]);
    r[0] -= f * gt * PetscRealPart(t[0]), r[1] -= f * gt * PetscRealPart(t[1]);
    PetscCall(VecRestoreArrayRead(tau, &t));
    if (mode == STRING_NORMAL) *res = PetscSqrtReal(r[0] * r[0] + r[1] * r[1]);
  }
  ApplyKinv(lc->cf, p, r, y);
  if (mode != STRING_MEASURE) x[0] -= lc->cf->dt * y[0], x[1] -= lc->cf->dt * y[1];
  PetscCall(VecRestoreArray(lc->phi[i], &x));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* as Relax, through StringIterate: x in and out, climber >= 0 climbs from the start */
static PetscErrorCode LibRelax(const Config *cf, PetscInt climber, PetscReal (*x)[2], PetscReal *E, PetscInt *its, PetscBool *ok, PetscReal *res_max, PetscReal *motion)
{
  PetscInt     n = cf->n, stall = 0;
  Vec          v, *phi;
  StringMethod sm;
  LibCtx       lc = {cf, NULL};

  PetscFunctionBeginUser;
  PetscCall(VecCreateSeq(PETSC_COMM_SELF, 2, &v));
  PetscCall(VecDuplicateVecs(v, n, &phi));
  PetscCall(VecDestroy(&v));
  for (PetscInt i = 0; i < n; i++) {
    PetscScalar *a;
    PetscCall(VecGetArray(phi[i], &a));
    a[0] = x[i][0], a[1] = x[i][1];
    PetscCall(VecRestoreArray(phi[i], &a));
  }
  lc.phi = phi;
  {
    /* every rank one group of images (the grid of a 2D potential is not split) */
    PetscMPIInt rank, size;
    PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
    PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
    PetscCall(StringMethodCreate(n, phi, &euclid, cf->interp, PETSC_FALSE, cf->dt, LibStep, &lc, PETSC_COMM_WORLD, rank, size, &sm));
  }
  sm.tangent = cf->tangent == T_SPLINE ? STRING_TANGENT_SPLINE : STRING_TANGENT_CENTRAL;
  sm.upwind  = (PetscBool)(cf->update == U_SWEEP);
  for (PetscInt i = 0; i < n; i++) sm.E[i] = E[i];
  sm.climber = climber;
  *ok        = PETSC_FALSE;
  for (*its = 0; *its < cf->maxit;) {
    PetscErrorCode ierr;
    PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
    ierr = StringIterate(&sm);
    PetscCall(PetscPopErrorHandler());
    if (ierr || !(sm.res_max < 1e6)) break;
    ++*its;
    if (sm.res_max < TOL && sm.motion < TOL) {
      *ok = PETSC_TRUE;
      break;
    }
    stall = sm.motion < 1e-3 * TOL && sm.res_max > 1e3 * TOL ? stall + 1 : 0;
    if (stall > 200) break;
  }
  *res_max = sm.res_max, *motion = sm.motion;
  for (PetscInt i = 0; i < n; i++) {
    const PetscScalar *a;
    PetscCall(VecGetArrayRead(phi[i], &a));
    x[i][0] = PetscRealPart(a[0]), x[i][1] = PetscRealPart(a[1]);
    PetscCall(VecRestoreArrayRead(phi[i], &a));
    E[i] = sm.E[i];
  }
  PetscCall(StringMethodDestroy(&sm));
  PetscCall(VecDestroyVecs(n, &phi));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscReal CentralNormalGradient(PetscInt n, PetscReal (*xy)[2])
{
  PetscReal worst = 0;
  for (PetscInt i = 1; i < n - 1; i++) {
    PetscReal t[2] = {xy[i + 1][0] - xy[i - 1][0], xy[i + 1][1] - xy[i - 1][1]}, g[2], V, gt;
    Unit(t);
    MuellerBrown(xy[i], &V, g, NULL);
    gt    = g[0] * t[0] + g[1] * t[1];
    worst = PetscMax(worst, PetscSqrtReal(PetscSqr(g[0] - gt * t[0]) + PetscSqr(g[1] - gt * t[1])));
  }
  return worst;
}

static PetscInt MaxIt(PetscReal dt)
{
  return (PetscInt)(500 + 30 * 0.06 / dt);
}

/* the free-ends string from near A to near B relaxed at cf->dt; then (climb_dt > 0) the climbing
 * image from that string at climb_dt */
static PetscErrorCode Run(const Config *cf, PetscReal climb_dt, Outcome *o)
{
  PetscInt  n = cf->n;
  PetscReal a[2] = {point[MIN_A][0] + 0.05, point[MIN_A][1] - 0.05}, b[2] = {point[MIN_B][0] - 0.05, point[MIN_B][1] + 0.05};
  PetscReal(*x)[2] = o->xy, E[256] = {0}, r, m;
  Strand G;
  Vec    v;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(o, sizeof *o));
  PetscCall(VecCreateSeq(PETSC_COMM_SELF, 2, &v));
  PetscCall(VecDuplicateVecs(v, n, &G.phi));
  PetscCall(VecDuplicateVecs(v, n, &G.work));
  PetscCall(VecDestroy(&v));
  for (PetscInt i = 0; i < n; i++) {
    PetscReal u = (PetscReal)i / (n - 1);
    x[i][0] = a[0] + u * (b[0] - a[0]), x[i][1] = a[1] + u * (b[1] - a[1]);
  }
  x[n - 1][0] = b[0], x[n - 1][1] = b[1];
  if (warm) {
    /* near the path: relaxed at a safe explicit step, then every interior image pushed by up to
     * pert in a fixed pseudo-random direction */
    Config    w  = *cf;
    PetscInt  wit;
    PetscBool wok;
    PetscReal wr, wm;
    unsigned  seed = 12345;
    w.update = U_SWEEP, w.prec = K_IDENTITY, w.tangent = T_CENTRAL, w.dt = 2e-4, w.maxit = MaxIt(2e-4), w.sf = 1;
    PetscCall(Relax(&G, &w, -1, x, E, &wit, &wok, &wr, &wm));
    PetscCheck(wok, PETSC_COMM_SELF, PETSC_ERR_PLIB, "the warm start did not converge");
    for (PetscInt i = 1; i < n - 1; i++)
      for (int c = 0; c < 2; c++) {
        seed = seed * 1103515245u + 12345u;
        x[i][c] += pert * (2.0 * ((seed >> 8) & 0xffff) / 65535.0 - 1.0);
      }
    for (PetscInt i = 0; i < n; i++) E[i] = 0;
  }
  if (lib) PetscCall(LibRelax(cf, -1, x, E, &o->it, &o->converged, &o->res_max, &o->motion));
  else PetscCall(Relax(&G, cf, -1, x, E, &o->it, &o->converged, &o->res_max, &o->motion));
  o->off_mep = PETSC_MAX_REAL, o->gperp = PETSC_MAX_REAL;
  if (verbose)
    for (PetscInt i = 1; i < n - 1; i++) {
      PetscReal a0 = x[i][0] - x[i - 1][0], a1 = x[i][1] - x[i - 1][1], b0 = x[i + 1][0] - x[i][0], b1 = x[i + 1][1] - x[i][1];
      PetscReal c = (a0 * b0 + a1 * b1) / PetscSqrtReal((a0 * a0 + a1 * a1) * (b0 * b0 + b1 * b1));
      if (c < 0.9) PetscCall(PetscPrintf(PETSC_COMM_SELF, "  image %d: turn cos %.3f, E %.4f, at (%.4f, %.4f)\n", (int)i, (double)c, (double)E[i], (double)x[i][0], (double)x[i][1]));
    }
  if (o->converged) {
    PetscReal off = 0, offk = 0;
    for (PetscInt i = 0; i < n; i++) off = PetscMax(off, PolygonDistance(nmep, mep, x[i]));
    if (nkmep)
      for (PetscInt i = 0; i < n; i++) offk = PetscMax(offk, PolygonDistance(nkmep, kmep, x[i]));
    o->off_mep = off, o->off_kmep = offk, o->gperp = CentralNormalGradient(n, x);
    if (climb_dt > 0) {
      PetscReal y[256][2], V, g[2];
      PetscInt  c = 1;
      Config    cc = *cf;
      cc.dt = climb_dt, cc.maxit = MaxIt(climb_dt);
      for (PetscInt i = 2; i < n - 1; i++)
        if (E[i] > E[c]) c = i;
      for (PetscInt i = 0; i < n; i++) y[i][0] = x[i][0], y[i][1] = x[i][1];
      if (lib) PetscCall(LibRelax(&cc, c, y, E, &o->it_climb, &o->climb_ok, &r, &m));
      else PetscCall(Relax(&G, &cc, c, y, E, &o->it_climb, &o->climb_ok, &r, &m));
      o->saddle = Dist(y[c], point[SADDLE_1]);
      MuellerBrown(y[c], &V, g, NULL);
      o->dE = V - point_E[SADDLE_1];
    }
  }
  PetscCall(VecDestroyVecs(n, &G.phi));
  PetscCall(VecDestroyVecs(n, &G.work));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* converged and on the path (not a fold that happened to stop) */
static PetscBool Good(const Outcome *o)
{
  return (PetscBool)(o->converged && o->off_mep < 0.05);
}

int main(int argc, char **argv)
{
  Config    cf = {.n = 21, .interp = PATH_LINEAR, .tangent = T_CENTRAL, .update = U_NONE, .prec = K_IDENTITY, .addc = C_ONE, .beta = 0.5, .k1 = 1, .k2 = 5, .dt = 3e-4, .wup = 0.5, .wdown = -0.25, .sf = 1, .lagE = PETSC_TRUE};
  PetscBool scan = PETSC_FALSE, climb = PETSC_TRUE, set;
  PetscInt  idx;
  PetscReal hi = 4.9e-4, lo = 1e-6, factor = 1.25;

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  StationaryPoints();
  TraceMEP();
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-n", &cf.n, NULL));
  PetscCall(PetscOptionsGetEList(NULL, NULL, "-interp", PathInterpNames, 2, &idx, &set));
  if (set) cf.interp = (PathInterp)idx;
  PetscCall(PetscOptionsGetEList(NULL, NULL, "-tangent", tangent_names, 6, &idx, &set));
  if (set) cf.tangent = (Tangent)idx;
  PetscCall(PetscOptionsGetEList(NULL, NULL, "-update", update_names, 7, &idx, &set));
  if (set) cf.update = (Update)idx;
  PetscCall(PetscOptionsGetEList(NULL, NULL, "-K", prec_names, 3, &idx, &set));
  if (set) cf.prec = (Prec)idx;
  PetscCall(PetscOptionsGetEList(NULL, NULL, "-c", addc_names, 3, &idx, &set));
  if (set) cf.addc = (AddC)idx;
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-beta", &cf.beta, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-wup", &cf.wup, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-sf", &cf.sf, NULL));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-mob_full", &cf.mob_full, NULL));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-strip", &cf.strip, NULL));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-kproj", &cf.kproj, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-wdown", &cf.wdown, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-k1", &cf.k1, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-k2", &cf.k2, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-dt", &cf.dt, NULL));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-lagE", &cf.lagE, NULL));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-blend_any", &cf.blend_any, NULL));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-blend_lag", &cf.blend_lag, NULL));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-scan", &scan, NULL));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-v", &verbose, NULL));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-warm", &warm, NULL));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-lib", &lib, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-pert", &pert, NULL));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-climb", &climb, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-hi", &hi, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-lo", &lo, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-factor", &factor, NULL));
  PetscCheck(cf.n >= 4 && cf.n <= 256, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "-n: 4 .. 256");
  if (cf.prec == K_DIAG) {
    PetscReal w = 0;
    /* the path steepest in K's metric, and how far it lies from the L2 one */
    mk[0] = cf.k1, mk[1] = cf.k2, cur = kmep, ncur = &nkmep;
    TraceMEP();
    for (PetscInt i = 0; i < nkmep; i++) w = PetscMax(w, PolygonDistance(nmep, mep, kmep[i]));
    PetscCall(PetscPrintf(PETSC_COMM_SELF, "K = diag(%g, %g): its steepest-descent path is %.3e from the L2 one at most\n", (double)cf.k1, (double)cf.k2, (double)w));
  }
  {
    Outcome  *o, *best, *half;
    char      betastr[16];
    if (cf.update == U_SWEEP) PetscCall(PetscSNPrintf(betastr, sizeof betastr, "sf%.2f", (double)cf.sf));
    else if (cf.update == U_BLEND) PetscCall(PetscSNPrintf(betastr, sizeof betastr, "%+.2f/%+.2f", (double)cf.wdown, (double)cf.wup));
    else PetscCall(PetscSNPrintf(betastr, sizeof betastr, "b%.2f", (double)cf.beta));
    PetscReal dt = hi, good = 0, bad = 0, cgood = 0;
    PetscCall(PetscNew(&o));
    PetscCall(PetscNew(&best));
    PetscCall(PetscNew(&half));
    if (!scan) {
      cf.maxit = MaxIt(cf.dt);
      PetscCall(Run(&cf, climb ? cf.dt : 0, o));
      *best = *o, good = o->converged ? cf.dt : 0, cgood = o->climb_ok ? cf.dt : 0;
      /* keep the images even when it failed, for -dump */
    } else {
      /* down from hi until one converges, then bisect (in log dt) between it and the failure above */
      for (; dt >= lo; dt /= factor) {
        cf.dt = dt, cf.maxit = MaxIt(dt);
        PetscCall(Run(&cf, 0, o));
        if (Good(o)) {
          good = dt, *best = *o;
          break;
        }
        bad = dt;
      }
      if (good > 0 && bad > 0)
        for (int k = 0; k < 4; k++) {
          PetscReal mid = PetscSqrtReal(good * bad);
          cf.dt = mid, cf.maxit = MaxIt(mid);
          PetscCall(Run(&cf, 0, o));
          if (Good(o)) good = mid, *best = *o;
          else bad = mid;
        }
      if (good > 0) {
        /* the iterations a margin below the limit, and the climbing image from there */
        cf.dt = good / factor, cf.maxit = MaxIt(cf.dt);
        for (PetscReal cdt = good; climb && cdt >= lo; cdt /= factor) {
          PetscCall(Run(&cf, cdt, half));
          if (half->climb_ok) {
            cgood = cdt;
            break;
          }
        }
        if (!climb) PetscCall(Run(&cf, 0, half));
      }
    }
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "n %3d %-6s tangent %-7s update %-7s%s K %-8s%s| dt_max %.3g (fail %.3g) its %5d, at dt_max/%.2f %5d | off_mep %.3e%s gperp_c %.1e | climb dt %.3g its %5d saddle %.1e dE %.1e\n", (int)cf.n, PathInterpNames[cf.interp], tangent_names[cf.tangent], update_names[cf.update], cf.update == U_UPWIND || cf.update == U_SUPG || cf.update == U_BLEND || cf.update == U_SWEEP || cf.tangent == T_MIX ? betastr : "    ", prec_names[cf.prec],
                          cf.update == U_ADDBACK ? addc_names[cf.addc] : "", (double)good, (double)bad, (int)best->it, (double)factor, scan ? (int)half->it : -1, (double)best->off_mep, "", (double)best->gperp, (double)cgood, scan ? (int)half->it_climb : (int)o->it_climb, scan ? (double)half->saddle : (double)o->saddle, scan ? (double)half->dE : (double)o->dE));
    if (cf.prec == K_DIAG) PetscCall(PetscPrintf(PETSC_COMM_SELF, "    off the K path %.3e\n", (double)best->off_kmep));
    if (lib) {
      PetscReal sum = 0;
      for (PetscInt i = 0; i < cf.n; i++) sum += best->xy[i][0] * (i + 1) + best->xy[i][1] * (i + 7);
      PetscCall(PetscPrintf(PETSC_COMM_WORLD, "    images' checksum %.17g\n", (double)sum));
    }
    {
      PetscBool dump = PETSC_FALSE;
      PetscCall(PetscOptionsGetBool(NULL, NULL, "-dump", &dump, NULL));
      if (dump) {
        for (PetscInt i = 0; i < cf.n; i++) PetscCall(PetscPrintf(PETSC_COMM_SELF, "img %g %g\n", (double)best->xy[i][0], (double)best->xy[i][1]));
        for (PetscInt i = 0; i < nmep; i += 20) PetscCall(PetscPrintf(PETSC_COMM_SELF, "mep %g %g\n", (double)mep[i][0], (double)mep[i][1]));
        for (PetscInt i = 0; i < nkmep; i += 20) PetscCall(PetscPrintf(PETSC_COMM_SELF, "kmep %g %g\n", (double)kmep[i][0], (double)kmep[i][1]));
      }
    }
    PetscCall(PetscFree(o));
    PetscCall(PetscFree(best));
    PetscCall(PetscFree(half));
  }
  PetscCall(PetscFinalize());
  return 0;
}
