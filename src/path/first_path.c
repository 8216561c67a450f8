/* The string's options and its first path: field files (a relax run's snapshots) or the built-in
 * k_G = 0 merge of the scene's shapes, joined to the ends' relaxations and re-sampled at equal arc
 * length. A path of two states alone is their linear interpolation, whose middle images have two
 * interfaces: warned. */
#include "path/first_path.h"
#include "path/string_method.h"
#include "base/options.h"
#include "model/field_io.h"
#include "model/shapes.h"
#include "model/topology.h"
#include "model/model.h"
#include "step/flow.h"
#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

const char *const StringEndsNames[] = {"relax", "free", "fixed", NULL};

#define USER_CHECK(cond, ...) PetscCheck(cond, comm, PETSC_ERR_USER_INPUT, __VA_ARGS__)
#define MAX_FILES 4096

static int CompareNames(const void *a, const void *b)
{
  return strcmp(*(char *const *)a, *(char *const *)b);
}

/* A relax folder's snapshots in step order (their names sort so), then its final state; one
 * name per line in list. Rank 0 only. */
static int ListFolder(const char *dir, char *list, size_t len, int *count)
{
  DIR           *d = opendir(dir);
  struct dirent *e;
  char         **names = NULL, path[2 * PETSC_MAX_PATH_LEN + 16];
  int            n = 0, cap = 0;
  struct stat    sb;

  *count = 0, list[0] = 0;
  if (!d) return 1;
  while ((e = readdir(d))) {
    size_t l = strlen(e->d_name);
    if (strncmp(e->d_name, "snap_", 5) || l < 8 || strcmp(e->d_name + l - 3, ".h5")) continue;
    if (n == cap) {
      char **t = realloc(names, (size_t)(cap = cap ? 2 * cap : 64) * sizeof *names);
      if (!t) break;
      names = t;
    }
    names[n++] = strdup(e->d_name);
  }
  closedir(d);
  if (n) qsort(names, (size_t)n, sizeof *names, CompareNames);
  for (int i = 0; i < n; i++) {
    snprintf(path, sizeof path, "%.*s/%.*s\n", PETSC_MAX_PATH_LEN, dir, PETSC_MAX_PATH_LEN, names[i]);
    if (strlen(list) + strlen(path) < len) strcat(list, path), (*count)++;
    free(names[i]);
  }
  free(names);
  snprintf(path, sizeof path, "%.*s/final.h5", PETSC_MAX_PATH_LEN, dir);
  if (!stat(path, &sb) && strlen(list) + strlen(path) + 1 < len) strcat(list, path), strcat(list, "\n"), (*count)++;
  return 0;
}

