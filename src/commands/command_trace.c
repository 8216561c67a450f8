/* `vesicle string -path trace`: the saddle first, then the path traced down from it. The saddle
 * comes by continuation in R*: a climbing string at the ladder's first rung (-ladder_start, a small
 * scene), then one saddle search per stage up the ladder (-ladder radii, then the scene's own),
 * each started from the stage below scaled up; the scene's saddle is then traced down both ways
 * to its minima (the rank groups trace one branch each), and the two branches become the string's
 * images, the saddle one of them, for the string's own analysis and output. Every stage keeps its
 * folder, and a restart takes up what is finished. */
#include "commands/commands.h"
#include "commands/string_run.h"
#include "base/options.h"
#include "model/field_map.h"
#include "model/shapes.h"
#include "model/topology.h"
#include "path/saddle.h"
#include <errno.h>
#include <math.h>
#include <string.h>
#include <strings.h>
#include <sys/resource.h>
#include <sys/stat.h>

const char *const StringPathNames[] = {"string", "trace", NULL};

#define USER_CHECK(cond, ...) PetscCheck(cond, comm, PETSC_ERR_USER_INPUT, __VA_ARGS__)
/* a stage converges when its residual has fallen to this fraction of its first and an iteration
 * moves the field by less than this fraction of its norm: Newton's last steps are quadratic */
#define STAGE_RTOL   1e-6
#define STAGE_MOTION 1e-9
/* The first file that `file` or an -options_file nested in it names and cannot be opened, into
 * bad (empty: every one opens). PETSc reads a nested file from the working directory, and its own
 * failure there is a traceback (and leaks its tokenizer). */
static void UnreadableNested(const char *file, int depth, char *bad, size_t len)
{
  FILE *fp = fopen(file, "r");
  char  line[PETSC_MAX_PATH_LEN + 64];

  if (!fp) {
    snprintf(bad, len, "%s", file);
    return;
  }
  bad[0] = 0;
  while (!bad[0] && depth < 8 && fgets(line, sizeof line, fp)) {
    char *hash = strchr(line, '#'), *save = NULL, *tok;
    if (hash) *hash = 0;
    for (tok = strtok_r(line, " \t\r\n", &save); tok && !bad[0]; tok = strtok_r(NULL, " \t\r\n", &save))
      if (!strcmp(tok, "-options_file") && (tok = strtok_r(NULL, " \t\r\n", &save))) UnreadableNested(tok, depth + 1, bad, len);
  }
  fclose(fp);
}

/* A database of the first rung's options file; a file it cannot open, nested ones included, is
 * one line naming key. */
