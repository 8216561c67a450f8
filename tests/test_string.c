/* Checks of the string's path geometry (path/path_geometry.h) on a path whose equal-arc-length
 * parametrization is known: a sphere R = 8 translating along z (r-z at h = 1/2, a 3D quarter at
 * h = 1), sampled at the uneven centres z0 + L u^2, against the same family at equal arc length.
 * usage: test_string   (1 or 2 ranks; on 2 the figures are also compared with one rank's) */
#include "path/path_geometry.h"
#include "path/first_path.h"
#include "model/model.h"
#include "checks.h"
#include <math.h>
#include <string.h>

/* -da_processors_* of the command line, for the grids on PETSC_COMM_WORLD */
static PetscInt world_layout[3];

static CheckCount counts;
#define Check(...) CheckLine(&counts, __VA_ARGS__)

#define RADIUS 8.0
/* The centre moves by one radius: the path turns by about 4 radians in function space (its
 * radius of curvature is about 2 eps of travel), so interpolating it is a real test. */
#define TRAVEL 8.0
#define FINE   2000 /* sub-steps of the reference arc-length table */
#define NRUNS  3
/* The coarsest segment of the uneven sampling is 2 L/(n - 1): 1.6 to 0.4 eps here, below the
 * path's radius of curvature; at n = 6 (3.2 eps) the orders are not yet asymptotic (linear
 * measured 1.68 from 6 to 11). */
static const PetscInt nimages[NRUNS] = {11, 21, 41};

typedef struct {
  Scene       s;
  Model        m;
  Metric  pm;
  PetscInt    axis;          /* the grid direction of z */
  PetscReal   z0;            /* the first centre; the last is z0 + TRAVEL */
  PetscReal   S[FINE + 1];   /* arc length at the centres z0 + TRAVEL k / FINE */
  Vec         a, b;
} Family;

/* Figures that are not round-off, so one rank and two must agree on them. PetscReals only: they
 * are compared as an array. Errors are norms divided by the path's length S. */
typedef struct {
  PetscReal S;
  PetscReal err[2][NRUNS];     /* max over new images of ||phi_j - reference_j|| / S */
  PetscReal err2[2][NRUNS];    /* the same after a second reparametrization */
  PetscReal shape[2][NRUNS];   /* max over new images of the distance to the path / S */
  PetscReal mid[2][NRUNS];     /* the same over the middle half */
  PetscReal spread[2][NRUNS];  /* (max - min) / mean of the new images' segment lengths */
  PetscReal spread2[2][NRUNS]; /* the same after a second reparametrization */
  PetscReal tan_mid[NRUNS], tan_end[NRUNS]; /* tangent errors, interior and end images */
} Figures;

typedef struct {
  PetscReal vold, vnew[2]; /* max |V/V0 - 1| of the old images and of the new ones */
  PetscReal unit;          /* max |<tau, tau> - 1| */
  PetscBool ends;          /* endpoints bit for bit, every run */
} RoundOff;