/* -init_path: a comma-separated list of files, or one folder; rank 0 lists, every rank checks. */
static PetscErrorCode ResolveFiles(MPI_Comm comm, const Scene *s, const char *value, StringOptions *o)
{
  PetscMPIInt rank;
  size_t      len = (size_t)MAX_FILES * 256;
  char       *list, *tok, *save = NULL;
  int         count = 0, isdir = 0;
  struct stat sb;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCall(PetscCalloc1(len, &list));
  if (!rank) {
    isdir = !strchr(value, ',') && !stat(value, &sb) && S_ISDIR(sb.st_mode);
    if (isdir) ListFolder(value, list, len, &count);
    else {
      PetscCall(PetscStrncpy(list, value, len));
      for (char *c = list; *c; c++)
        if (*c == ',') *c = '\n';
    }
  }
  PetscCallMPI(MPI_Bcast(&isdir, 1, MPI_INT, 0, comm));
  PetscCallMPI(MPI_Bcast(list, (PetscMPIInt)len, MPI_CHAR, 0, comm));
  /* the names into o->files (StringOptionsDestroy frees them, also after an error below) */
  PetscInt count_lines = 0;
  for (char *c = list; *c; c++) count_lines += *c == '\n';
  PetscCall(PetscMalloc1(count_lines + 1, &o->files));
  for (tok = strtok_r(list, "\n", &save); tok; tok = strtok_r(NULL, "\n", &save)) PetscCall(PetscStrncpy(o->files[o->nfiles++], tok, PETSC_MAX_PATH_LEN));
  PetscCall(PetscFree(list));
  USER_CHECK(!isdir || o->nfiles > 0, "-init_path: the folder '%s' holds no snap_*.h5 or final.h5 (expected a vesicle relax folder, or a comma-separated list of field files)", value);
  USER_CHECK(o->nfiles >= 2, "-init_path: expected at least 2 field files along the path (a comma-separated list, or a relax folder with snapshots), got %d", (int)o->nfiles);
  for (PetscInt i = 0; i < o->nfiles; i++) PetscCall(FieldCheck(comm, s, "-init_path", o->files[i], "phi"));
  if (o->nfiles == 2) PetscCall(PetscFPrintf(comm, stderr, "string: warning: -init_path gives two states: the images between them are their linear interpolation, with two interfaces and the wrong area (ghost states); a physical path (a relax run's snapshots) starts far better\n"));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The direction shape k moves by when the pair is drawn apart (unit, in the scene's coordinates):
 * two shapes along the line between their centres, away from each other; one shape away from the
 * symmetry plane its centre is off (its mirror image moves the other way). Zero: no pair. */
static void ApartDirection(const Scene *s, PetscInt k, PetscReal dir[3])
{
  PetscInt  dim = s->geometry == GEOM_AXISYMMETRIC ? 2 : 3, planes = 0, along = -1;
  PetscReal len = 0;

  dir[0] = dir[1] = dir[2] = 0;
  if (s->nshapes == 2) {
    for (PetscInt d = 0; d < 3; d++) dir[d] = s->shapes[k].center[d] - s->shapes[1 - k].center[d], len += dir[d] * dir[d];
    for (PetscInt d = 0; d < 3 && len > 0; d++) dir[d] /= PetscSqrtReal(len);
    return;
  }
  if (s->nshapes != 1) return;
  for (PetscInt d = 0; d < dim; d++) {
    PetscInt c = s->geometry == GEOM_AXISYMMETRIC ? (d == 0 ? -1 : 1) : d; /* r-z: the axis has no plane */
    if (c >= 0 && s->symmetry[d] && s->shapes[0].center[c] > 0) planes++, along = c;
  }
  if (planes == 1) dir[along] = 1;
}

/* -init_apart d1,d2,...: the pair drawn apart by each distance (largest first) before the path. */
static PetscErrorCode ReadApart(MPI_Comm comm, const Scene *s, StringOptions *o)
{
  PetscBool set;
  PetscReal dir[3];

  PetscFunctionBeginUser;
  PetscCall(OptGetRealList(comm, "-init_apart", STRING_MAX_APART, o->apart, &o->napart, &set));
  if (!set) PetscFunctionReturn(PETSC_SUCCESS);
  for (PetscInt i = 0; i < o->napart; i++) {
    USER_CHECK(o->apart[i] > 0, "-init_apart: expected distances > 0 (eps), got %g", (double)o->apart[i]);
    USER_CHECK(!i || o->apart[i] < o->apart[i - 1], "-init_apart: expected decreasing distances (the path runs from the farthest pair to the merge), got %g after %g", (double)o->apart[i], (double)o->apart[i - 1]);
  }
  ApartDirection(s, 0, dir);
  USER_CHECK(dir[0] != 0 || dir[1] != 0 || dir[2] != 0, "-init_apart: expected a pair to draw apart: two shapes with different centres, or one shape off one symmetry plane (its mirror image the other)");
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StringOptionsFromOptions(MPI_Comm comm, const Scene *s, StringOptions *o)
{
  PetscInt  idx;
  PetscBool set;
  char      value[PETSC_MAX_PATH_LEN * 4];

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(o, sizeof *o));
  PetscCall(OptGetInt(comm, "-images", &o->images, NULL));
  USER_CHECK(o->images >= 3, "-images: a string needs at least 3 images, got %d", (int)o->images);
  USER_CHECK(o->images <= 1000, "-images: expected at most 1000 images, got %d", (int)o->images);
  PetscCall(OptGetChoice(comm, "-reparam", &idx, NULL));
  o->interp = (PathInterp)idx;
  PetscCall(OptGetChoice(comm, "-string_ends", &idx, NULL));
  o->ends     = (StringEnds)idx;
  o->fix_ends = (PetscBool)(o->ends != STRING_ENDS_FREE);
  PetscCall(OptGetReal(comm, "-string_ends_rtol", &o->ends_rtol, NULL));
  USER_CHECK(o->ends_rtol > 0 && o->ends_rtol < 1, "-string_ends_rtol: expected a fraction of the first residual in (0, 1), got %g", (double)o->ends_rtol);
  PetscCall(OptGetInt(comm, "-string_ends_steps", &o->ends_steps, NULL));
  USER_CHECK(o->ends_steps >= 1, "-string_ends_steps: expected a number of steps >= 1, got %d", (int)o->ends_steps);
  PetscCall(OptGetBool(comm, "-string_ends_newton", &o->ends_newton, NULL));
  USER_CHECK(!o->ends_newton || o->ends == STRING_ENDS_RELAX, "-string_ends_newton: the ends are relaxed by Newton only with -string_ends relax, got %s", StringEndsNames[o->ends]);
  PetscCall(OptGetBool(comm, "-climb", &o->climb, NULL));
  PetscCall(OptGetBool(comm, "-string_upwind", &o->upwind, NULL));
  PetscCall(OptGetChoice(comm, "-string_tangent", &o->tangent, NULL));
  /* measured on the demo's string (tools/bench_string.py): 200 converged in 324 iterations, 1000
   * in 224 but with a residual that stalled near 1e-1 for 100 iterations before the climb */
  PetscCall(OptGetReal(comm, "-climb_rtol", &o->climb_rtol, NULL));
  USER_CHECK(o->climb_rtol > 0 && o->climb_rtol <= 1, "-climb_rtol: expected a fraction of the first residual in (0, 1], got %g", (double)o->climb_rtol);
  PetscCall(ProteinUnitsFromOptions(comm, &o->units));
  PetscCall(OptGetInt(comm, "-init_merge_steps", &o->merge_steps, NULL));
  PetscCall(OptGetReal(comm, "-init_merge_rtol", &o->merge_rtol, NULL));
  USER_CHECK(o->merge_rtol > 0 && o->merge_rtol < 1, "-init_merge_rtol: expected a fraction in (0, 1), got %g", (double)o->merge_rtol);
  USER_CHECK(o->merge_steps >= 1, "-init_merge_steps: expected a number of steps >= 1, got %d", (int)o->merge_steps);
  PetscCall(OptGetString(comm, "-init_path", value, sizeof value, &set));
  USER_CHECK(!s->init[0], "-init: a string starts from -init_path (files along the path) or from the scene's shapes; expected -init_path");
  if (set) PetscCall(ResolveFiles(comm, s, value, o));
  PetscCall(ReadApart(comm, s, o));
  if (!set || o->napart) PetscCall(ShapesCheckInside(comm, s));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StringOptionsDestroy(StringOptions *o)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(o->files));
  o->nfiles = 0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* States closer than round-off to the one before (a converged run's last snapshots) would leave
 * the arc length without a parameter there: dropped, the last state kept. */
static PetscErrorCode DropRepeats(const Metric *pm, PetscInt *k, Vec *v)
{
  PetscReal *d, total = 0;
  PetscInt   m = 1;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(*k, &d));
  for (PetscInt i = 1; i < *k; i++) {
    PetscCall(VecWAXPY(v[*k], -1.0, v[i - 1], v[i]));
    PetscCall(pm->inner(pm->ctx, v[*k], v[*k], &d[i]));
    d[i] = PetscSqrtReal(d[i]), total += d[i];
  }
  PetscReal since = 0;
  for (PetscInt i = 1; i < *k; i++) {
    since += d[i]; /* distance from the last state kept, along the path */
    if (since > 1e-9 * total || i == *k - 1) {
      if (since <= 1e-9 * total) m--; /* the last state replaces a kept one too close to it */
      PetscCall(VecCopy(v[i], v[m]));
      m++, since = 0;
    }
  }
  *k = m;
  PetscCall(PetscFree(d));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StringApartState(const Scene *s, PetscReal distance, Grid *g, Vec v)
{
  Scene t = *s;

  PetscFunctionBeginUser;
  t.blend = 0; /* the pair apart, not joined by a drawn neck */
  for (PetscInt k = 0; k < s->nshapes; k++) {
    PetscReal dir[3];
    ApartDirection(s, k, dir);
    /* two shapes share the distance; one shape moves half of it, its mirror image the rest */
    for (PetscInt d = 0; d < 3; d++) t.shapes[k].center[d] += 0.5 * distance * dir[d];
  }
  PetscCall(ShapesFillField(&t, g, v));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The pair of the scene drawn apart by each -init_apart distance into v[0 .. napart). */
static PetscErrorCode ApartStates(const Scene *s, const StringOptions *o, Grid *g, Vec *v)
{
  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < o->napart; i++) PetscCall(StringApartState(s, o->apart[i], g, v[i]));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The k states v after the -init_apart pairs, repeats dropped, into first (allocated here). */
static PetscErrorCode Collect(const Scene *s, const StringOptions *o, Grid *g, const Metric *pm, PetscInt k, Vec *v, StateKeep *first)
{
  PetscInt m = o->napart + k;

  PetscFunctionBeginUser;
  PetscCall(StateKeepCreate(v[0], m + 1, first)); /* one spare for DropRepeats */
  PetscCall(ApartStates(s, o, g, first->v));
  for (PetscInt i = 0; i < k; i++) PetscCall(VecCopy(v[i], first->v[o->napart + i]));
  PetscCall(DropRepeats(pm, &m, first->v));
  first->n = m;
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode FromFiles(const Scene *s, const StringOptions *o, Grid *g, const Metric *pm, Vec like, StateKeep *first)
{
  Vec *v;

  PetscFunctionBeginUser;
  PetscCall(VecDuplicateVecs(like, o->nfiles, &v));
  for (PetscInt i = 0; i < o->nfiles; i++) PetscCall(FieldRead(g, o->files[i], "phi", v[i]));
  PetscCall(Collect(s, o, g, pm, o->nfiles, v, first));
  PetscCall(VecDestroyVecs(o->nfiles, &v));
  PetscFunctionReturn(PETSC_SUCCESS);
}

#define MERGE_KEEP 256
#define MERGE_DT   50 /* the linearized step, exact constraints: measured on the R = 20 merge (input/dumbbell_merge.opts) */

PetscErrorCode StateKeepCreate(Vec like, PetscInt cap, StateKeep *k)
{
  PetscFunctionBeginUser;
  PetscCheck(cap >= 2, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "a state keeper needs room for at least 2 states, got %" PetscInt_FMT, cap);
  k->n = 0, k->cap = cap, k->stride = 1, k->last = -1;
  PetscCall(VecDuplicateVecs(like, cap, &k->v));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StateKeepAdd(StateKeep *k, PetscInt step, Vec phi)
{
  PetscFunctionBeginUser;
  if (step % k->stride) PetscFunctionReturn(PETSC_SUCCESS);
  if (k->n == k->cap) { /* every other state goes, the interval doubles */
    for (PetscInt i = 1; i < k->cap / 2; i++) PetscCall(VecCopy(k->v[2 * i], k->v[i]));
    k->n = k->cap / 2, k->stride *= 2;
  }
  if (step % k->stride) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(VecCopy(phi, k->v[k->n++]));
  k->last = step;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StateKeepEnd(StateKeep *k, PetscInt step, Vec phi)
{
  PetscFunctionBeginUser;
  if (k->last != step) PetscCall(VecCopy(phi, k->v[k->n == k->cap ? k->n - 1 : k->n++]));
  k->last = step;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StateKeepDestroy(StateKeep *k)
{
  PetscFunctionBeginUser;
  if (k->v) PetscCall(VecDestroyVecs(k->cap, &k->v));
  k->n = k->cap = 0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The k_G = 0 merge of the scene's shapes under both constraints (exact), its states kept at an
 * interval that doubles whenever MERGE_KEEP are held, by the linearized step at dt MERGE_DT: a path from the touching pair to the
 * dumbbell, stopped once one component is left and the residual has fallen to merge_rtol of its
 * peak after the merge (the neck's widening is slow; the end's relaxation finishes it). */
static PetscErrorCode FromMerge(MPI_Comm comm, const Scene *s, const StringOptions *o, const StepOptions *so, Grid *g, const Metric *pm, Vec like, StateKeep *first)
{
  Scene       s0 = *s;
  Model       m;
  StepContext ctx;
  Image       im;
  StateKeep   keep;
  PetscInt    ncomp = 2, step;
  PetscReal   peak = 0;
  double      t0 = MPI_Wtime(), last = t0;
  StepOptions mo = *so;
  ConstraintOptions co;

  PetscFunctionBeginUser;
  /* one merge whatever the string's own step: the same first path for every step variant */
  s0.kG = 0, s0.kG_field.on = PETSC_FALSE, mo.method = &StepLinearized, mo.dt = MERGE_DT, mo.anderson = 0;
  PetscCall(ModelCreateOnGrid(g, &s0, &m));
  PetscCall(StepContextCreate(&m.em, &mo, "string", &ctx));
  PetscCall(ImageCreate(ctx.R, 0, &im));
  PetscCall(ShapesFillField(s, g, im.phi));
  PetscCall(StepEvaluate(&ctx, &im));
  im.con.area = im.con.volume = PETSC_TRUE, im.con.method = CONSTRAINT_PROJECTION;
  im.con.A0 = im.e.A, im.con.V0 = im.e.V;
  /* a centroid the string holds is held in the merge too: no symmetry plane keeps the pair in place */
  PetscCall(ConstraintOptionsFromOptions(comm, &co));
  PetscCall(ConstraintsSetCentroid(comm, &im.con, &co, s, &im.e));
  PetscCall(StateKeepCreate(like, MERGE_KEEP, &keep));
  PetscCall(StateKeepAdd(&keep, 0, im.phi));
  for (step = 1; step <= o->merge_steps; step++) {
    PetscCall(StepTake(&ctx, &im, &(StepAsk){.role = STEP_FREE}));
    PetscCall(StateKeepAdd(&keep, step, im.phi));
    if (step % 50 == 0 && ncomp > 1) PetscCall(TopologyComponents(&s0, g, im.phi, &ncomp));
    /* the neck opens fast and then widens slowly: the residual peaks after the merge */
    if (ncomp == 1) peak = PetscMax(peak, im.resnorm);
    if (ncomp == 1 && im.resnorm <= o->merge_rtol * peak) break;
    if (o->progress > 0 && MPI_Wtime() - last > o->progress) {
      last = MPI_Wtime();
      PetscCall(PetscFPrintf(comm, stderr, "string: built-in path: the k_G = 0 merge, step %d/%d, %d component%s, residual %.2e, %.0f s\n", (int)step, (int)o->merge_steps, (int)ncomp, ncomp == 1 ? "" : "s", (double)im.resnorm, MPI_Wtime() - t0));
    }
  }
  PetscCheck(ncomp == 1, comm, PETSC_ERR_USER_INPUT, "-init_merge_steps: the built-in path, the k_G = 0 merge of the scene's shapes, left %d components after %d steps (expected one vesicle: shapes that touch, more steps, or -init_path)", (int)ncomp, (int)o->merge_steps);
  step = PetscMin(step, o->merge_steps);
  PetscCall(StateKeepEnd(&keep, step, im.phi));
  PetscCall(PetscFPrintf(comm, stderr, "string: built-in path: the k_G = 0 merge made one vesicle in %d steps (%.1f s); %d of its states make the first path\n", (int)step, MPI_Wtime() - t0, (int)keep.n));
  PetscCall(Collect(s, o, g, pm, keep.n, keep.v, first));
  PetscCall(StateKeepDestroy(&keep));
  PetscCall(ImageDestroy(&im));
  PetscCall(StepContextDestroy(&ctx));
  PetscCall(ModelDestroy(&m));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode StringFirstStates(MPI_Comm comm, const Scene *s, const StringOptions *o, const StepOptions *so, Grid *g, const Metric *pm, Vec like, StateKeep *first)
{
  PetscFunctionBeginUser;
  if (o->nfiles) PetscCall(FromFiles(s, o, g, pm, like, first));
  else PetscCall(FromMerge(comm, s, o, so, g, pm, like, first));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The start's relaxation runs backwards into the path: its minimum first. */
PetscErrorCode StringJoinPath(const Metric *pm, PathInterp interp, const StateKeep *start, const StateKeep *first, const StateKeep *end, PetscInt n, Vec *phi)
{
  PetscInt   ns = start ? start->n : 1, ne = end ? end->n : 1, m = ns + first->n - 2 + ne, j = 0;
  Vec       *all;
  PetscReal *arc;

  PetscFunctionBeginUser;
  PetscCheck(first->n >= 2, pm->comm, PETSC_ERR_ARG_OUTOFRANGE, "a first path needs at least 2 states, got %" PetscInt_FMT, first->n);
  PetscCall(VecDuplicateVecs(phi[0], m + 1, &all)); /* one spare for DropRepeats */
  for (PetscInt i = ns - 1; i >= 0; i--) PetscCall(VecCopy(start ? start->v[i] : first->v[0], all[j++]));
  for (PetscInt i = 1; i < first->n - 1; i++) PetscCall(VecCopy(first->v[i], all[j++]));
  for (PetscInt i = 0; i < ne; i++) PetscCall(VecCopy(end ? end->v[i] : first->v[first->n - 1], all[j++]));
  PetscCall(DropRepeats(pm, &m, all));
  PetscCall(PetscMalloc1(m, &arc));
  PetscCall(PathResample(pm, interp, m, all, n, phi, arc));
  PetscCall(PetscFree(arc));
  PetscCall(VecDestroyVecs(j + 1, &all));
  PetscFunctionReturn(PETSC_SUCCESS);
}