static PetscErrorCode RungOptions(MPI_Comm comm, const char *key, const char *file, PetscOptions *db)
{
  char bad[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  UnreadableNested(file, 0, bad, sizeof bad);
  USER_CHECK(!bad[0], "%s: cannot read '%s'%s", key, bad, strcmp(bad, file) ? ", which its options name (a nested -options_file is read from the working directory, not from the file's own)" : "");
  PetscCall(PetscOptionsCreate(db));
  PetscCall(PetscOptionsInsertFile(comm, *db, file, PETSC_TRUE));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* k_G's patches stay fixed in eps through the ladder (a protein's size is its own, not the
 * vesicle's), and the first rung runs with the scene's, whatever its file gives; a file's field,
 * on one grid, has no place on the others. Each stage's box must hold the patches as the scene's
 * does; the first rung's box is read from its file (its grid keys, defaults included) before
 * anything runs. */
static PetscErrorCode CheckStartField(MPI_Comm comm, const Scene *s, const char *file)
{
  PetscOptions db;
  PetscBool    kfile;
  Scene        one = *s;

  PetscFunctionBeginUser;
  PetscCall(RungOptions(comm, "-ladder_start", file, &db));
  PetscCall(PetscOptionsHasName(db, NULL, "-kG_file", &kfile));
  PetscCall(PetscOptionsPush(db));
  PetscErrorCode ierr = s->kG_field.npatch ? SceneGridFromOptions(comm, &one) : PETSC_SUCCESS;
  PetscCall(PetscOptionsPop());
  PetscCall(PetscOptionsDestroy(&db));
  PetscCall(ierr);
  USER_CHECK(!kfile, "-ladder_start: its scene gives k_G from a file (-kG_file), which has no place on the ladder's other grids; expected -kG_patch<N> keys in the scene, or none");
  PetscCall(GaussModulusCheckBox(comm, &one, " in the first rung's box (-ladder_start)"));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static const char *const PatchKeyParts[] = {"type", "center", "radius", "width", "dkG", "axis"};

/* Key part k of the scene's patch N as the rung's options take it (defaults resolved); false:
 * the scene has no such key. */
static PetscBool PatchValue(const Scene *s, int n, size_t k, char *value, size_t len)
{
  for (PetscInt i = 0; i < s->kG_field.npatch; i++) {
    const KGPatch *p = &s->kG_field.patch[i];
    if (p->key != n) continue;
    if (k == 5 && p->type == PATCH_BALL) return PETSC_FALSE; /* a ball has no axis */
    if (k == 0) snprintf(value, len, "%s", PatchTypeNames[p->type]);
    else if (k == 1 && s->dim == 2) snprintf(value, len, "%.17g,%.17g", (double)p->center[0], (double)p->center[1]);
    else if (k == 1) snprintf(value, len, "%.17g,%.17g,%.17g", (double)p->center[0], (double)p->center[1], (double)p->center[2]);
    else if (k == 2) snprintf(value, len, "%.17g", (double)p->radius);
    else if (k == 3) snprintf(value, len, "%.17g", (double)p->width);
    else if (k == 4) snprintf(value, len, "%.17g", (double)p->dkG);
    else snprintf(value, len, "%s", AxisNames[s->dim == 2 ? 2 : p->axis]);
    return PETSC_TRUE;
  }
  return PETSC_FALSE;
}

/* Two values of a key alike: the same numbers (comma lists), or the same word. */
static PetscBool SameValue(const char *a, const char *b)
{
  char *ea, *eb;
  if (!strcasecmp(a, b)) return PETSC_TRUE;
  for (;;) {
    double x = strtod(a, &ea), y = strtod(b, &eb);
    if (ea == a || eb == b || x != y) return PETSC_FALSE;
    if (*ea != *eb) return PETSC_FALSE;
    if (!*ea) return PETSC_TRUE;
    if (*ea != ',') return PETSC_FALSE;
    a = ea + 1, b = eb + 1;
  }
}

/* The rung's -kG_patch<N>_* keys replaced by the scene's patches as read (defaults resolved, so
 * a centre left to its default is the scene's, not the rung box's). *changed: the file gave a
 * patch key the scene's replace with another value, or a patch of its own. */
static PetscErrorCode CopyPatchKeys(const Scene *s, PetscOptions db, PetscBool *changed)
{
  const size_t nparts = sizeof PatchKeyParts / sizeof PatchKeyParts[0];
  char         key[64], value[256], given[256];

  PetscFunctionBeginUser;
  *changed = PETSC_FALSE;
  for (int n = 0; n < VESICLE_MAX_SHAPES; n++) {
    PetscBool patch;
    snprintf(key, sizeof key, "-kG_patch%d_type", n);
    PetscCall(PetscOptionsHasName(db, NULL, key, &patch)); /* the file has a patch N */
    for (size_t k = 0; k < nparts; k++) {
      PetscBool had, in = PatchValue(s, n, k, value, sizeof value);
      snprintf(key, sizeof key, "-kG_patch%d_%s", n, PatchKeyParts[k]);
      PetscCall(PetscOptionsGetString(db, NULL, key, given, sizeof given, &had));
      if (had ? !in || !SameValue(given, value) : patch && in) *changed = PETSC_TRUE;
      if (had) PetscCall(PetscOptionsClearValue(db, key));
      if (in) PetscCall(PetscOptionsSetValue(db, key, value));
    }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The first rung's scene, as it ran, against the ladder's: the same patches (a restart reads the
 * rung's from its run.opts, which an edited scene would contradict). */
static PetscErrorCode CheckRungPatches(MPI_Comm comm, const Scene *s, const Scene *s0, const char *dir)
{
  const GaussModulus *a = &s->kG_field, *b = &s0->kG_field;
  PetscBool           same = (PetscBool)(a->npatch == b->npatch);

  PetscFunctionBeginUser;
  for (PetscInt i = 0; same && i < a->npatch; i++) {
    const KGPatch *p = &a->patch[i], *q = &b->patch[i];
    same = (PetscBool)(p->type == q->type && p->key == q->key && p->radius == q->radius && p->width == q->width && p->dkG == q->dkG && p->axis == q->axis);
    for (int d = 0; d < 3; d++) same = (PetscBool)(same && p->center[d] == q->center[d]);
  }
  USER_CHECK(same, "-kG_patch<N>: the first rung in %s ran with other k_G patches than the scene's (its run.opts); expected the patches the run began with", dir);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static void StageScene(const Scene *s, PetscReal R, const TracePathOptions *tp, Scene *sk);

/* a traced point's Newton: each point is started near its answer, so its first pseudo-time step
 * is Newton's own */
#define TRACE_POINT_DT 1e10

PetscErrorCode TracePathOptionsFromOptions(MPI_Comm comm, const Scene *s, TracePathOptions *o)
{
  PetscInt  idx;
  PetscBool set, from;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(o, sizeof *o));
  PetscCall(OptGetChoice(comm, "-path", &idx, NULL));
  o->kind = (StringPathKind)idx;
  if (o->kind != STRING_PATH_TRACE) PetscFunctionReturn(PETSC_SUCCESS);
  USER_CHECK(s->geometry == GEOM_AXISYMMETRIC && s->nshapes >= 1, "-path trace: expected an axisymmetric scene of shapes (the ladder scales shape 0's radius)");
  PetscCall(OptGetString(comm, "-trace_from", o->from, sizeof o->from, &from));
  PetscCall(OptGetString(comm, "-ladder_start", o->start, sizeof o->start, &set));
  if (from) {
    PetscBool ladder, box, restart;
    PetscCall(PetscOptionsHasName(NULL, NULL, "-ladder", &ladder));
    USER_CHECK(o->from[0], "-trace_from: missing value, expected FILE.h5 (phi and mode)");
    PetscCall(PetscOptionsHasName(NULL, NULL, "-ladder_box", &box));
    PetscCall(PetscOptionsHasName(NULL, NULL, "-restart", &restart));
    USER_CHECK(!set && !ladder && !box, "-trace_from: the saddle search starts from this file on the scene's grid; -ladder_start, -ladder and -ladder_box are for a ladder of sizes: give one or the other");
    if (!restart) { /* a restart starts from its own stage's checkpoint */
      PetscCall(FieldCheck(comm, s, "-trace_from", o->from, "phi"));
      PetscCall(FieldCheck(comm, s, "-trace_from", o->from, "mode"));
    }
  } else {
    USER_CHECK(set && o->start[0], "-ladder_start: expected the scene file of the ladder's first rung (a climbing string with -index: its saddle and unstable mode), or -trace_from FILE.h5");
    FILE *fp = fopen(o->start, "r");
    USER_CHECK(fp, "-ladder_start: cannot read '%s'", o->start);
    fclose(fp);
    PetscCall(CheckStartField(comm, s, o->start));
  }
  PetscCall(OptGetRealList(comm, "-ladder", LADDER_MAX, o->ladder, &o->nladder, NULL));
  for (PetscInt k = 0; k < o->nladder; k++) {
    USER_CHECK(o->ladder[k] > 0 && o->ladder[k] < s->shapes[0].radius[0], "-ladder: expected radii below the scene's (%g), got %g", (double)s->shapes[0].radius[0], (double)o->ladder[k]);
    USER_CHECK(!k || o->ladder[k] > o->ladder[k - 1], "-ladder: expected increasing radii, got %g after %g", (double)o->ladder[k], (double)o->ladder[k - 1]);
  }
  PetscCall(OptGetRealList(comm, "-ladder_box", 3, o->box, &o->nbox, NULL));
  USER_CHECK(!o->nbox || o->nbox == s->dim, "-ladder_box: expected %d multiples of a stage's radius, got %d", (int)s->dim, (int)o->nbox);
  for (PetscInt d = 0; d < o->nbox; d++) USER_CHECK(o->box[d] > 0, "-ladder_box: expected positive multiples, got %g", (double)o->box[d]);
  /* the stages' boxes, and with -ladder_box the scene's radius in the ladder's box */
  for (PetscInt k = 0; k < o->nladder + (o->nbox ? 1 : 0) && s->kG_field.npatch; k++) {
    Scene     sk;
    char      where[96];
    PetscReal R = k < o->nladder ? o->ladder[k] : s->shapes[0].radius[0];
    StageScene(s, R, o, &sk);
    snprintf(where, sizeof where, " in the ladder's box at R* = %g", (double)R);
    PetscCall(GaussModulusCheckBox(comm, &sk, where));
  }
  PetscCall(OptGetReal(comm, "-saddle_dt", &o->saddle_dt, NULL));
  USER_CHECK(o->saddle_dt > 0, "-saddle_dt: expected a positive first pseudo-time step, got %g", (double)o->saddle_dt);
  PetscCall(OptGetInt(comm, "-saddle_its", &o->saddle_its, NULL));
  USER_CHECK(o->saddle_its >= 1, "-saddle_its: expected at least 1 iteration a stage, got %d", (int)o->saddle_its);
  PetscCall(TraceOptionsFromOptions(comm, &o->to));
  o->ell_auto = (PetscBool)(o->to.ell == 0);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscBool Exists(const char *path)
{
  struct stat sb;
  return (PetscBool)!stat(path, &sb);
}

/* A stage's folder is done when its summary says it converged (rank 0 reads, every rank learns). */
static PetscErrorCode StageDone(MPI_Comm comm, const char *dir, PetscBool *done)
{
  char        path[PETSC_MAX_PATH_LEN], text[512] = "";
  PetscMPIInt rank;
  int         yes = 0;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCall(PetscSNPrintf(path, sizeof path, "%s/summary.json", dir));
  if (!rank) {
    FILE *fp = fopen(path, "r");
    if (fp) {
      size_t n = fread(text, 1, sizeof text - 1, fp);
      text[n] = 0;
      fclose(fp);
      yes = strstr(text, "\"status\": \"converged\"") != NULL;
    }
  }
  PetscCallMPI(MPI_Bcast(&yes, 1, MPI_INT, 0, comm));
  *done = (PetscBool)yes;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The ladder's first rung: the string of -ladder_start's scene in DIR/stage_00, run as `vesicle
 * string -options_file FILE -out DIR` would (or -restart, or not at all when it is done), with its
 * own options database; its scene into s0. */
static PetscErrorCode StartString(Str *st, const char *dir, Scene *s0)
{
  MPI_Comm     comm = st->comm;
  PetscOptions db;
  PetscBool    done, restart;
  char         ropts[PETSC_MAX_PATH_LEN], ck[PETSC_MAX_PATH_LEN], sad[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  PetscCall(StageDone(comm, dir, &done));
  PetscCall(PetscSNPrintf(ck, sizeof ck, "%s/checkpoint.h5", dir));
  PetscCall(PetscSNPrintf(ropts, sizeof ropts, "%s/run.opts", dir));
  restart = (PetscBool)(!done && Exists(ck) && Exists(ropts));
  PetscCall(RungOptions(comm, restart || done ? "-restart" : "-ladder_start", restart || done ? ropts : st->tp.start, &db));
  PetscBool changed = PETSC_FALSE;
  if (!restart && !done) PetscCall(CopyPatchKeys(&st->s, db, &changed));
  if (changed) PetscCall(PetscFPrintf(comm, stderr, "string: ladder: warning: the first rung's -kG_patch keys (%s) are replaced by the scene's: the ladder keeps one set of patches\n", st->tp.start));
  PetscCall(PetscOptionsSetValue(db, restart ? "-restart" : "-out", dir));
  PetscCall(PetscOptionsPush(db));
  /* the string first: its run.opts records the options not yet read, so the scene is read after */
  PetscErrorCode ierr = PETSC_SUCCESS;
  if (!done) {
    PetscCall(PetscFPrintf(comm, stderr, "string: ladder: the first rung's string (%s%s) in %s\n", restart ? ropts : st->tp.start, !st->s.kG_field.npatch ? "" : restart ? ", its k_G patches from it" : ", with the scene's k_G patches", dir));
    ierr = CommandString(comm);
  }
  if (!ierr) ierr = SceneFromOptions(comm, s0);
  PetscCall(PetscOptionsPop());
  PetscCall(PetscOptionsDestroy(&db));
  PetscCall(ierr);
  PetscCall(CheckRungPatches(comm, &st->s, s0, dir));
  PetscCall(PetscSNPrintf(sad, sizeof sad, "%s/saddle.h5", dir));
  PetscCall(StageDone(comm, dir, &done));
  PetscCheck(done, comm, PETSC_ERR_NOT_CONVERGED, "string: ladder: the first rung's string in %s did not converge", dir);
  PetscCall(FieldCheck(comm, s0, "-ladder_start", sad, "mode")); /* its scene needs -climb and -index */
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The scene at radius R: shape radii scaled by R / R_scene, each centre moved radially by the
 * radius' change (the gaps between the shapes and to the symmetry planes kept: they are
 * eps-sized), the box box[d] R (or the scene's scaled) on the scene's cell size. */
static void StageScene(const Scene *s, PetscReal R, const TracePathOptions *tp, Scene *sk)
{
  PetscReal f = R / s->shapes[0].radius[0];

  *sk = *s;
  for (PetscInt i = 0; i < s->nshapes; i++) {
    Shape    *sh = &sk->shapes[i];
    PetscReal c = 0, dR = (f - 1) * s->shapes[i].radius[0];
    for (int d = 0; d < s->dim; d++) c += sh->center[d] * sh->center[d];
    c = PetscSqrtReal(c);
    for (int d = 0; d < s->dim && c > 0; d++) sh->center[d] += dR * sh->center[d] / c;
    sh->radius[0] *= f, sh->radius[1] *= f, sh->length *= f;
  }
  for (int d = 0; d < s->dim; d++) {
    PetscReal h = s->domain[d] / (PetscReal)s->cells[d], L = tp->nbox ? tp->box[d] * R : s->domain[d] * f;
    sk->cells[d]  = PetscMax(4, (PetscInt)round(L / h));
    sk->domain[d] = (PetscReal)sk->cells[d] * h;
  }
}

static PetscBool SameGrid(const Scene *a, const Scene *b)
{
  for (int d = 0; d < a->dim; d++)
    if (a->cells[d] != b->cells[d] || a->domain[d] != b->domain[d]) return PETSC_FALSE;
  return (PetscBool)(a->shapes[0].radius[0] == b->shapes[0].radius[0]);
}

/* One saddle-search stage: its scene's model on every rank, one image, its run. */
typedef struct {
  Str         *st;
  Scene        s;
  Model        m;
  StepContext  ctx;
  Image        im;
  SaddleSearch ss;
  Run          run;
  Vec          prev;
  PetscReal    motion;
  PetscInt     k;
} Stage;

static const char *StageLogHeader = "iteration,E,residual,motion,rho,eig_residual,krylov,wall_s\n";

static PetscErrorCode StageAdvance(void *ctx, Run *run, RunStep *stp)
{
  Stage    *sg = (Stage *)ctx;
  PetscReal d, n;

  PetscFunctionBeginUser;
  (void)run;
  PetscCall(VecCopy(sg->im.phi, sg->prev));
  PetscCall(SaddleSearchStep(&sg->ctx, &sg->im, &sg->ss));
  PetscCall(VecAYPX(sg->prev, -1, sg->im.phi));
  PetscCall(ModelInner(&sg->m.em, sg->prev, sg->prev, &d));
  PetscCall(ModelInner(&sg->m.em, sg->im.phi, sg->im.phi, &n));
  sg->motion = PetscSqrtReal(d / n);
  stp->E = sg->im.e.E, stp->residual = sg->im.resnorm, stp->motion = sg->motion, stp->its = sg->im.solves, stp->miss = 0;
  stp->constraints_met = ConstraintsMet(&sg->im.con, &sg->im.e, run->o.ctol);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode StageLog(void *ctx, Run *run, const RunStep *stp)
{
  Stage *sg = (Stage *)ctx;
  char   row[512];

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(row, sizeof row, "%d,%.17g,%.6e,%.6e,%.6e,%.3e,%d,%.3f\n", (int)run->rs.step, (double)stp->E, (double)stp->residual, (double)stp->motion, (double)sg->ss.rho, (double)sg->ss.residual, (int)stp->its, RunWall(run)));
  PetscCall(OutputLogRow(&run->out, row));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode StageAttrs(Stage *sg, StateAttrs *t)
{
  Constraints *c = &sg->im.con;

  PetscFunctionBeginUser;
  t->n = 0;
  RunStateAttrs(&sg->run, t);
  StateAttrsReal(t, "gamma", &c->gamma);
  StateAttrsReal(t, "dp", &c->dp);
  StateAttrsBool(t, "started", &c->started);
  ConstraintsCentroidAttrs(c, (PetscBool)(sg->s.geometry == GEOM_AXISYMMETRIC), t);
  StateAttrsReal(t, "rho", &sg->ss.rho);
  PetscCall(StepImageAttrs(&sg->ctx, &sg->im, t));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* phi (with the stage's state) and its unstable mode: saddle.h5 (also a checkpoint's layout). */
static PetscErrorCode StageWrite(Stage *sg, const char *stem, PetscBool xdmf)
{
  StateAttrs t;
  FieldData  f[2];

  PetscFunctionBeginUser;
  PetscCall(StageAttrs(sg, &t));
  f[0] = (FieldData){sg->im.phi, "phi", &t};
  f[1] = (FieldData){sg->ss.tau, "mode", NULL};
  PetscCall(OutputWriteFields(&sg->run.out, &sg->s, &sg->m.g, stem, 2, f, xdmf, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode StageCheckpoint(void *ctx, Run *run)
{
  PetscFunctionBeginUser;
  (void)run;
  PetscCall(StageWrite((Stage *)ctx, "checkpoint", PETSC_FALSE));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode StageSnapshot(void *ctx, Run *run, const char *stem)
{
  PetscFunctionBeginUser;
  (void)run;
  PetscCall(StageWrite((Stage *)ctx, stem, PETSC_TRUE));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode StageProgress(void *ctx, Run *run, char *buf, size_t len)
{
  Stage *sg = (Stage *)ctx;

  PetscFunctionBeginUser;
  (void)run;
  PetscCall(PetscSNPrintf(buf, len, "stage %d (R* %g): E %.10f  residual %.3e  rho %.3e", (int)sg->k, (double)sg->s.shapes[0].radius[0], (double)sg->im.e.E, (double)sg->im.resnorm, (double)sg->ss.rho));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Its targets: the drawn scene's A and V (those of the string's first image), or for the scene's
 * own stage those the traced path holds (the string's, -A0 and -V0 included, and a held
 * centroid's, which only -trace_from's single stage can have); and when it is new,
 * its start: the stage below's saddle and mode (on their scene's grid, from src) scaled onto this
 * one's grid. A restart starts from its checkpoint and needs nothing of src. */
static PetscErrorCode StageStart(Stage *sg, const Scene *below, const char *src, const char *key, PetscBool fresh, const Constraints *own)
{
  MPI_Comm  comm = sg->st->comm;
  Model     mb;
  Vec       phi, mode;
  PetscReal s = sg->s.shapes[0].radius[0] / below->shapes[0].radius[0];

  PetscFunctionBeginUser;
  PetscCall(ShapesFillField(&sg->s, &sg->m.g, sg->im.phi));
  PetscCall(StepEvaluate(&sg->ctx, &sg->im));
  sg->im.con.A0 = own ? own->A0 : sg->im.e.A, sg->im.con.V0 = own ? own->V0 : sg->im.e.V;
  for (PetscInt d = 0; d < 3 && own; d++) {
    /* a ladder would move the target: only -trace_from's single stage holds one (ReadInput) */
    PetscCheck(!own->centroid[d] || sg->st->tp.from[0], comm, PETSC_ERR_PLIB, "a held centroid in a ladder's stage");
    sg->im.con.centroid[d] = own->centroid[d], sg->im.con.c0[d] = own->c0[d];
  }
  if (!fresh) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(FieldCheck(comm, below, key, src, "mode"));
  PetscCall(ModelCreate(comm, below, &mb));
  PetscCall(DMCreateGlobalVector(mb.g.da, &phi));
  PetscCall(VecDuplicate(phi, &mode));
  PetscCall(FieldRead(&mb.g, src, "phi", phi));
  PetscCall(FieldRead(&mb.g, src, "mode", mode));
  PetscCall(FieldMapScaled(&mb.g, phi, s, &sg->m.g, PETSC_TRUE, sg->im.phi));
  PetscCall(FieldMapScaled(&mb.g, mode, s, &sg->m.g, PETSC_FALSE, sg->ss.tau));
  PetscCall(VecDestroy(&phi));
  PetscCall(VecDestroy(&mode));
  PetscCall(ModelDestroy(&mb));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The largest resident memory of any rank so far, MB. */
static PetscErrorCode PeakMemory(MPI_Comm comm, double *mb)
{
  struct rusage ru;

  PetscFunctionBeginUser;
  getrusage(RUSAGE_SELF, &ru);
  *mb = (double)ru.ru_maxrss / 1024;
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, mb, 1, MPI_DOUBLE, MPI_MAX, comm));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode StageSummary(Stage *sg, const char *status)
{
  char   text[2048], b[6][32];
  double mb;

  PetscFunctionBeginUser;
  PetscCall(PeakMemory(sg->st->comm, &mb));
  PetscCall(PetscSNPrintf(text, sizeof text,
                          "{\"status\": \"%s\", \"stage\": %d, \"R\": %.17g, \"cells\": [%d, %d], \"domain\": [%.17g, %.17g], \"iterations\": %d, \"E\": %s, \"residual\": %s, \"motion\": %s,\n"
                          " \"rho\": %s, \"eig_residual\": %s, \"eig_its\": %d, \"eig_s\": %.3f, \"krylov\": %d, \"A0\": %.17g, \"V0\": %.17g, \"wall_s\": %.3f, \"peak_rss_mb\": %.1f}\n",
                          status, (int)sg->k, (double)sg->s.shapes[0].radius[0], (int)sg->s.cells[0], (int)sg->s.cells[1], (double)sg->s.domain[0], (double)sg->s.domain[1], (int)sg->run.rs.step, JsonNumber(b[0], 32, sg->im.e.E), JsonNumber(b[1], 32, sg->im.resnorm),
                          JsonNumber(b[2], 32, sg->motion), JsonNumber(b[3], 32, sg->ss.rho), JsonNumber(b[4], 32, sg->ss.residual), (int)sg->ss.eig_its, sg->ss.eig_s, (int)sg->run.rs.its_total, (double)sg->im.con.A0, (double)sg->im.con.V0, RunWall(&sg->run), mb));
  PetscCall(OutputWriteText(&sg->run.out, "summary.json", text));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* One stage in dir from the saddle.h5 of the stage below (scene below): new, restarted from its
 * checkpoint, or done already; own: the scene's own stage, whose saddle the path is traced from. */
static PetscErrorCode RunStage(Str *st, PetscInt k, const Scene *sk, const Scene *below, const char *src, const char *dir, PetscBool own)
{
  MPI_Comm    comm = st->comm;
  Stage       sg;
  StepOptions so;
  RunOptions  ro = st->run.o;
  PetscBool   done, restart;
  char        ck[PETSC_MAX_PATH_LEN];
  const char *status = "steps";
  RunProblem  p = {"string", &sg, StageAdvance, StageLog, StageSnapshot, StageCheckpoint, StageProgress, PETSC_TRUE};

  PetscFunctionBeginUser;
  PetscCall(StageDone(comm, dir, &done));
  if (done) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(PetscSNPrintf(ck, sizeof ck, "%s/checkpoint.h5", dir));
  restart = Exists(ck);
  PetscCall(PetscMemzero(&sg, sizeof sg));
  sg.st = st, sg.s = *sk, sg.k = k;
  PetscCall(GridCheckLayout(comm, sk->dim, sk->cells, sk->layout));
  PetscCall(ModelCreate(comm, &sg.s, &sg.m));
  PetscCall(SaddleContextOptions(&st->so, st->tp.saddle_dt, &so));
  PetscCall(StepContextCreate(&sg.m.em, &so, "string", &sg.ctx));
  PetscCall(ImageCreate(sg.ctx.R, 0, &sg.im));
  PetscCall(VecDuplicate(sg.im.phi, &sg.prev));
  PetscCall(SaddleSearchCreate(sg.im.phi, &sg.ss));
  sg.im.con.area = st->co.area, sg.im.con.volume = st->co.volume, sg.im.con.method = CONSTRAINT_PROJECTION;
  ro.steps = st->tp.saddle_its, ro.has_t_end = PETSC_FALSE, ro.rtol = STAGE_RTOL, ro.tol = STAGE_MOTION, ro.every = 0, ro.ckpt_every = 1, ro.restart = restart;
  PetscCall(PetscStrncpy(ro.dir, dir, sizeof ro.dir));
  RunInit(&sg.run, comm, &ro, 1, PETSC_FALSE);
  PetscCall(StageStart(&sg, below, src, st->tp.from[0] ? "-trace_from" : "-ladder", (PetscBool)!restart, own ? &st->im[0].con : NULL));
  if (restart) {
    StateAttrs t;
    PetscCall(StageAttrs(&sg, &t));
    PetscCall(FieldRead(&sg.m.g, ck, "phi", sg.im.phi));
    PetscCall(FieldRead(&sg.m.g, ck, "mode", sg.ss.tau));
    PetscCall(FieldReadState(&sg.m.g, "-restart", ck, "phi", &t));
    RunResume(&sg.run);
  }
  PetscCall(OutputOpen(comm, dir, (PetscBool)(restart || Exists(dir)), &sg.run.out));
  PetscCall(OutputLogOpen(&sg.run.out, "log.csv", StageLogHeader, restart, sg.run.rs.step));
  const char *what = st->tp.from[0] ? "trace: stage" : "ladder: stage"; /* -trace_from has no ladder */
  PetscCall(PetscFPrintf(comm, stderr, "string: %s %d, the saddle at R* %g (%d x %d cells) from %s%s\n", what, (int)k, (double)sk->shapes[0].radius[0], (int)sk->cells[0], (int)sk->cells[1], src, restart ? " (restarted)" : ""));
  sg.run.rs.t0 = MPI_Wtime();
  PetscErrorCode ierr = RunLoop(&sg.run, &p, &status);
  if (!ierr && !strcmp(status, "converged")) PetscCall(SaddleModeRefine(&sg.ctx, &sg.im, &sg.ss));
  if (!ierr) {
    sg.run.rs.wall = RunWall(&sg.run);
    PetscCall(StageWrite(&sg, "checkpoint", PETSC_FALSE));
    PetscCall(StageWrite(&sg, "saddle", PETSC_TRUE));
    PetscCall(StageSummary(&sg, status));
    PetscCall(PetscFPrintf(comm, stderr, "string: %s %d %s after %d iterations: E %.10f, residual %.2e, rho %.3e, %.1f s\n", what, (int)k, status, (int)sg.run.rs.step, (double)sg.im.e.E, (double)sg.im.resnorm, (double)sg.ss.rho, RunWall(&sg.run)));
    st->path_s += RunWall(&sg.run);
  }
  PetscCall(OutputClose(&sg.run.out));
  PetscCall(RunDestroy(&sg.run));
  PetscCall(SaddleSearchDestroy(&sg.ss));
  PetscCall(VecDestroy(&sg.prev));
  PetscCall(ImageDestroy(&sg.im));
  PetscCall(StepContextDestroy(&sg.ctx));
  PetscCall(ModelDestroy(&sg.m));
  PetscCall(ierr);
  PetscCheck(!strcmp(status, "converged"), comm, PETSC_ERR_NOT_CONVERGED, "string: %s %d (R* %g) did not converge in -saddle_its %d iterations; its state is in %s/checkpoint.h5", what, (int)k, (double)sk->shapes[0].radius[0], (int)st->tp.saddle_its, dir);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The ladder: the first rung's string, then a stage per radius and the scene's own, into the
 * scene's saddle.h5 (its path in saddle). */
static PetscErrorCode Ladder(Str *st, char saddle[PETSC_MAX_PATH_LEN])
{
  Scene     below, sk;
  PetscInt  k = 0;
  char      dir[PETSC_MAX_PATH_LEN];
  PetscReal R = st->s.shapes[0].radius[0];

  PetscFunctionBeginUser;
  if (st->tp.from[0]) { /* one stage: the saddle search on the scene's grid from the given field */
    PetscCall(PetscSNPrintf(dir, sizeof dir, "%s/stage_01", st->run.o.dir));
    PetscCall(RunStage(st, 1, &st->s, &st->s, st->tp.from, dir, PETSC_TRUE));
    PetscCall(PetscSNPrintf(saddle, PETSC_MAX_PATH_LEN, "%s/saddle.h5", dir));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  PetscCall(PetscSNPrintf(dir, sizeof dir, "%s/stage_00", st->run.o.dir));
  PetscCall(StartString(st, dir, &below));
  PetscCall(PetscSNPrintf(saddle, PETSC_MAX_PATH_LEN, "%s/saddle.h5", dir));
  /* the rungs, the scene's radius in the ladder's box, the scene itself (its radius and its box
   * in one stage wander off: tools/report/2026-12-24-paper-path.md) */
  PetscReal radii[LADDER_MAX + 2];
  PetscInt  n = 0;
  for (PetscInt i = 0; i < st->tp.nladder; i++) radii[n++] = st->tp.ladder[i];
  radii[n++] = R;
  for (PetscInt i = 0; i <= n; i++) {
    PetscBool own = (PetscBool)(i == n);
    if (own) sk = st->s;
    else StageScene(&st->s, radii[i], &st->tp, &sk);
    if (SameGrid(&sk, &below)) continue;
    if (!own && i == n - 1 && !st->tp.nbox) continue; /* the scene's radius in its own box: the last stage */
    PetscCall(PetscSNPrintf(dir, sizeof dir, "%s/stage_%02d", st->run.o.dir, (int)++k));
    PetscCall(RunStage(st, k, &sk, &below, saddle, dir, own));
    PetscCall(PetscSNPrintf(saddle, PETSC_MAX_PATH_LEN, "%s/saddle.h5", dir));
    below = sk;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The branch's points as image_000, ... of DIR/branch_B.h5 (group's owner writes; every group
 * then reads both), with branch_B.csv of what each cost. */
static PetscErrorCode WriteBranch(Str *st, PetscInt b, const TraceBranch *br)
{
  FieldData *f;
  char     (*names)[16], path[PETSC_MAX_PATH_LEN], csvname[32];
  size_t     len = 256 + 200 * (size_t)br->n, k;
  char      *text;
  Output     out;
  StateAttrs t = {0};
  PetscInt   n = br->n;

  PetscFunctionBeginUser;
  StateAttrsInt(&t, "points", &n);
  PetscCall(PetscMalloc2(br->n, &f, br->n, &names));
  for (PetscInt i = 0; i < br->n; i++) {
    PetscCall(PetscSNPrintf(names[i], sizeof names[i], "image_%03d", (int)i));
    f[i] = (FieldData){br->x[i], names[i], i ? NULL : &t};
  }
  PetscCall(PetscSNPrintf(path, sizeof path, "%s/branch_%d.h5", st->run.o.dir, (int)b));
  PetscCall(FieldWrite(&st->s, &st->m.g, path, br->n, f));
  PetscCall(PetscFree2(f, names));
  PetscCall(PetscMalloc1(len, &text));
  k = (size_t)snprintf(text, len, "point,end,E,grad,mu,step,turn,chord,newton_its,krylov_its,tries,wall_s\n");
  for (PetscInt i = 0; i < br->n && k < len; i++) {
    const TracePoint *p = &br->pt[i];
    k += (size_t)snprintf(text + k, len - k, "%d,%d,%.15g,%.6e,%.6e,%.6g,%.5f,%.6g,%d,%d,%d,%.3f\n", (int)(i + 1), (int)p->end, (double)p->E, (double)p->g, (double)p->mu, (double)p->step, (double)p->turn, (double)p->chord, (int)p->its, (int)p->kits, (int)p->tries, p->wall);
  }
  PetscCall(PetscSNPrintf(csvname, sizeof csvname, "branch_%d.csv", (int)b));
  out = st->run.out, out.comm = st->gcomm;
  PetscCallMPI(MPI_Comm_rank(st->gcomm, &out.rank));
  PetscCall(OutputWriteText(&out, csvname, text));
  PetscCall(PetscFree(text));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The saddle's and its mode's files, the scene's grid, on this group. */
static PetscErrorCode ReadSaddle(Str *st, const char *path, Vec saddle, Vec mode)
{
  PetscFunctionBeginUser;
  PetscCall(FieldCheck(st->gcomm, &st->s, "-path trace", path, "mode"));
  PetscCall(FieldRead(&st->m.g, path, "phi", saddle));
  PetscCall(FieldRead(&st->m.g, path, "mode", mode));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* A branch's points from its file: the n of them into new vectors. */
static PetscErrorCode ReadBranch(Str *st, PetscInt b, PetscInt *n, Vec **x)
{
  char       path[PETSC_MAX_PATH_LEN], name[16];
  StateAttrs t = {0};

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(path, sizeof path, "%s/branch_%d.h5", st->run.o.dir, (int)b));
  StateAttrsInt(&t, "points", n);
  PetscCall(FieldCheck(st->comm, &st->s, "-restart", path, "image_000"));
  PetscCall(FieldReadState(&st->m.g, "-restart", path, "image_000", &t));
  PetscCall(PetscMalloc1(*n, x));
  for (PetscInt i = 0; i < *n; i++) {
    PetscCall(PetscSNPrintf(name, sizeof name, "image_%03d", (int)i));
    PetscCall(VecDuplicate(st->phi[0], &(*x)[i]));
    PetscCall(FieldRead(&st->m.g, path, name, (*x)[i]));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* -trace_ell's default, the largest step, from the vesicle's size: 0.8 of the radius of a sphere
 * of half the area (8 at R* = 10, where exp-trace's adaptive traces needed no larger). */
static PetscReal AutoEll(const Constraints *c)
{
  return 0.8 * PetscSqrtReal(c->A0 / (8 * PETSC_PI));
}

/* A branch's progress line every -progress seconds: how far down it is (its gradient falls
 * towards the minimum's), and at what cost. */
typedef struct {
  MPI_Comm  comm;
  PetscInt  branch;
  PetscReal every;
  double    start, last;
  PetscInt  its;
} BranchProgress;

static PetscErrorCode BranchMonitor(void *ctx, PetscInt point, const TracePoint *p)
{
  BranchProgress *bp  = ctx;
  double          now = MPI_Wtime();

  PetscFunctionBeginUser;
  bp->its += p->its;
  if (bp->every <= 0 || now - bp->last < bp->every) PetscFunctionReturn(PETSC_SUCCESS);
  bp->last = now;
  PetscCall(PetscFPrintf(bp->comm, stderr, "string: trace: branch %d: point %d, E %.10f, constrained gradient %.3e, step %.3g, %.2f Newton iterations a point, %.0f s\n", (int)bp->branch, (int)point, (double)p->E, (double)p->g, (double)p->step, (double)bp->its / (double)point, now - bp->start));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* One traced point's record as the state attributes of its dataset in a kept branch; wall is
 * the record's seconds as a PetscReal. */
static void PointAttrs(StateAttrs *t, TracePoint *p, PetscReal *wall)
{
  t->n = 0;
  StateAttrsReal(t, "E", &p->E);
  StateAttrsReal(t, "grad", &p->g);
  StateAttrsReal(t, "mu", &p->mu);
  StateAttrsReal(t, "step", &p->step);
  StateAttrsReal(t, "turn", &p->turn);
  StateAttrsReal(t, "chord", &p->chord);
  StateAttrsInt(t, "newton_its", &p->its);
  StateAttrsInt(t, "krylov_its", &p->kits);
  StateAttrsInt(t, "tries", &p->tries);
  StateAttrsReal(t, "wall_s", wall);
}

/* The branch's state after its last point as the attributes of its dataset t, with the energy of
 * the saddle it was traced from (a kept branch of another saddle is refused). */
static void BranchAttrs(Str *st, StateAttrs *t, TraceBranch *br, PetscInt *n, PetscReal *Esaddle)
{
  t->n = 0;
  StateAttrsInt(t, "points", n);
  StateAttrsReal(t, "E_saddle", Esaddle);
  StateAttrsReal(t, "ellk", &br->s.ellk);
  ConstraintsMultipliersAttrs(&st->im[0].con, (PetscBool)(st->s.geometry == GEOM_AXISYMMETRIC), &br->s.mult, t);
  StateAttrsInt(t, "resumes", &br->s.resumes);
}

static PetscErrorCode KeptPath(Str *st, PetscInt b, char path[PETSC_MAX_PATH_LEN])
{
  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(path, PETSC_MAX_PATH_LEN, "%s/branch_%d.part.h5", st->run.o.dir, (int)b));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* A finished branch's kept file gone, and its temporary one that a run stopped in the middle of
 * writing left (rank 0 of comm; a file that is not there is no error). */
static PetscErrorCode RemoveKept(MPI_Comm comm, const char *path)
{
  PetscMPIInt rank;
  int         err = 0;
  char        tmp[PETSC_MAX_PATH_LEN + 8];

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCall(PetscSNPrintf(tmp, sizeof tmp, "%s.tmp", path));
  if (!rank && Exists(tmp)) (void)remove(tmp);
  if (!rank && Exists(path) && remove(path)) err = errno;
  PetscCall(CollectiveErrno(comm, err, path));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* A branch being traced, kept every -checkpoint_every points in DIR/branch_B.part.h5 (through a
 * temporary name), and at the last point -trace_points allows: its points with their records and
 * the state to go on from. */
typedef struct {
  Str     *st;
  PetscInt b;
} BranchKeeper;

static PetscErrorCode KeepBranch(void *ctx, const TraceBranch *cbr, PetscBool last)
{
  BranchKeeper *bk = ctx;
  Str          *st = bk->st;
  TraceBranch  *br = (TraceBranch *)cbr; /* the attribute tables take addresses; nothing is written to */
  PetscInt      n  = br->n;
  FieldData    *f;
  StateAttrs   *t;
  PetscReal    *wall;
  char        (*names)[16], path[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  if (!last && n % st->run.o.ckpt_every) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(PetscMalloc4(n + 1, &f, n + 1, &t, n, &wall, n, &names));
  for (PetscInt i = 0; i < n; i++) {
    wall[i] = (PetscReal)br->pt[i].wall;
    PointAttrs(&t[i], &br->pt[i], &wall[i]);
    PetscCall(PetscSNPrintf(names[i], sizeof names[i], "image_%03d", (int)i));
    f[i] = (FieldData){br->x[i], names[i], &t[i]};
  }
  PetscReal Es = st->im[0].e.E;
  BranchAttrs(st, &t[n], br, &n, &Es);
  f[n] = (FieldData){br->s.t, "t", &t[n]};
  PetscCall(KeptPath(st, bk->b, path));
  PetscCall(FieldWrite(&st->s, &st->m.g, path, n + 1, f));
  PetscCall(PetscFree4(f, t, wall, names));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Branch b as an earlier run kept it, into br (TraceBranchCreate's), if its file is there. */
static PetscErrorCode ReadKept(Str *st, PetscInt b, TraceBranch *br)
{
  char       path[PETSC_MAX_PATH_LEN], name[16];
  StateAttrs t;
  PetscInt   n = 0;
  PetscReal  Es = 0;
  Vec        x;

  PetscFunctionBeginUser;
  PetscCall(KeptPath(st, b, path));
  if (!Exists(path)) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(FieldCheck(st->gcomm, &st->s, "-restart", path, "t"));
  BranchAttrs(st, &t, br, &n, &Es);
  PetscCall(FieldReadState(&st->m.g, "-restart", path, "t", &t));
  /* the same saddle to round-off (a restart may run on other ranks) */
  PetscCheck(PetscAbsReal(Es - st->im[0].e.E) <= 1e-10 * PetscAbsReal(st->im[0].e.E), st->gcomm, PETSC_ERR_USER_INPUT, "-restart: %s was traced from another saddle (E %.10f, this run's %.10f); remove it to trace the branch afresh", path, (double)Es, (double)st->im[0].e.E);
  PetscCheck(n >= 1 && n < br->cap, st->gcomm, PETSC_ERR_USER_INPUT, "-restart: %s holds %d points, expected 1 to %d (-trace_points)", path, (int)n, (int)br->cap - 1);
  PetscCall(FieldRead(&st->m.g, path, "t", br->s.t));
  PetscCall(VecDuplicate(br->s.t, &x));
  for (PetscInt i = 0; i < n; i++) {
    TracePoint p = {0};
    PetscReal  wall;
    PetscCall(PetscSNPrintf(name, sizeof name, "image_%03d", (int)i));
    PointAttrs(&t, &p, &wall);
    PetscCall(FieldReadState(&st->m.g, "-restart", path, name, &t));
    p.wall = wall;
    PetscCall(FieldRead(&st->m.g, path, name, x));
    PetscCall(TraceBranchAppend(br, x, &p));
  }
  PetscCall(VecDestroy(&x));
  PetscCall(PetscFPrintf(st->gcomm, stderr, "string: trace: branch %d goes on from point %d, kept in %s\n", (int)b, (int)n, path));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Branch b traced down into its file, with its line of figures; kept as it goes, and taken up
 * from where an earlier run kept it. */
static PetscErrorCode TraceOneBranch(Str *st, PetscInt b, StepContext *points, StepContext *ends, Image *im, Vec saddle, Vec mode, TraceOptions to)
{
  TraceBranch  br;
  BranchKeeper bk = {st, b};
  double       t0 = MPI_Wtime();
  PetscInt     its = 0;
  char         path[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  im->con = st->im[0].con;
  PetscCall(TraceBranchCreate(&to, saddle, &br));
  PetscCall(ReadKept(st, b, &br));
  br.keep = KeepBranch, br.keep_ctx = &bk;
  BranchProgress bp = {st->gcomm, b, st->run.o.progress, t0, t0, 0};
  for (PetscInt i = 0; i < br.n; i++) bp.its += br.pt[i].its;
  to.monitor = BranchMonitor, to.monitor_ctx = &bp;
  PetscCall(TraceDown(points, ends, im, saddle, mode, b ? 1.0 : -1.0, &to, &br));
  for (PetscInt i = 0; i < br.n; i++) its += br.pt[i].its;
  PetscCall(PetscFPrintf(st->gcomm, stderr, "string: trace: branch %d: %d points, %.2f Newton iterations a point, E %.10f at its minimum, %.1f s; it stopped at %s\n", (int)b, (int)br.n - 1, (double)its / (double)PetscMax(1, br.n), (double)br.pt[br.n - 1].E, MPI_Wtime() - t0, br.why));
  PetscCall(WriteBranch(st, b, &br));
  PetscCall(TraceBranchDestroy(&br));
  PetscCall(KeptPath(st, b, path));
  PetscCall(RemoveKept(st->gcomm, path));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Trace both branches (one per group, or both on one group), each into its file, unless it is
 * there from an earlier run. A branch that fails on one group stops the other group too, once
 * that one has kept its own branch: no rank is left waiting on a rank that has gone. */
static PetscErrorCode TraceBranches(Str *st, Vec saddle, Vec mode)
{
  StepOptions    po = st->so, eo = st->so;
  StepContext    points, ends;
  Image          im;
  TraceOptions   to = st->tp.to;
  PetscErrorCode ierr = PETSC_SUCCESS;
  PetscMPIInt    mine, worst;

  PetscFunctionBeginUser;
  PetscCall(StepMethodFind(st->comm, "newton", &po.method));
  eo.method = po.method;
  po.dt = TRACE_POINT_DT, po.newton.dt_max = PetscMax(po.newton.dt_max, TRACE_POINT_DT);
  PetscCall(StepContextCreate(&st->m.em, &po, "string", &points));
  PetscCall(StepContextCreate(&st->m.em, &eo, "string", &ends));
  PetscCall(ImageCreate(st->ctx.R, 0, &im));
  if (st->tp.ell_auto) to.ell = AutoEll(&st->im[0].con), to.ell_first = to.ell / 4;
  for (PetscInt b = 0; b < 2 && !ierr; b++) {
    char path[PETSC_MAX_PATH_LEN];
    if (StringOwner(2, st->ngroups, b) != st->group) continue;
    PetscCall(PetscSNPrintf(path, sizeof path, "%s/branch_%d.h5", st->run.o.dir, (int)b));
    if (!Exists(path)) ierr = TraceOneBranch(st, b, &points, &ends, &im, saddle, mode, to);
    else { /* done; a kept file is left only if a run stopped between the two */
      PetscCall(KeptPath(st, b, path));
      PetscCall(RemoveKept(st->gcomm, path));
    }
  }
  mine = (PetscMPIInt)ierr;
  PetscCallMPI(MPI_Allreduce(&mine, &worst, 1, MPI_INT, MPI_MAX, st->comm));
  PetscCall(ierr); /* its message is out already */
  PetscCheck(!worst, st->gcomm, worst, "trace: the other branch failed (its message above); this group's branch is kept for a restart");
  PetscCall(ImageDestroy(&im));
  PetscCall(StepContextDestroy(&points));
  PetscCall(StepContextDestroy(&ends));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The path from the start's minimum through the saddle to the end's, re-sampled into the
 * string's n images with the saddle one of them: each side at equal arc length by the cubic, the
 * images split between the sides by their lengths. The start is the branch whose minimum has
 * more components (the separated pair of a fusion). */
static PetscErrorCode Join(Str *st, Vec saddle, PetscInt *isaddle)
{
  PetscInt  nb[2], comps[2], n = st->n;
  Vec      *x[2], *side;
  PetscReal L[2], *s;

  PetscFunctionBeginUser;
  for (PetscInt b = 0; b < 2; b++) {
    PetscCall(ReadBranch(st, b, &nb[b], &x[b]));
    PetscCall(TopologyComponents(&st->s, &st->m.g, x[b][nb[b] - 1], &comps[b]));
  }
  PetscInt lo = comps[1] > comps[0] ? 1 : 0, hi = 1 - lo, m = PetscMax(nb[0], nb[1]) + 1;
  PetscCall(PetscMalloc2(m, &side, m, &s));
  for (PetscInt b = 0; b < 2; b++) {
    side[0] = saddle;
    for (PetscInt i = 0; i < nb[b]; i++) side[i + 1] = x[b][i];
    PetscCall(PathArcLength(&st->pm, nb[b] + 1, side, st->sm.tau, s));
    L[b] = s[nb[b]];
  }
  /* a branch stopped short of its minimum is joined by a free Newton, which may fall to the other
   * branch's minimum instead: then there is no path through the saddle */
  PetscReal d2;
  Energies  e;
  PetscCall(VecWAXPY(st->sm.tau, -1.0, x[0][nb[0] - 1], x[1][nb[1] - 1]));
  PetscCall(st->pm.inner(st->pm.ctx, st->sm.tau, st->sm.tau, &d2));
  PetscCall(EnergyEvaluate(&st->m.em, x[0][nb[0] - 1], &e));
  PetscCheck(PetscSqrtReal(d2) > 1e-3 * (L[0] + L[1]), st->comm, PETSC_ERR_NOT_CONVERGED, "trace: both branches end at the same minimum (E %.10f; %d and %d points): one stopped short of its own and fell to the other's (its line above says why it stopped)",
             (double)e.E, (int)nb[0] - 1, (int)nb[1] - 1);
  /* a branch whose points stopped far from its minimum was joined by a jump: re-sampled, the jump
   * would make images that are blends of two interfaces */
  PetscReal ell = st->tp.ell_auto ? AutoEll(&st->im[0].con) : st->tp.to.ell;
  for (PetscInt b = 0; b < 2; b++) {
    PetscReal dj;
    PetscCheck(nb[b] >= 2, st->comm, PETSC_ERR_PLIB, "trace: branch %d has no traced point", (int)b);
    PetscCall(PathArcLength(&st->pm, 2, x[b] + nb[b] - 2, st->sm.tau, s));
    dj = s[1];
    PetscCheck(dj <= ell, st->comm, PETSC_ERR_NOT_CONVERGED, "trace: branch %d's minimum is %.3g from its last traced point, beyond the largest step %.3g: its last stretch is not traced (its line above says why it stopped)", (int)b, (double)dj, (double)ell);
  }
  PetscInt ns = (PetscInt)round((PetscReal)(n - 1) * L[lo] / (L[lo] + L[hi]));
  ns = PetscMin(PetscMax(ns, 1), n - 2);
  /* the start's side from its minimum to the saddle: images 0 .. ns */
  for (PetscInt i = 0; i < nb[lo]; i++) side[i] = x[lo][nb[lo] - 1 - i];
  side[nb[lo]] = saddle;
  PetscCall(PathResample(&st->pm, PATH_CUBIC, nb[lo] + 1, side, ns + 1, st->phi, s));
  side[0] = saddle;
  for (PetscInt i = 0; i < nb[hi]; i++) side[i + 1] = x[hi][i];
  PetscCall(PathResample(&st->pm, PATH_CUBIC, nb[hi] + 1, side, n - ns, st->phi + ns, s));
  *isaddle = ns;
  PetscCall(PetscFree2(side, s));
  for (PetscInt b = 0; b < 2; b++) {
    for (PetscInt i = 0; i < nb[b]; i++) PetscCall(VecDestroy(&x[b][i]));
    PetscCall(PetscFree(x[b]));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The paper measures the fusion barrier from the separated spheres (its images 1 to 11, E = 1):
 * with -init_apart, the energy of the scene's pair drawn apart by its first distance, as drawn.
 * Not relaxed: apart, the pair has no stationary state (from 10 eps apart at R* = 10, Newton
 * joins the two into the adhered minimum). */
static PetscErrorCode Separated(Str *st)
{
  Vec      phi;
  Energies e;

  PetscFunctionBeginUser;
  st->E_separated = (PetscReal)NAN;
  if (!st->str.napart) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(VecDuplicate(st->phi[0], &phi));
  PetscCall(StringApartState(&st->s, st->str.apart[0], &st->m.g, phi));
  PetscCall(EnergyEvaluate(&st->m.em, phi, &e));
  st->E_separated = e.E;
  PetscCall(PetscFPrintf(st->comm, stderr, "string: trace: the pair drawn %g eps apart, as drawn: E %.10f, A and V off the path's by %.1e and %.1e\n", (double)st->str.apart[0], (double)e.E, (double)(e.A / st->im[0].con.A0 - 1), (double)(e.V / st->im[0].con.V0 - 1)));
  PetscCall(VecDestroy(&phi));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode NoStep(void *ctx, PetscInt i, StringMode mode, Vec tau, PetscReal *E, PetscReal *res)
{
  (void)ctx, (void)i, (void)mode, (void)tau, (void)E, (void)res;
  return PETSC_ERR_PLIB; /* a traced path is not iterated */
}

PetscErrorCode StringTrace(Str *st)
{
  char      saddle_file[PETSC_MAX_PATH_LEN];
  Vec       saddle, mode;
  PetscInt  isaddle = 0;
  PetscReal mult[CON_SLOTS], g;
  double    t0 = MPI_Wtime();

  PetscFunctionBeginUser;
  PetscCall(Ladder(st, saddle_file));
  PetscCall(VecDuplicate(st->phi[0], &saddle));
  PetscCall(VecDuplicate(st->phi[0], &mode));
  PetscCall(ReadSaddle(st, saddle_file, saddle, mode));
  /* the multipliers of the saddle: where the branches start from */
  PetscCall(VecCopy(saddle, st->im[0].phi));
  PetscCall(StepConstrainedGradient(&st->ctx, &st->im[0], NULL, NULL, mult, &g));
  for (PetscInt i = 0; i < st->n; i++) {
    for (PetscInt k = 0; k < CON_SLOTS; k++) *ConstraintsMultiplier(&st->im[i].con, k) = mult[k];
    st->im[i].con.started = PETSC_TRUE;
  }
  PetscCall(PetscFPrintf(st->comm, stderr, "string: trace: from the saddle in %s (E %.10f, constrained gradient %.2e)\n", saddle_file, (double)st->im[0].e.E, (double)g));
  PetscCall(TraceBranches(st, saddle, mode));
  PetscCall(StringMethodCreate(st->n, st->phi, &st->pm, PATH_CUBIC, PETSC_TRUE, 1, NoStep, st, st->cross, st->group, st->ngroups, &st->sm));
  PetscCall(Join(st, saddle, &isaddle));
  PetscCall(PathArcLength(&st->pm, st->n, st->phi, st->sm.tau, st->sm.s));
  st->sm.length = st->sm.s[st->n - 1], st->sm.climber = isaddle;
  /* each image's multipliers: its own least-squares ones (a traced path has no step's) */
  for (PetscInt i = 0; i < st->n; i++) {
    PetscCall(StepConstrainedGradient(&st->ctx, &st->im[i], NULL, NULL, mult, &g));
    for (PetscInt k = 0; k < CON_SLOTS; k++) *ConstraintsMultiplier(&st->im[i].con, k) = mult[k];
  }
  PetscCall(Separated(st));
  st->path_s += MPI_Wtime() - t0;
  PetscCall(VecDestroy(&saddle));
  st->mode = mode;
  PetscFunctionReturn(PETSC_SUCCESS);
}