static PetscErrorCode FamilyCreate(MPI_Comm comm, PetscInt dim, const PetscInt layout[3], Family *f)
{
  Scene          *s = &f->s;
  const PetscReal rz[3] = {20, 60, 1}, quarter[3] = {14, 14, 36}, h = dim == 2 ? 0.5 : 1;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(f, sizeof *f));
  s->geometry = dim == 2 ? GEOM_AXISYMMETRIC : GEOM_CARTESIAN;
  s->dim = dim, s->fd = FD_C4, s->kG = -1, s->quadrature = QUAD_CORRECTED;
  for (int d = 0; d < 3; d++) {
    s->domain[d]   = dim == 2 ? rz[d] : quarter[d];
    s->cells[d]    = d < dim ? (PetscInt)(s->domain[d] / h + 0.5) : 1;
    s->symmetry[d] = (PetscBool)(dim == 3 && d < 2);
  }
  f->axis = dim - 1;
  f->z0   = 0.5 * (s->domain[f->axis] - TRAVEL);
  for (int d = 0; d < 3; d++) s->layout[d] = layout ? layout[d] : 0;
  PetscCall(ModelCreate(comm, s, &f->m));
  f->pm = ModelMetric(&f->m.em);
  PetscCall(DMCreateGlobalVector(f->m.g.da, &f->a));
  PetscCall(VecDuplicate(f->a, &f->b));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode FamilyDestroy(Family *f)
{
  PetscFunctionBeginUser;
  PetscCall(VecDestroy(&f->a));
  PetscCall(VecDestroy(&f->b));
  PetscCall(ModelDestroy(&f->m));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* phi = tanh((R - |x - c|)/sqrt 2) with c on the axis at height cz, and (if dphi) d phi/d cz.
 * No cell centre is on the axis, so |x - c| > 0. */
static PetscErrorCode Fill(Family *f, PetscReal cz, Vec phi, Vec dphi)
{
  Grid        *g = &f->m.g;
  PetscScalar *p, *q = NULL;

  PetscFunctionBeginUser;
  PetscCall(VecGetArray(phi, &p));
  if (dphi) PetscCall(VecGetArray(dphi, &q));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscReal x[3] = {g->x[0][i], g->x[1][j], g->dim == 3 ? g->x[2][k] : 0}, rho, t;
        PetscInt  n = i + g->xm[0] * (j + g->xm[1] * k);
        x[f->axis] -= cz;
        rho  = PetscSqrtReal(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        t    = PetscTanhReal((RADIUS - rho) / PETSC_SQRT2);
        p[n] = t;
        if (q) q[n] = (1 - t * t) / PETSC_SQRT2 * x[f->axis] / rho;
      }
  PetscCall(VecRestoreArray(phi, &p));
  if (dphi) PetscCall(VecRestoreArray(dphi, &q));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Norm(Family *f, Vec v, PetscReal *nv)
{
  PetscFunctionBeginUser;
  PetscCall(ModelInner(&f->m.em, v, v, nv));
  *nv = PetscSqrtReal(*nv);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* ||phi - phi(cz)|| */
static PetscErrorCode DistanceTo(Family *f, Vec phi, PetscReal cz, PetscReal *d)
{
  PetscFunctionBeginUser;
  PetscCall(Fill(f, cz, f->b, NULL));
  PetscCall(VecAXPY(f->b, -1.0, phi));
  PetscCall(Norm(f, f->b, d));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The reference: the arc length by the same norm over FINE chords. A rigid translation would have
 * a constant ||d phi/dz||, but the grid makes it vary (by 5e-11 in r-z, 1.5e-5 in 3D): measured,
 * not assumed. The chords' shortfall against the arc, (kappa dz)^2/24 = 2e-7 (kappa = 0.5 per eps
 * of travel, from the end tangents' error), is the same on every sub-step and cancels from the
 * fractions s/S. */
static PetscErrorCode FineTable(Family *f)
{
  PetscFunctionBeginUser;
  f->S[0] = 0;
  PetscCall(Fill(f, f->z0, f->a, NULL));
  for (PetscInt k = 1; k <= FINE; k++) {
    PetscReal d;
    PetscCall(DistanceTo(f, f->a, f->z0 + TRAVEL * k / FINE, &d));
    f->S[k] = f->S[k - 1] + d;
    PetscCall(Fill(f, f->z0 + TRAVEL * k / FINE, f->a, NULL));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The centre at arc-length fraction alpha, by linear inversion of the fine table (s(z) bends only
 * as much as the speed varies). */
static PetscReal EqualArcCentre(Family *f, PetscReal alpha)
{
  PetscReal t = alpha * f->S[FINE];
  PetscInt  k = 0;
  while (k < FINE - 1 && f->S[k + 1] < t) k++;
  return f->z0 + TRAVEL * (k + (t - f->S[k]) / (f->S[k + 1] - f->S[k])) / FINE;
}

/* min over cz of ||phi - phi(cz)|| by golden section in [z - w, z + w]: how far phi is from the
 * path, whatever its place along it. */
static PetscErrorCode DistanceToPath(Family *f, Vec phi, PetscReal z, PetscReal w, PetscReal *d)
{
  const PetscReal g  = 0.5 * (PetscSqrtReal(5) - 1);
  PetscReal       lo = z - w, hi = z + w, x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo), f1, f2;

  PetscFunctionBeginUser;
  PetscCall(DistanceTo(f, phi, x1, &f1));
  PetscCall(DistanceTo(f, phi, x2, &f2));
  for (int it = 0; it < 40; it++) {
    if (f1 < f2) {
      hi = x2, x2 = x1, f2 = f1, x1 = hi - g * (hi - lo);
      PetscCall(DistanceTo(f, phi, x1, &f1));
    } else {
      lo = x1, x1 = x2, f1 = f2, x2 = lo + g * (hi - lo);
      PetscCall(DistanceTo(f, phi, x2, &f2));
    }
  }
  *d = PetscMin(f1, f2);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The n uneven images z0 + L u^2, u = i/(n - 1): segments from L/(n-1)^2 to 2 L/(n-1). */
static PetscErrorCode UnevenImages(Family *f, PetscInt n, Vec *phi)
{
  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < n; i++) {
    PetscReal u = (PetscReal)i / (n - 1);
    PetscCall(Fill(f, f->z0 + TRAVEL * u * u, phi[i], NULL));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Spread(Family *f, PetscInt n, Vec *phi, PetscReal *s, PetscReal *spread)
{
  PetscReal lo = PETSC_MAX_REAL, hi = 0;

  PetscFunctionBeginUser;
  PetscCall(PathArcLength(&f->pm, n, phi, f->a, s));
  for (PetscInt i = 1; i < n; i++) lo = PetscMin(lo, s[i] - s[i - 1]), hi = PetscMax(hi, s[i] - s[i - 1]);
  *spread = (hi - lo) / (s[n - 1] / (n - 1));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The new images against the family at equal arc length, and (if shape) against the path, over
 * all of them and (mid) over the middle half. */
static PetscErrorCode ImageErrors(Family *f, PetscInt n, Vec *phi, PetscReal *err, PetscReal *shape, PetscReal *mid)
{
  PetscFunctionBeginUser;
  *err = 0;
  if (shape) *shape = *mid = 0;
  for (PetscInt j = 1; j < n - 1; j++) {
    PetscReal z = EqualArcCentre(f, (PetscReal)j / (n - 1)), d;
    PetscCall(DistanceTo(f, phi[j], z, &d));
    *err = PetscMax(*err, d / f->S[FINE]);
    if (!shape) continue;
    PetscCall(DistanceToPath(f, phi[j], z, 2 * TRAVEL / (n - 1), &d));
    *shape = PetscMax(*shape, d / f->S[FINE]);
    if (4 * j >= n && 4 * j <= 3 * n) *mid = PetscMax(*mid, d / f->S[FINE]);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode SameEnds(PetscInt n, Vec *phi, Vec first, Vec last, PetscBool *same)
{
  PetscBool e0, e1;

  PetscFunctionBeginUser;
  PetscCall(VecEqual(phi[0], first, &e0));
  PetscCall(VecEqual(phi[n - 1], last, &e1));
  *same = (PetscBool)(*same && e0 && e1);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* One kind at one n: reparametrize the uneven images twice, measuring after each. */
static PetscErrorCode Reparametrized(Family *f, PathInterp kind, PetscInt r, Figures *F, RoundOff *R)
{
  PetscInt   n = nimages[r];
  Vec       *phi, *work, first, last;
  PetscReal *s;

  PetscFunctionBeginUser;
  PetscCall(VecDuplicateVecs(f->a, n, &phi));
  PetscCall(VecDuplicateVecs(f->a, n - 2, &work));
  PetscCall(VecDuplicate(f->a, &first));
  PetscCall(VecDuplicate(f->a, &last));
  PetscCall(PetscMalloc1(n, &s));
  PetscCall(UnevenImages(f, n, phi));
  PetscCall(VecCopy(phi[0], first));
  PetscCall(VecCopy(phi[n - 1], last));
  PetscCall(PathReparametrize(&f->pm, kind, n, phi, work, s));
  PetscCall(SameEnds(n, phi, first, last, &R->ends));
  PetscCall(Spread(f, n, phi, s, &F->spread[kind][r]));
  PetscCall(ImageErrors(f, n, phi, &F->err[kind][r], &F->shape[kind][r], &F->mid[kind][r]));
  PetscCall(PathReparametrize(&f->pm, kind, n, phi, work, s));
  PetscCall(SameEnds(n, phi, first, last, &R->ends));
  PetscCall(Spread(f, n, phi, s, &F->spread2[kind][r]));
  PetscCall(ImageErrors(f, n, phi, &F->err2[kind][r], NULL, NULL));
  PetscCall(PetscFree(s));
  PetscCall(VecDestroy(&first));
  PetscCall(VecDestroy(&last));
  PetscCall(VecDestroyVecs(n - 2, &work));
  PetscCall(VecDestroyVecs(n, &phi));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* V(phi + c) = V(phi) + c Vol/2 (Vol = <1, 1>): shift every image so that all share V0 to
 * round-off (the grid alone makes V vary by 3e-11 in r-z and 4e-6 in 3D along the path), then
 * both kinds must keep V0 to round-off. */
static PetscErrorCode VolumeKept(Family *f, RoundOff *R)
{
  const PetscInt n = nimages[1];
  Vec           *phi, *work;
  PetscReal     *s, A, V, V0 = 0, vol;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(n, &s));
  PetscCall(VecDuplicateVecs(f->a, n, &phi));
  PetscCall(VecDuplicateVecs(f->a, n - 2, &work));
  PetscCall(VecSet(f->b, 1));
  PetscCall(ModelInner(&f->m.em, f->b, f->b, &vol));
  for (int kind = 0; kind < 2; kind++) {
    PetscCall(UnevenImages(f, n, phi));
    for (PetscInt i = 0; i < n; i++) {
      PetscCall(EnergyAreaVolume(&f->m.em, phi[i], &A, &V, NULL));
      if (!i) V0 = V;
      PetscCall(VecShift(phi[i], 2 * (V0 - V) / vol));
      PetscCall(EnergyAreaVolume(&f->m.em, phi[i], &A, &V, NULL));
      R->vold = PetscMax(R->vold, PetscAbsReal(V / V0 - 1));
    }
    PetscCall(PathReparametrize(&f->pm, (PathInterp)kind, n, phi, work, s));
    for (PetscInt i = 0; i < n; i++) {
      PetscCall(EnergyAreaVolume(&f->m.em, phi[i], &A, &V, NULL));
      R->vnew[kind] = PetscMax(R->vnew[kind], PetscAbsReal(V / V0 - 1));
    }
  }
  PetscCall(VecDestroyVecs(n - 2, &work));
  PetscCall(VecDestroyVecs(n, &phi));
  PetscCall(PetscFree(s));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* PathTangent on the family at equal arc length (an evenly spaced path, as reparametrized ones
 * are) against d phi/d cz normalised: second order inside, first order at the ends. */
static PetscErrorCode Tangents(Family *f, PetscInt r, Figures *F, RoundOff *R)
{
  PetscInt  n = nimages[r];
  Vec      *phi, tau;
  PetscReal *zs;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(n, &zs));
  PetscCall(VecDuplicateVecs(f->a, n, &phi));
  PetscCall(VecDuplicate(f->a, &tau));
  for (PetscInt i = 0; i < n; i++) {
    zs[i] = i == 0 ? f->z0 : i == n - 1 ? f->z0 + TRAVEL : EqualArcCentre(f, (PetscReal)i / (n - 1));
    PetscCall(Fill(f, zs[i], phi[i], NULL));
  }
  for (PetscInt i = 0; i < n; i++) {
    PetscReal tt, nd, e;
    PetscCall(PathTangent(&f->pm, n, phi, i, tau));
    PetscCall(ModelInner(&f->m.em, tau, tau, &tt));
    R->unit = PetscMax(R->unit, PetscAbsReal(tt - 1));
    PetscCall(Fill(f, zs[i], f->a, f->b));
    PetscCall(Norm(f, f->b, &nd));
    PetscCall(VecAXPY(tau, -1 / nd, f->b));
    PetscCall(Norm(f, tau, &e));
    if (i == 0 || i == n - 1) F->tan_end[r] = PetscMax(F->tan_end[r], e);
    else F->tan_mid[r] = PetscMax(F->tan_mid[r], e);
  }
  PetscCall(VecDestroy(&tau));
  PetscCall(VecDestroyVecs(n, &phi));
  PetscCall(PetscFree(zs));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Measure(MPI_Comm comm, PetscInt dim, const PetscInt layout[3], Figures *F, RoundOff *R)
{
  Family *f;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(F, sizeof *F));
  PetscCall(PetscMemzero(R, sizeof *R));
  R->ends = PETSC_TRUE;
  PetscCall(PetscNew(&f));
  PetscCall(FamilyCreate(comm, dim, layout, f));
  PetscCall(FineTable(f));
  F->S = f->S[FINE];
  for (PetscInt r = 0; r < NRUNS; r++) {
    for (int kind = 0; kind < 2; kind++) PetscCall(Reparametrized(f, (PathInterp)kind, r, F, R));
    PetscCall(Tangents(f, r, F, R));
  }
  PetscCall(VolumeKept(f, R));
  PetscCall(FamilyDestroy(f));
  PetscCall(PetscFree(f));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* observed orders between consecutive runs: n - 1 doubles */
static void Orders(const PetscReal *e, PetscReal *p)
{
  for (int r = 0; r < NRUNS - 1; r++) p[r] = PetscLog2Real(e[r] / e[r + 1]);
}

static PetscBool AtLeast(const PetscReal *p, PetscReal need)
{
  return (PetscBool)(p[0] >= need && p[1] >= need);
}

static void CheckSpacing(const char *geo, const Figures *F)
{
  for (int kind = 0; kind < 2; kind++) {
    PetscBool ok = PETSC_TRUE, settles = PETSC_TRUE;
    PetscReal p[NRUNS - 1];
    for (int r = 0; r < NRUNS; r++) {
      PetscReal h = 1.0 / (nimages[r] - 1);
      ok      = (PetscBool)(ok && F->spread[kind][r] <= 10 * h * h);
      settles = (PetscBool)(settles && F->spread2[kind][r] <= 0.1 * F->spread[kind][r]);
    }
    Orders(F->spread[kind], p);
    /* the chords the parameter is made of fall short of the arc by (kappa ds)^2/24, unequally on
     * uneven segments: the new images are equally spaced to O(h^2), h = 1/(n-1) */
    Check(ok, "%s %-6s segment spread (max - min)/mean after reparametrizing, n = 11, 21, 41: %.2e %.2e %.2e, orders %.2f %.2f (need <= 10 h^2)", geo, PathInterpNames[kind], (double)F->spread[kind][0], (double)F->spread[kind][1], (double)F->spread[kind][2], (double)p[0], (double)p[1]);
    Check(settles, "%s %-6s a second reparametrization of the now nearly even string: spread %.2e %.2e %.2e (need <= a tenth of the first's)", geo, PathInterpNames[kind], (double)F->spread2[kind][0], (double)F->spread2[kind][1], (double)F->spread2[kind][2]);
  }
}

static void CheckImages(const char *geo, const Figures *F)
{
  PetscReal pl[NRUNS - 1], pc[NRUNS - 1], pa[NRUNS - 1], pm[NRUNS - 1], p2[NRUNS - 1], ratio[NRUNS];
  PetscBool better = PETSC_TRUE;

  Orders(F->err[PATH_LINEAR], pl);
  Orders(F->err[PATH_CUBIC], pc);
  Orders(F->shape[PATH_CUBIC], pa);
  Orders(F->mid[PATH_CUBIC], pm);
  Orders(F->err2[PATH_CUBIC], p2);
  for (int r = 0; r < NRUNS; r++) {
    ratio[r] = F->err[PATH_CUBIC][r] / F->err[PATH_LINEAR][r];
    better   = (PetscBool)(better && ratio[r] <= (r ? 0.25 : 0.6));
  }
  Check(AtLeast(pl, 1.8), "%s linear max ||phi_j - ref_j|| / S, n = 11, 21, 41: %.2e %.2e %.2e, orders %.2f %.2f (need >= 1.8)", geo, (double)F->err[0][0], (double)F->err[0][1], (double)F->err[0][2], (double)pl[0], (double)pl[1]);
  /* Cubic is second order against the equal-arc reference: its parameter is the same chord
   * length, so where along the path an image lands is off by O(h^2). At n = 11 its worst image is
   * still the end cells' distance from the path (below), whence the order 3.3 to n = 21; from
   * there on the landing alone, 0.18 of linear's error (linear's own is its chords' O(h^2) sag
   * from the path). With natural ends the ratios were 0.53, 0.40, 0.37: the bound is 0.6 at
   * n = 11 and 0.25 from n = 21. */
  Check((PetscBool)(AtLeast(pc, 1.8) && better), "%s cubic  max ||phi_j - ref_j|| / S: %.2e %.2e %.2e, orders %.2f %.2f (need >= 1.8, chords), %.2f %.2f %.2f x linear's (need <= 0.6 at n = 11, 0.25 at 21, 41)", geo, (double)F->err[1][0], (double)F->err[1][1], (double)F->err[1][2], (double)pc[0], (double)pc[1], (double)ratio[0], (double)ratio[1], (double)ratio[2]);
  /* Not-a-knot ends make the spline's distance from the path fourth order at every image. The
   * worst is the last but one, in the coarsest cells: 2 L/(n - 1) = 1.6 eps at n = 11, and the end
   * cubic spans two of them, more than the path's radius of curvature (about 2 eps), so the order
   * from 11 to 21 is 3.35, from 21 to 41 3.80 (3.92 from 41 to 81, measured outside the test: too
   * slow for it on 2 ranks). Natural ends measured 8.47e-3, 1.87e-3, 4.59e-4 here (2.18, 2.03). */
  Check((PetscBool)(pa[0] >= 3.2 && pa[1] >= 3.5), "%s cubic  every image, distance to the path / S: %.2e %.2e %.2e, orders %.2f %.2f (need >= 3.2 from 11 to 21, >= 3.5 from 21 to 41; linear's %.2e %.2e %.2e)", geo, (double)F->shape[1][0], (double)F->shape[1][1], (double)F->shape[1][2], (double)pa[0], (double)pa[1], (double)F->shape[0][0], (double)F->shape[0][1], (double)F->shape[0][2]);
  /* away from the ends the order is higher still */
  Check(AtLeast(pm, 3.5), "%s cubic  middle half, distance to the path / S: %.2e %.2e %.2e, orders %.2f %.2f (need >= 3.5; linear's %.2e %.2e %.2e)", geo, (double)F->mid[1][0], (double)F->mid[1][1], (double)F->mid[1][2], (double)pm[0], (double)pm[1], (double)F->mid[0][0], (double)F->mid[0][1], (double)F->mid[0][2]);
  /* A second call starts from a nearly even string, on which equal chords are equal arcs up to
   * the variation of the path's curvature along it, and a translation's does not vary: the landing
   * error goes, and what is left is the spline's distance from the path, with its orders. Linear's
   * error, its chords' sag, stays what it was. */
  Check((PetscBool)(p2[0] >= 3.2 && p2[1] >= 3.5), "%s cubic  after a second call, max ||phi_j - ref_j|| / S: %.2e %.2e %.2e, orders %.2f %.2f (need >= 3.2, 3.5 as for the distance to the path; linear's %.2e %.2e %.2e)", geo, (double)F->err2[1][0], (double)F->err2[1][1], (double)F->err2[1][2], (double)p2[0], (double)p2[1], (double)F->err2[0][0], (double)F->err2[0][1], (double)F->err2[0][2]);
}

static void CheckTangents(const char *geo, const Figures *F, const RoundOff *R)
{
  PetscReal pm[NRUNS - 1], pe[NRUNS - 1];

  Orders(F->tan_mid, pm);
  Orders(F->tan_end, pe);
  Check((PetscBool)(R->unit <= 1e-12), "%s PathTangent unit in the model's norm: max |<tau, tau> - 1| = %.1e (need <= 1e-12)", geo, (double)R->unit);
  Check(AtLeast(pm, 1.8), "%s PathTangent interior, ||tau - d phi/dz / ||d phi/dz|| ||, n = 11, 21, 41: %.2e %.2e %.2e, orders %.2f %.2f (need >= 1.8)", geo, (double)F->tan_mid[0], (double)F->tan_mid[1], (double)F->tan_mid[2], (double)pm[0], (double)pm[1]);
  Check(AtLeast(pe, 0.9), "%s PathTangent at the ends (one-sided): %.2e %.2e %.2e, orders %.2f %.2f (need >= 0.9)", geo, (double)F->tan_end[0], (double)F->tan_end[1], (double)F->tan_end[2], (double)pe[0], (double)pe[1]);
}

static void CheckRoundOff(const char *geo, const RoundOff *R)
{
  Check((PetscBool)(R->vold <= 1e-13 && R->vnew[0] <= 1e-12 && R->vnew[1] <= 1e-12), "%s V kept, n = 21, images shifted to share V0 (to %.1e): max |V/V0 - 1| after linear %.1e, cubic %.1e (need <= 1e-12)", geo, (double)R->vold, (double)R->vnew[0], (double)R->vnew[1]);
  Check(R->ends, "%s endpoints bit for bit through every reparametrization", geo);
}

/* The most two layouts differ on any figure. Every figure but S is a fraction of a scale of 1 (the
 * path's length, the mean segment, a unit tangent), and reductions in another order change the
 * arc lengths in their last bits, so the difference is taken on that scale: a spread of 4e-6 after
 * the second reparametrization is a difference of segment lengths and carries their 1e-15. */
static PetscReal LayoutGap(const Figures *a, const Figures *b)
{
  const PetscReal *x = (const PetscReal *)a, *y = (const PetscReal *)b;
  PetscReal        gap = 0;

  for (size_t i = 0; i < sizeof *a / sizeof *x; i++) gap = PetscMax(gap, PetscAbsReal(x[i] - y[i]) / PetscMax(1, PetscMax(PetscAbsReal(x[i]), PetscAbsReal(y[i]))));
  return gap;
}

static PetscErrorCode TestGeometry(PetscInt dim)
{
  const char *geo = dim == 2 ? "r-z" : "3D ";
  Figures     F, F1;
  RoundOff    R, R1;
  PetscMPIInt size;

  PetscFunctionBeginUser;
  PetscCall(Measure(PETSC_COMM_WORLD, dim, world_layout, &F, &R));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s path length S = %.12e (fine table)\n", geo, (double)F.S));
  CheckSpacing(geo, &F);
  CheckImages(geo, &F);
  CheckTangents(geo, &F, &R);
  CheckRoundOff(geo, &R);
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  if (size > 1) {
    PetscReal gap;
    PetscCall(Measure(PETSC_COMM_SELF, dim, NULL, &F1, &R1));
    gap = LayoutGap(&F, &F1);
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &gap, 1, MPIU_REAL, MPI_MAX, PETSC_COMM_WORLD));
    Check((PetscBool)(gap <= 1e-12), "%s %d ranks = 1 rank on all %d figures above: max difference %.1e on their scale (need <= 1e-12)", geo, (int)size, (int)(sizeof F / sizeof F.S), (double)gap);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Runs call with errors returned, not printed: its code and its message. */
#define Refused(call, code, msg) \
  do { \
    PetscErrorCode ierr_; \
    char          *text_ = NULL; \
    PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL)); \
    ierr_ = (call); \
    PetscCall(PetscPopErrorHandler()); \
    PetscCall(PetscErrorMessage(ierr_, NULL, &text_)); \
    *(code) = ierr_; \
    PetscCall(PetscStrncpy(msg, text_ ? text_ : "", sizeof msg)); \
  } while (0)

/* n < 2, two coinciding images, a NaN, and a tangent between coinciding neighbours are refused
 * with an error naming what is wrong; n = 2 (one scratch vector) has nothing to move. */
static PetscErrorCode TestRefusals(void)
{
  Family        *f;
  Vec           *phi, *work;
  PetscReal      s[5], d;
  PetscErrorCode code;
  char           msg[256];
  PetscBool      same0, same1;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&f));
  PetscCall(FamilyCreate(PETSC_COMM_WORLD, 2, world_layout, f));
  PetscCall(VecDuplicateVecs(f->a, 5, &phi));
  PetscCall(VecDuplicateVecs(f->a, 3, &work));
  PetscCall(UnevenImages(f, 5, phi));
  Refused(PathReparametrize(&f->pm, PATH_CUBIC, 1, phi, work, s), &code, msg);
  Check((PetscBool)(code == PETSC_ERR_ARG_OUTOFRANGE && strstr(msg, "at least 2 images")), "one image refused: error %d (need %d), \"%s\"", (int)code, PETSC_ERR_ARG_OUTOFRANGE, msg);
  PetscCall(VecCopy(phi[3], work[1]));
  PetscCall(VecCopy(phi[4], work[2]));
  PetscCall(PathReparametrize(&f->pm, PATH_CUBIC, 2, phi + 3, work, s));
  PetscCall(VecEqual(phi[3], work[1], &same0));
  PetscCall(VecEqual(phi[4], work[2], &same1));
  PetscCall(DistanceTo(f, phi[3], f->z0 + TRAVEL, &d));
  Check((PetscBool)(same0 && same1 && PetscAbsReal(s[1] - d) <= 1e-14 * d), "two images, one scratch vector: both untouched, s[1] = %.10f, their distance %.10f", (double)s[1], (double)d);
  PetscCall(VecCopy(phi[2], phi[3]));
  Refused(PathReparametrize(&f->pm, PATH_LINEAR, 5, phi, work, s), &code, msg);
  Check((PetscBool)(code == PETSC_ERR_ARG_WRONG && strstr(msg, "images 2 and 3")), "coinciding images 2 and 3 refused: error %d (need %d), \"%s\"", (int)code, PETSC_ERR_ARG_WRONG, msg);
  PetscCall(VecCopy(phi[1], phi[3]));
  Refused(PathTangent(&f->pm, 5, phi, 2, work[0]), &code, msg);
  Check((PetscBool)(code == PETSC_ERR_ARG_WRONG && strstr(msg, "images 1 and 3")), "tangent between coinciding neighbours refused: error %d (need %d), \"%s\"", (int)code, PETSC_ERR_ARG_WRONG, msg);
  PetscCall(UnevenImages(f, 5, phi));
  PetscCall(VecSetValue(phi[1], 0, NAN, INSERT_VALUES));
  PetscCall(VecAssemblyBegin(phi[1]));
  PetscCall(VecAssemblyEnd(phi[1]));
  Refused(PathReparametrize(&f->pm, PATH_CUBIC, 5, phi, work, s), &code, msg);
  Check((PetscBool)(code == PETSC_ERR_FP && strstr(msg, "NaN")), "an image with a NaN refused: error %d (need %d), \"%s\"", (int)code, PETSC_ERR_FP, msg);
  PetscCall(VecDestroyVecs(3, &work));
  PetscCall(VecDestroyVecs(5, &phi));
  PetscCall(FamilyDestroy(f));
  PetscCall(PetscFree(f));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* w_k = prod_{m != k} (t - s_m)/(s_k - s_m): the polynomial through the n points at t */
static void Lagrange(PetscInt n, const PetscReal *s, PetscReal t, PetscScalar *w)
{
  for (PetscInt k = 0; k < n; k++) {
    w[k] = 1;
    for (PetscInt m = 0; m < n; m++)
      if (m != k) w[k] *= (t - s[m]) / (s[k] - s[m]);
  }
}

/* On 3 images not-a-knot's two conditions are one and on 4 they leave no freedom: the spline is
 * the parabola, the cubic, through all the images, in the old images' arc lengths. Lagrange's form
 * is an independent formula for it. */
static PetscErrorCode TestFewImages(void)
{
  Family   *f;
  Vec      *phi, *old, *work;
  PetscReal s[4], gap[2] = {0, 0};

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&f));
  PetscCall(FamilyCreate(PETSC_COMM_WORLD, 2, world_layout, f));
  PetscCall(VecDuplicateVecs(f->a, 4, &phi));
  PetscCall(VecDuplicateVecs(f->a, 4, &old));
  PetscCall(VecDuplicateVecs(f->a, 2, &work));
  for (PetscInt n = 3; n <= 4; n++) {
    PetscCall(UnevenImages(f, n, old));
    for (PetscInt i = 0; i < n; i++) PetscCall(VecCopy(old[i], phi[i]));
    PetscCall(PathReparametrize(&f->pm, PATH_CUBIC, n, phi, work, s));
    for (PetscInt j = 1; j < n - 1; j++) {
      PetscScalar w[4];
      PetscReal   d;
      Lagrange(n, s, (PetscReal)j / (n - 1) * s[n - 1], w);
      PetscCall(VecSet(f->b, 0));
      PetscCall(VecMAXPY(f->b, n, w, old));
      PetscCall(VecAXPY(f->b, -1.0, phi[j]));
      PetscCall(Norm(f, f->b, &d));
      gap[n - 3] = PetscMax(gap[n - 3], d / s[n - 1]);
    }
  }
  Check((PetscBool)(gap[0] <= 1e-14 && gap[1] <= 1e-14), "cubic on 3 and 4 images = the parabola and the cubic through them (Lagrange in s): max ||phi_j - P(j S/(n-1))|| / S = %.1e, %.1e (need <= 1e-14)", (double)gap[0], (double)gap[1]);
  PetscCall(VecDestroyVecs(2, &work));
  PetscCall(VecDestroyVecs(4, &old));
  PetscCall(VecDestroyVecs(4, &phi));
  PetscCall(FamilyDestroy(f));
  PetscCall(PetscFree(f));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* StringJoinPath on the translating sphere sampled finely (JOIN_STATES states, each about 0.5
 * apart in the metric: had any been dropped as a repeat, an image would lie on a chord across the
 * gap), with the ends' relaxations on either side (the sphere moving on by JOIN_EXTRA). */
#define JOIN_STATES 401
#define JOIN_ENDS   11
#define JOIN_EXTRA  1.0
#define JOIN_IMAGES 21
static PetscErrorCode FillKeep(Family *f, PetscInt n, PetscReal z, PetscReal dz, StateKeep *k)
{
  PetscFunctionBeginUser;
  PetscCall(StateKeepCreate(f->a, n, k));
  for (PetscInt i = 0; i < n; i++) PetscCall(Fill(f, z + dz * i, k->v[i], NULL));
  k->n = n;
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestJoinPath(void)
{
  Family   *f;
  StateKeep first, start, end;
  Vec      *phi;
  PetscReal s[JOIN_IMAGES], d01, shape = 0, spread, travel = TRAVEL + 2 * JOIN_EXTRA;
  PetscBool same = PETSC_TRUE;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&f));
  PetscCall(FamilyCreate(PETSC_COMM_WORLD, 2, world_layout, f));
  PetscCall(FillKeep(f, JOIN_STATES, f->z0, TRAVEL / (JOIN_STATES - 1), &first));
  PetscCall(FillKeep(f, JOIN_ENDS, f->z0, -JOIN_EXTRA / (JOIN_ENDS - 1), &start));
  PetscCall(FillKeep(f, JOIN_ENDS, f->z0 + TRAVEL, JOIN_EXTRA / (JOIN_ENDS - 1), &end));
  PetscCall(VecDuplicateVecs(f->a, JOIN_IMAGES, &phi));
  PetscCall(StringJoinPath(&f->pm, PATH_LINEAR, &start, &first, &end, JOIN_IMAGES, phi));
  PetscCall(SameEnds(JOIN_IMAGES, phi, start.v[JOIN_ENDS - 1], end.v[JOIN_ENDS - 1], &same));
  PetscCall(DistanceTo(f, first.v[0], f->z0 + TRAVEL / (JOIN_STATES - 1), &d01));
  PetscCall(Spread(f, JOIN_IMAGES, phi, s, &spread));
  for (PetscInt j = 1; j < JOIN_IMAGES - 1; j++) {
    PetscReal d;
    PetscCall(DistanceToPath(f, phi[j], f->z0 - JOIN_EXTRA + travel * j / (JOIN_IMAGES - 1), 2 * travel / (JOIN_IMAGES - 1), &d));
    shape = PetscMax(shape, d / s[JOIN_IMAGES - 1]);
  }
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "joined path: %d states %.3f apart, ends moved on by %g: length %.6f, shape %.2e, spread %.2e\n", JOIN_STATES, (double)d01, (double)JOIN_EXTRA, (double)s[JOIN_IMAGES - 1], (double)shape, (double)spread));
  Check(same, "joined path: its ends are the ends' last states, bit for bit");
  /* the chords between states ds apart sag by kappa ds^2 / 8, kappa about 0.5 per eps of travel
   * (FineTable): 1e-7 of the length here; a state dropped (the bug this catches) makes 0.28 */
  Check((PetscBool)(shape <= 1e-5), "joined path: every image on the path, max distance / length %.2e (need <= 1e-5)", (double)shape);
  Check((PetscBool)(spread <= 1e-2), "joined path: equal arc length, segment spread %.2e (need <= 1e-2)", (double)spread);
  PetscCall(VecDestroyVecs(JOIN_IMAGES, &phi));
  PetscCall(StateKeepDestroy(&first));
  PetscCall(StateKeepDestroy(&start));
  PetscCall(StateKeepDestroy(&end));
  PetscCall(FamilyDestroy(f));
  PetscCall(PetscFree(f));
  PetscFunctionReturn(PETSC_SUCCESS);
}

int main(int argc, char **argv)
{
  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(GridLayoutFromOptions(world_layout));
  for (PetscInt dim = 2; dim <= 3; dim++) PetscCall(TestGeometry(dim));
  PetscCall(TestFewImages());
  PetscCall(TestJoinPath());
  PetscCall(TestRefusals());
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%d passed, %d failed\n", counts.passed, counts.failed));
  PetscCall(PetscFinalize());
  return counts.failed ? 1 : 0;
}
