/* Options -> scene: reads the geometry, grid, scheme, model parameters and shapes, and checks
 * each against what the geometry allows, so bad input stops before any grid is built. */
#include "model/scene.h"
#include "base/options.h"
#include "base/grid.h"
#include "model/walls.h"
#include "model/gauss_modulus.h"
#include <string.h>

const char *const GeometryNames[]   = {"axisymmetric", "cartesian", NULL};
const char *const FDSchemeNames[]   = {"c4", "e2", "spectral", NULL};
const char *const QuadratureNames[] = {"midpoint", "corrected", NULL};
const char *const ShapeTypeNames[]  = {"sphere", "torus", "cylinder", "capsule", "plane", NULL};
const char *const AxisNames[]       = {"x", "y", "z", NULL};

#define USER_CHECK(cond, ...) PetscCheck(cond, comm, PETSC_ERR_USER_INPUT, __VA_ARGS__)

PetscErrorCode SceneGridFromOptions(MPI_Comm comm, Scene *s)
{
  PetscInt  idx, n;
  PetscReal v[3];
  PetscBool set;
  const char *what = s->dim == 2 ? "Lr,Lz" : "Lx,Ly,Lz";

  PetscFunctionBeginUser;
  PetscCall(OptGetChoice(comm, "-geometry", &idx, NULL));
  s->geometry = (Geometry)idx;
  s->dim      = s->geometry == GEOM_AXISYMMETRIC ? 2 : 3;
  what        = s->dim == 2 ? "Lr,Lz" : "Lx,Ly,Lz";
  for (int d = 0; d < 3; d++) s->domain[d] = 1, s->cells[d] = 1;
  /* the defaults are the geometry's (the key table's): a list like a given one */
  PetscCall(OptGetRealList(comm, "-domain", 3, v, &n, &set));
  {
    USER_CHECK(n == s->dim, "-domain: expected %s (%" PetscInt_FMT " numbers for geometry %s), got %" PetscInt_FMT, what, s->dim, GeometryNames[s->geometry], n);
    for (int d = 0; d < s->dim; d++) {
      USER_CHECK(v[d] > 0, "-domain: expected positive lengths, got %g", (double)v[d]);
      s->domain[d] = v[d];
    }
  }
  what = s->dim == 2 ? "nr,nz" : "nx,ny,nz";
  PetscCall(OptGetRealList(comm, "-cells", 3, v, &n, &set));
  {
    USER_CHECK(n == s->dim, "-cells: expected %s (%" PetscInt_FMT " integers for geometry %s), got %" PetscInt_FMT, what, s->dim, GeometryNames[s->geometry], n);
    for (int d = 0; d < s->dim; d++) {
      USER_CHECK(v[d] >= 1 && v[d] == (PetscReal)(PetscInt)v[d], "-cells: expected positive integers, got %g", (double)v[d]);
      s->cells[d] = (PetscInt)v[d];
    }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode ReadModel(MPI_Comm comm, Scene *s)
{
  PetscInt idx;
  char     buf[256];
  PetscBool set;

  PetscFunctionBeginUser;
  PetscCall(OptGetChoice(comm, "-fd", &idx, NULL));
  s->fd = (FDScheme)idx;
  PetscCall(OptGetReal(comm, "-skip_bulk", &s->skip_bulk, NULL));
  USER_CHECK(s->skip_bulk >= 0, "-skip_bulk: expected a threshold >= 0 (0: off), got %g", (double)s->skip_bulk);
  PetscCall(OptGetChoice(comm, "-quadrature", &idx, NULL));
  s->quadrature = (Quadrature)idx;
  PetscCall(OptGetReal(comm, "-kG", &s->kG, NULL));
  PetscCall(OptGetReal(comm, "-m", &s->m, NULL));
  for (int d = 0; d < 3; d++) s->symmetry[d] = PETSC_FALSE;
  PetscCall(OptGetString(comm, "-symmetry", buf, sizeof buf, &set));
  if (set && strcmp(buf, "none")) {
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
      if (s->geometry == GEOM_AXISYMMETRIC) {
        USER_CHECK(!strcmp(tok, "z"), "-symmetry: expected z in an axisymmetric scene (the axis adds no factor), got '%s'", tok);
        s->symmetry[1] = PETSC_TRUE;
      } else {
        int a = -1;
        for (int i = 0; i < 3; i++)
          if (!strcmp(tok, AxisNames[i])) a = i;
        USER_CHECK(a >= 0, "-symmetry: expected a list of x, y, z, got '%s'", tok);
        s->symmetry[a] = PETSC_TRUE;
      }
    }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode SceneReadCenter(MPI_Comm comm, const Scene *s, const char *key, const char *what, PetscReal c[3])
{
  PetscReal v[3];
  PetscInt  n;
  PetscBool set, axi = (PetscBool)(s->geometry == GEOM_AXISYMMETRIC);

  PetscFunctionBeginUser;
  for (int d = 0; d < 3; d++) c[d] = d < s->dim && !(axi && d == 0) ? 0.5 * s->domain[d] : 0;
  PetscCall(OptGetRealList(comm, key, 3, v, &n, &set));
  if (!set) PetscFunctionReturn(PETSC_SUCCESS);
  USER_CHECK(n == s->dim, "%s: expected %s, got %" PetscInt_FMT " numbers", key, axi ? "0,z" : "x,y,z", n);
  USER_CHECK(!axi || v[0] == 0, "%s: axisymmetric %s are centred on the axis: expected 0,z, got %g,%g", key, what, (double)v[0], (double)v[1]);
  for (int d = 0; d < s->dim; d++) c[d] = v[d];
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode ReadShape(MPI_Comm comm, Scene *s, PetscInt i, ShapeType type, Shape *sh)
{
  char      key[64];
  PetscReal v[3];
  PetscInt  n, idx;
  PetscBool set;
  PetscBool axi = (PetscBool)(s->geometry == GEOM_AXISYMMETRIC);

  PetscFunctionBeginUser;
  sh->type = type;
  sh->key  = i;
  snprintf(key, sizeof key, "-shape%" PetscInt_FMT "_center", i);
  PetscCall(SceneReadCenter(comm, s, key, "shapes", sh->center));
  snprintf(key, sizeof key, "-shape%" PetscInt_FMT "_radius", i);
  PetscInt nrad = type == SHAPE_TORUS ? 2 : 1;
  PetscCall(OptGetRealList(comm, key, 2, v, &n, &set)); /* the default is the type's */
  USER_CHECK(!set || type != SHAPE_PLANE, "%s: a plane has no radius", key);
  {
    USER_CHECK(n == nrad, "%s: expected %s for a %s, got %" PetscInt_FMT " numbers", key, nrad == 2 ? "R,r" : "one radius", ShapeTypeNames[type], n);
    for (int k = 0; k < n; k++) {
      USER_CHECK(v[k] > 0, "%s: expected positive radii, got %g", key, (double)v[k]);
      sh->radius[k] = v[k];
    }
  }
  snprintf(key, sizeof key, "-shape%" PetscInt_FMT "_length", i);
  PetscCall(OptGetReal(comm, key, &sh->length, &set));
  USER_CHECK(sh->length >= 0, "%s: expected a length >= 0, got %g", key, (double)sh->length);
  USER_CHECK(!set || type == SHAPE_CAPSULE, "%s: only a capsule has a length", key);
  snprintf(key, sizeof key, "-shape%" PetscInt_FMT "_modulation", i);
  PetscCall(OptGetRealList(comm, key, 2, v, &n, &set));
  if (set) {
    USER_CHECK(type == SHAPE_CYLINDER || type == SHAPE_CAPSULE, "%s: only a cylinder or a capsule has a radius modulation", key);
    USER_CHECK(n == 2 && v[0] >= 0 && v[0] < 1 && v[1] > 0, "%s: expected amplitude,wavelength with 0 <= amplitude < 1 and wavelength > 0", key);
    sh->modulation[0] = v[0], sh->modulation[1] = v[1];
  }
  snprintf(key, sizeof key, "-shape%" PetscInt_FMT "_axis", i);
  PetscCall(OptGetChoice(comm, key, &idx, &set));
  USER_CHECK(!set || type != SHAPE_SPHERE, "%s: a sphere has no axis", key);
  USER_CHECK(!axi || idx == 2, "%s: axisymmetric shapes have the z axis, got '%s'", key, AxisNames[idx]);
  sh->axis = axi ? 1 : idx; /* grid direction of the axis: z is direction 1 in (r, z) */
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* -shapes_blend K: a neck of the smooth union drawn where shapes come within K of each other, a
 * start for a path that has no merge to find it (a vesicle and a flat membrane). */
static PetscErrorCode ReadBlend(MPI_Comm comm, Scene *s)
{
  PetscBool set;

  PetscFunctionBeginUser;
  s->blend = 0;
  PetscCall(OptGetReal(comm, "-shapes_blend", &s->blend, &set));
  if (!set) PetscFunctionReturn(PETSC_SUCCESS);
  USER_CHECK(s->blend >= 0 && s->blend < PETSC_MAX_REAL, "-shapes_blend: expected a width >= 0 (eps), got %g", (double)s->blend);
  USER_CHECK(s->nshapes >= 2, "-shapes_blend: joins shapes, expected two or more (-shape1_type ...)");
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* -noise a[,seed]: only for a field from shapes, since a restart or an -init file already holds
 * whatever perturbation its run started from (a restart reads -noise back from run.opts). */
static PetscErrorCode ReadNoise(MPI_Comm comm, Scene *s)
{
  PetscReal v[2];
  PetscInt  n;
  PetscBool set;

  PetscFunctionBeginUser;
  s->noise = 0, s->noise_seed = 1;
  PetscCall(OptGetRealList(comm, "-noise", 2, v, &n, &set));
  if (!set) PetscFunctionReturn(PETSC_SUCCESS);
  USER_CHECK(n >= 1, "-noise: missing value, expected a[,seed]");
  USER_CHECK(v[0] >= 0 && v[0] < PETSC_MAX_REAL, "-noise: expected an amplitude >= 0, got %g", (double)v[0]);
  /* 2^53: every integer below it is exact in a double, so the seed is the one written */
  USER_CHECK(n < 2 || (v[1] >= 0 && v[1] < 9007199254740992.0 && v[1] == PetscFloorReal(v[1])), "-noise: expected an integer seed >= 0, got %g", (double)v[1]);
  USER_CHECK(!s->init[0], "-noise: perturbs a field built from shapes, not an -init file");
  s->noise = v[0];
  if (n == 2) s->noise_seed = (PetscInt64)v[1];
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* -run DIR: the scene is the run's (its run.opts, which the entry point reads first) and the field
 * its final state (final.h5 of relax; saddle.h5 of a climbing string): the run's own initial field
 * (its shapes, noise, -init) is not this one's. */
static PetscErrorCode ReadRun(MPI_Comm comm, Scene *s, PetscBool *run)
{
  char        dir[PETSC_MAX_PATH_LEN], path[PETSC_MAX_PATH_LEN];
  PetscBool   set;
  const char *fields[] = {"final.h5", "saddle.h5"};

  PetscFunctionBeginUser;
  PetscCall(OptGetString(comm, "-run", dir, sizeof dir, &set));
  *run = set;
  if (!set) PetscFunctionReturn(PETSC_SUCCESS);
  for (int k = 0; k < 2 && set; k++) {
    FILE *fp;
    PetscCall(PetscSNPrintf(path, sizeof path, "%s/%s", dir, fields[k]));
    if ((fp = fopen(path, "r"))) fclose(fp), set = PETSC_FALSE;
  }
  USER_CHECK(!set, "-run: '%s' holds no final state (final.h5 of relax, or saddle.h5 of string -climb)", dir);
  PetscCall(PetscStrncpy(s->init, path, sizeof s->init));
  s->nshapes = 0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode SceneFromOptions(MPI_Comm comm, Scene *s)
{
  char      key[64];
  PetscBool set, run;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(s, sizeof *s));
  PetscCall(SceneGridFromOptions(comm, s));
  PetscCall(GridLayoutFromOptions(s->layout));
  PetscCall(ReadModel(comm, s));
  for (PetscInt i = 0; i < VESICLE_MAX_SHAPES; i++) {
    PetscInt idx;
    snprintf(key, sizeof key, "-shape%" PetscInt_FMT "_type", i);
    PetscCall(OptGetChoice(comm, key, &idx, &set));
    if (!set) continue;
    PetscCall(ReadShape(comm, s, i, (ShapeType)idx, &s->shapes[s->nshapes++]));
  }
  PetscCall(OptGetString(comm, "-init", s->init, sizeof s->init, &set));
  USER_CHECK(!set || s->init[0], "-init: missing value, expected FILE.h5");
  PetscCall(ReadRun(comm, s, &run));
  USER_CHECK(!(s->init[0] && s->nshapes), "-init: the field comes either from -init or from shapes, not both");
  /* a string's first path may come from its own files instead (path/first_path.c reads them) */
  PetscCall(PetscOptionsHasName(NULL, NULL, "-init_path", &set));
  USER_CHECK(s->init[0] || s->nshapes || set, "no initial field: give shapes (-shape0_type sphere ...) or -init FILE.h5 (string: -init_path)");
  if (!run) PetscCall(ReadBlend(comm, s));
  if (!run) PetscCall(ReadNoise(comm, s));
  PetscCall(WallsFromOptions(comm, s));
  PetscCall(GaussModulusFromOptions(comm, s));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscReal SceneSymmetryFactor(const Scene *s)
{
  PetscReal f = 1;
  for (int d = 0; d < 3; d++)
    if (s->symmetry[d]) f *= 2;
  return f;
}
