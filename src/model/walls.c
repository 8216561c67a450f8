/* Solid walls: which faces and substrates are solid, the distance to the nearest, and the two
 * profiles of the wall energy on a grid. A face that is not solid stays a mirror, and a scene
 * without walls makes no profile, so it pays nothing for them. */
#include "model/walls.h"
#include "model/shapes.h"
#include <string.h>

const char *const SubstrateTypeNames[] = {"plane", "sphere", "cylinder", NULL};

#define USER_CHECK(cond, ...) PetscCheck(cond, comm, PETSC_ERR_USER_INPUT, __VA_ARGS__)

/* -wall r1,z0 (r-z) or x0,...,z1 (3D): the faces that are solid. */
static PetscErrorCode ReadFaces(MPI_Comm comm, Scene *s)
{
  char        buf[256];
  PetscBool   set;
  const char *names = s->dim == 2 ? "r1, z0, z1" : "x0, x1, y0, y1, z0, z1";
  const char *axes  = s->dim == 2 ? "rz" : "xyz";

  PetscFunctionBeginUser;
  PetscCall(OptGetString(comm, "-wall", buf, sizeof buf, &set));
  if (!set || !strcmp(buf, "none")) PetscFunctionReturn(PETSC_SUCCESS);
  char *save = NULL;
  for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
    const char *a = strlen(tok) == 2 ? strchr(axes, tok[0]) : NULL;
    USER_CHECK(a && (tok[1] == '0' || tok[1] == '1'), "-wall: expected a list of %s, got '%s'", names, tok);
    int d = (int)(a - axes), hi = tok[1] == '1';
    USER_CHECK(!(s->dim == 2 && d == 0 && !hi), "-wall: r0 is the axis, not a wall");
    USER_CHECK(hi || !s->symmetry[d], "-wall: %s is a symmetry plane (-symmetry %c), which stays a mirror", tok, s->dim == 2 ? "rz"[d] : "xyz"[d]);
    s->walls.solid[d][hi] = PETSC_TRUE;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode ReadSubstrate(MPI_Comm comm, Scene *s, PetscInt i, SubstrateType type, Substrate *sb)
{
  char      key[64];
  PetscReal v[3];
  PetscInt  n, idx;
  PetscBool set, axi = (PetscBool)(s->geometry == GEOM_AXISYMMETRIC);
  Shape    *b = &sb->body;

  PetscFunctionBeginUser;
  sb->type = type, sb->key = i;
  b->type  = type == SUBSTRATE_CYLINDER ? SHAPE_CYLINDER : SHAPE_SPHERE;
  b->key   = i;
  snprintf(key, sizeof key, "-substrate%" PetscInt_FMT "_center", i);
  PetscCall(SceneReadCenter(comm, s, key, "substrates", b->center));
  snprintf(key, sizeof key, "-substrate%" PetscInt_FMT "_radius", i);
  PetscCall(OptGetReal(comm, key, &b->radius[0], &set));
  USER_CHECK(!set || type != SUBSTRATE_PLANE, "%s: a plane has no radius", key);
  USER_CHECK(b->radius[0] > 0, "%s: expected a positive radius, got %g", key, (double)b->radius[0]);
  snprintf(key, sizeof key, "-substrate%" PetscInt_FMT "_axis", i);
  PetscCall(OptGetChoice(comm, key, &idx, &set));
  USER_CHECK(!set || type == SUBSTRATE_CYLINDER, "%s: only a cylinder has an axis", key);
  USER_CHECK(!axi || idx == 2, "%s: axisymmetric substrates have the z axis, got '%s'", key, AxisNames[idx]);
  b->axis = axi ? 1 : idx;
  snprintf(key, sizeof key, "-substrate%" PetscInt_FMT "_normal", i);
  PetscCall(OptGetRealList(comm, key, 3, v, &n, &set));
  USER_CHECK(!set || type == SUBSTRATE_PLANE, "%s: only a plane has a normal", key);
  USER_CHECK(n == s->dim, "%s: expected %s, got %" PetscInt_FMT " numbers", key, axi ? "0,1 or 0,-1" : "nx,ny,nz", n);
  PetscReal nn = 0;
  for (int d = 0; d < s->dim; d++) nn += v[d] * v[d];
  USER_CHECK(nn > 0, "%s: expected a nonzero normal", key);
  USER_CHECK(!axi || v[0] == 0, "%s: an axisymmetric plane is normal to the axis: expected 0,1 or 0,-1, got %g,%g", key, (double)v[0], (double)v[1]);
  for (int d = 0; d < s->dim; d++) sb->normal[d] = v[d] / PetscSqrtReal(nn);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The wall keys other than the faces and substrates say nothing without a wall. */
static PetscErrorCode ReadParameters(MPI_Comm comm, Scene *s)
{
  Walls      *w = &s->walls;
  PetscBool   set[4];
  const char *keys[4] = {"-adhesion", "-adhesion_range", "-wall_gap", "-wall_stiffness"};
  PetscReal   hmax    = 0;

  PetscFunctionBeginUser;
  for (int d = 0; d < s->dim; d++) hmax = PetscMax(hmax, s->domain[d] / s->cells[d]);
  PetscCall(OptGetReal(comm, "-adhesion", &w->W, &set[0]));
  PetscCall(OptGetReal(comm, "-adhesion_range", &w->range, &set[1]));
  PetscCall(OptGetReal(comm, "-wall_gap", &w->gap, &set[2]));
  PetscCall(OptGetReal(comm, "-wall_stiffness", &w->stiffness, &set[3]));
  for (int k = 0; k < 4; k++) USER_CHECK(w->on || !set[k], "%s: the scene has no solid wall (give -wall or -substrate0_type)", keys[k]);
  if (!w->on) PetscFunctionReturn(PETSC_SUCCESS); /* the defaults of a scene of mirrors are unused */
  USER_CHECK(w->W >= 0 && w->W < PETSC_MAX_REAL, "-adhesion: expected W >= 0, got %g", (double)w->W);
  USER_CHECK(w->range > 0 && w->range >= hmax, "-adhesion_range: expected a range at least the grid spacing %g, got %g", (double)hmax, (double)w->range);
  USER_CHECK(w->gap >= 0 && w->gap < PETSC_MAX_REAL, "-wall_gap: expected a gap >= 0, got %g", (double)w->gap);
  USER_CHECK(w->stiffness > 0 && w->stiffness < PETSC_MAX_REAL, "-wall_stiffness: expected a stiffness > 0, got %g", (double)w->stiffness);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode WallsFromOptions(MPI_Comm comm, Scene *s)
{
  char      key[64];
  PetscBool set;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&s->walls, sizeof s->walls));
  PetscCall(ReadFaces(comm, s));
  for (PetscInt i = 0; i < VESICLE_MAX_SHAPES; i++) {
    PetscInt idx;
    snprintf(key, sizeof key, "-substrate%" PetscInt_FMT "_type", i);
    PetscCall(OptGetChoice(comm, key, &idx, &set));
    if (!set) continue;
    PetscCall(ReadSubstrate(comm, s, i, (SubstrateType)idx, &s->walls.sub[s->walls.nsub++]));
  }
  for (int d = 0; d < 3; d++) s->walls.on = (PetscBool)(s->walls.on || s->walls.solid[d][0] || s->walls.solid[d][1]);
  s->walls.on = (PetscBool)(s->walls.on || s->walls.nsub > 0);
  PetscCall(ReadParameters(comm, s));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscReal SubstrateDistance(const Substrate *sb, PetscBool axi, const PetscReal x[3])
{
  if (sb->type != SUBSTRATE_PLANE) return -ShapeDistance(&sb->body, axi, x);
  PetscReal d = 0;
  for (int k = 0; k < (axi ? 2 : 3); k++) d += sb->normal[k] * (x[k] - sb->body.center[k]);
  return d;
}

PetscReal WallsDistance(const Scene *s, const PetscReal x[3])
{
  const Walls *w = &s->walls;
  PetscReal    d = PETSC_MAX_REAL;
  PetscBool    axi = (PetscBool)(s->geometry == GEOM_AXISYMMETRIC);

  for (int k = 0; k < s->dim; k++) {
    if (w->solid[k][0]) d = PetscMin(d, x[k]);
    if (w->solid[k][1]) d = PetscMin(d, s->domain[k] - x[k]);
  }
  for (PetscInt i = 0; i < w->nsub; i++) d = PetscMin(d, SubstrateDistance(&w->sub[i], axi, x));
  return d;
}

/* (1 + tanh x) / 2 */
static inline PetscReal Step(PetscReal x)
{
  return 0.5 * (1 + PetscTanhReal(x));
}

static inline PetscReal Sech2(PetscReal x)
{
  PetscReal c = PetscCoshReal(x);
  return 1 / (c * c);
}

/* The well's height: 1 over the overlap of sech^2(s / range) with the area density of a flat
 * tanh profile centred on it, so that a flat membrane bound at the well's centre gains exactly W
 * per unit area (trapezoids over +-40 eps, far beyond both tails). */
static PetscReal WellNorm(PetscReal range)
{
  const PetscInt  n  = 16000;
  const PetscReal ds = 80.0 / n;
  PetscReal       sum = 0;
  for (PetscInt i = 0; i <= n; i++) {
    PetscReal s = -40 + i * ds, b = 1 - PetscSqr(PetscTanhReal(s / PETSC_SQRT2));
    sum += (i == 0 || i == n ? 0.5 : 1) * Sech2(s / range) * WALL_AREA_C * b * b * ds;
  }
  return 1 / sum;
}

PetscErrorCode WallFieldCreate(const Scene *s, Grid *grid, WallField *wf)
{
  const Walls *w = &s->walls;
  PetscScalar *h, *g;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(wf, sizeof *wf));
  if (!w->on) PetscFunctionReturn(PETSC_SUCCESS);
  const PetscReal norm = WellNorm(w->range), centre = w->gap + WALL_OFFSET;
  wf->W = w->W, wf->K = w->stiffness;
  PetscCall(DMCreateGlobalVector(grid->da, &wf->h));
  PetscCall(VecDuplicate(wf->h, &wf->g));
  PetscCall(VecGetArray(wf->h, &h));
  PetscCall(VecGetArray(wf->g, &g));
  for (PetscInt k = 0; k < grid->xm[2]; k++)
    for (PetscInt j = 0; j < grid->xm[1]; j++)
      for (PetscInt i = 0; i < grid->xm[0]; i++) {
        PetscReal x[3] = {grid->x[0][i], grid->x[1][j], grid->dim == 3 ? grid->x[2][k] : 0};
        PetscReal d    = WallsDistance(s, x);
        PetscInt  n    = i + grid->xm[0] * (j + grid->xm[1] * k);
        h[n]           = Step((w->gap - d) / WALL_EDGE);
        g[n]           = norm * Sech2((d - centre) / w->range);
      }
  PetscCall(VecRestoreArray(wf->h, &h));
  PetscCall(VecRestoreArray(wf->g, &g));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode WallFieldDestroy(WallField *wf)
{
  PetscFunctionBeginUser;
  PetscCall(VecDestroy(&wf->h));
  PetscCall(VecDestroy(&wf->g));
  PetscFunctionReturn(PETSC_SUCCESS);
}
