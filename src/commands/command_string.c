/* `vesicle string`: the minimal energy path between two states by the simplified string method:
 * images stepped through one shared step context (normal to the path, climbing, or free at the
 * ends), re-placed at equal L2 arc length, by the shared run loop; mep.csv, the saddle and the
 * barriers, string.h5 with an XDMF series, and atomic checkpoints in the run's folder. */
#include "commands/commands.h"
#include "commands/string_run.h"
#include "base/options.h"
#include "model/scene.h"
#include "model/model.h"
#include "step/step.h"
#include "run/run.h"
#include "model/topology.h"
#include "path/string_method.h"
#include "path/first_path.h"
#include "analysis/path_analysis.h"
#include "analysis/index.h"
#include "model/shapes.h"
#include <math.h>
#include <stdio.h>
#include <string.h>


#define USER_CHECK(cond, ...) PetscCheck(cond, comm, PETSC_ERR_USER_INPUT, __VA_ARGS__)
/* |phi| stays near 1 (a tanh profile); far beyond, a step has blown up before it overflows */
#define PHI_BLOWN 1e3

static PetscReal Fig(const Str *st, int k, PetscInt i)
{
  return st->fig[k * st->n + i];
}

/* What the images' owners know, on every rank: energies before the last step, constraint state,
 * solver work; with measure, the topology too (collective per image: only at the end). */
static PetscErrorCode GatherFigures(Str *st, PetscBool components)
{
  PetscInt n = st->n;

  PetscFunctionBeginUser;
  PetscCall(PetscArrayzero(st->fig, NFIG * n));
  for (PetscInt i = st->sm.lo; i < st->sm.hi; i++) {
    const Image *im = &st->im[i];
    PetscReal   *f  = st->fig;
    f[F_E * n + i] = im->e.E, f[F_EB * n + i] = im->e.EB, f[F_EG * n + i] = im->e.EG, f[F_A * n + i] = im->e.A, f[F_V * n + i] = im->e.V, f[F_V_RED * n + i] = im->e.v;
    f[F_EGUNIT * n + i] = im->e.EGunit, f[F_GAMMA * n + i] = im->con.gamma, f[F_DP * n + i] = im->con.dp, f[F_STARTED * n + i] = im->con.started;
    for (PetscInt d = 0; d < 3; d++) f[(F_F0 + d) * n + i] = im->con.f[d], f[(F_X0 + d) * n + i] = im->e.X[d];
    f[F_SOLVES * n + i] = im->solves, f[F_MISS * n + i] = im->miss, f[F_RESFULL * n + i] = im->resnorm;
    if (components) {
      PetscInt nc;
      PetscCall(TopologyComponents(&st->s, &st->m.g, im->phi, &nc));
      f[F_COMPONENTS * n + i] = nc;
    }
  }
  PetscCall(StringGather(&st->sm, NFIG, st->fig));
  /* every group holds every image's constraint state, for the checkpoint */
  for (PetscInt i = 0; i < n; i++) {
    Constraints *c = &st->im[i].con;
    c->gamma = Fig(st, F_GAMMA, i), c->dp = Fig(st, F_DP, i), c->started = (PetscBool)(Fig(st, F_STARTED, i) != 0);
    for (PetscInt d = 0; d < 3; d++) c->f[d] = Fig(st, F_F0 + d, i);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The string method's step of image i: the one step call in the image's role; a pinned end is
 * measured, not stepped. */
static PetscErrorCode StepImage(void *ctx, PetscInt i, StringMode mode, Vec tau, PetscReal *E, PetscReal *res)
{
  Str               *st    = (Str *)ctx;
  Image             *im    = &st->im[i];
  const StepRole     roles[] = {STEP_FREE, STEP_NORMAL, STEP_CLIMB};

  PetscFunctionBeginUser;
  if (mode == STRING_MEASURE) {
    PetscCall(StepMeasure(&st->ctx, im));
    im->solves = 0, im->miss = 0;
  } else PetscCall(StepTake(&st->ctx, im, &(StepAsk){.role = roles[mode], .tau = tau}));
  *E = im->e.E, *res = im->resnorm;
  if (mode != STRING_MEASURE) {
    PetscReal top;
    PetscCall(VecNorm(im->phi, NORM_INFINITY, &top));
    if (!(top < PHI_BLOWN)) *res = (PetscReal)INFINITY; /* the string method stops on it (PETSC_INFINITY is finite: a blown-up fusion_unequal string ran on) */
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The largest relative constraint errors over the images stepped (a pinned end is the input's):
 * of A, V and a held centroid (G_d / V0^(4/3), the largest over its directions). */
static void ConstraintErrors(const Str *st, PetscBool stepped_only, PetscReal *dA, PetscReal *dV, PetscReal *dG)
{
  const Constraints *c = &st->im[0].con;

  *dA = *dV = *dG = 0;
  for (PetscInt i = 0; i < st->n; i++) {
    Energies e = {.A = Fig(st, F_A, i), .V = Fig(st, F_V, i), .X = {Fig(st, F_X0, i), Fig(st, F_X1, i), Fig(st, F_X2, i)}};
    if (stepped_only && st->str.fix_ends && (i == 0 || i == st->n - 1)) continue;
    if (c->area) *dA = PetscMax(*dA, PetscAbsReal(e.A / c->A0 - 1));
    if (c->volume) *dV = PetscMax(*dV, PetscAbsReal(e.V / c->V0 - 1));
    for (PetscInt d = 0; d < 3; d++)
      if (c->centroid[d]) *dG = PetscMax(*dG, PetscAbsReal(ConstraintsRelative(c, &e, CON_CENTROID + d)));
  }
}

static const char *LogHeader = "iteration,t,residual,motion,E_saddle,alpha_saddle,highest,climber,length,dA_rel,dV_rel,solver_its,wall_s\n";

/* What the path knows of its convergence, for the step method's policy, before an iteration; the
 * string's motion is measured per unit of the step's time. */
static PetscErrorCode Prepare(Str *st)
{
  StepProgress p = {st->run.rs.step, st->sm.res_max, st->run.rs.res0};

  PetscFunctionBeginUser;
  PetscCall(StepPrepare(&st->ctx, &p));
  st->sm.dt = StepTime(&st->ctx);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Advance(void *ctx, Run *run, RunStep *stp)
{
  Str          *st = (Str *)ctx;
  StringMethod *sm = &st->sm;
  PetscReal     dA, dV, dG;

  PetscFunctionBeginUser;
  /* the climbing image starts once the string has settled: before, the highest image is not
   * near the saddle and would climb a path that is still moving */
  /* (a restart climbs from its first iteration's energies: the checkpoint holds none) */
  if (st->str.climb && sm->climber < 0 && sm->measured && sm->res_max <= st->str.climb_rtol * run->rs.res0) {
    PetscCall(StringStartClimbing(sm));
    PetscCall(PetscFPrintf(st->comm, stderr, "string: iteration %d: image %d climbs to the saddle (largest residual %.3e, %.2g of its first)\n", (int)run->rs.step, (int)sm->climber, (double)sm->res_max, (double)(sm->res_max / run->rs.res0)));
  }
  PetscCall(Prepare(st));
  PetscCall(StringIterate(sm));
  PetscCall(GatherFigures(st, PETSC_FALSE));
  ConstraintErrors(st, PETSC_TRUE, &dA, &dV, &dG);
  stp->E = sm->E_saddle, stp->residual = sm->res_max, stp->motion = sm->motion;
  stp->constraints_met = (PetscBool)(dA < run->o.ctol && dV < run->o.ctol && dG < run->o.ctol);
  stp->its = 0, stp->miss = 0;
  for (PetscInt i = 0; i < st->n; i++) stp->its += (PetscInt)Fig(st, F_SOLVES, i), stp->miss = PetscMax(stp->miss, Fig(st, F_MISS, i));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Log(void *ctx, Run *run, const RunStep *stp)
{
  Str                *st = (Str *)ctx;
  const StringMethod *sm = &st->sm;
  PetscReal           dA, dV, dG;
  char                row[1024];

  PetscFunctionBeginUser;
  ConstraintErrors(st, PETSC_TRUE, &dA, &dV, &dG);
  PetscCall(PetscSNPrintf(row, sizeof row, "%d,%.17g,%.6e,%.6e,%.17g,%.6f,%d,%d,%.17g,%.3e,%.3e,%d,%.3f\n", (int)run->rs.step, (double)run->rs.t, (double)sm->res_max, (double)sm->motion, (double)sm->E_saddle, (double)sm->a_saddle, (int)sm->highest, (int)sm->climber, (double)sm->length,
                          (double)dA, (double)dV, (int)stp->its, RunWall(run)));
  PetscCall(OutputLogRow(&run->out, row));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Group 0 holds every image and writes the files; the others learn whether it failed, so no rank
 * waits for a group that stopped (group 0 has reported the error). */
static PetscErrorCode Agree(Str *st, PetscErrorCode ierr)
{
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &ierr, 1, MPI_INT, MPI_MAX, st->comm));
  PetscFunctionReturn(ierr);
}

/* The image datasets image_000 ..., with each image's constraint state (tables[i]), in stem.h5. */
static PetscErrorCode WriteImages(Str *st, const char *stem, StateAttrs *tables, PetscBool xdmf)
{
  FieldData     *f;
  char         (*names)[16];
  const char   **np;
  PetscReal     *t;
  PetscErrorCode ierr = PETSC_SUCCESS;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc4(st->n, &f, st->n, &names, st->n, &np, st->n, &t));
  for (PetscInt i = 0; i < st->n; i++) {
    PetscCall(PetscSNPrintf(names[i], sizeof names[i], "image_%03d", (int)i));
    f[i] = (FieldData){st->phi[i], names[i], tables ? &tables[i] : NULL}, np[i] = names[i], t[i] = (PetscReal)i;
  }
  if (st->group == 0) {
    ierr = OutputWriteFields(&st->run.out, &st->s, &st->m.g, stem, st->n, f, PETSC_FALSE, 0);
    if (!ierr && xdmf) {
      char h5[PETSC_MAX_PATH_LEN], xmf[PETSC_MAX_PATH_LEN], px[PETSC_MAX_PATH_LEN];
      PetscCall(PetscSNPrintf(h5, sizeof h5, "%s.h5", stem));
      PetscCall(PetscSNPrintf(xmf, sizeof xmf, "%s.xmf", stem));
      PetscCall(OutputPath(&st->run.out, xmf, px));
      ierr = XdmfWriteSeries(&st->m.g, px, h5, st->n, np, "phi", t);
    }
  }
  PetscCall(PetscFree4(f, names, np, t));
  PetscCall(Agree(st, ierr));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Checkpoint attributes: every image's multipliers; on image 0 also the run's state, the shared
 * targets and penalties, the image count and the climbing image. */
static PetscErrorCode CheckpointTables(Str *st, StateAttrs **tables, PetscInt *images)
{
  StateAttrs *t;

  PetscFunctionBeginUser;
  PetscCall(PetscCalloc1(st->n, &t));
  for (PetscInt i = 0; i < st->n; i++) {
    Constraints *c = &st->im[i].con;
    StateAttrsReal(&t[i], "gamma", &c->gamma);
    StateAttrsReal(&t[i], "dp", &c->dp);
    StateAttrsBool(&t[i], "started", &c->started);
    ConstraintsCentroidAttrs(c, st->m.g.axisymmetric, &t[i]);
    PetscCall(StepImageAttrs(&st->ctx, &st->im[i], &t[i]));
  }
  Constraints *c0 = &st->im[0].con;
  RunStateAttrs(&st->run, &t[0]);
  StateAttrsReal(&t[0], "A0", &c0->A0);
  StateAttrsReal(&t[0], "V0", &c0->V0);
  StateAttrsReal(&t[0], "M1", &c0->M1);
  StateAttrsReal(&t[0], "M2", &c0->M2);
  StateAttrsInt(&t[0], "images", images);
  StateAttrsInt(&t[0], "climber", &st->climber);
  StateAttrsReal(&t[0], "res_max", &st->res_max);
  PetscCall(StepAttrs(&st->ctx, &t[0]));
  *tables = t;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Each group steps its own images, and group 0 writes the checkpoint: the step method's state of
 * every image is sent from its owner first (the values its checkpoint attributes point at). */
static PetscErrorCode ShareStepState(Str *st)
{
  PetscInt    n = st->n, m;
  PetscReal  *x;
  StateAttrs  t = {0};

  PetscFunctionBeginUser;
  if (st->ngroups == 1) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(StepImageAttrs(&st->ctx, &st->im[0], &t));
  m = t.n;
  if (!m) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(PetscCalloc1(n * m, &x));
  for (PetscInt i = st->sm.lo; i < st->sm.hi; i++) {
    t.n = 0;
    PetscCall(StepImageAttrs(&st->ctx, &st->im[i], &t));
    for (PetscInt k = 0; k < m; k++) x[k * n + i] = StateAttrGet(&t.a[k]);
  }
  PetscCall(StringGather(&st->sm, m, x));
  for (PetscInt i = 0; i < n; i++) {
    t.n = 0;
    PetscCall(StepImageAttrs(&st->ctx, &st->im[i], &t));
    for (PetscInt k = 0; k < m; k++) StateAttrSet(&t.a[k], x[k * n + i]);
  }
  PetscCall(PetscFree(x));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode WriteCheckpoint(Str *st)
{
  StateAttrs *t;
  PetscInt    images = st->n;

  PetscFunctionBeginUser;
  PetscCall(ShareStepState(st));
  st->climber = st->sm.climber, st->res_max = st->sm.res_max;
  PetscCall(CheckpointTables(st, &t, &images));
  PetscCall(WriteImages(st, "checkpoint", t, PETSC_FALSE));
  PetscCall(PetscFree(t));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Every group reads every image; the targets and penalties are image 0's, shared by all. */
static PetscErrorCode ReadCheckpoint(Str *st)
{
  MPI_Comm    comm = st->comm;
  StateAttrs *t;
  PetscInt    images = -1;
  char        path[PETSC_MAX_PATH_LEN], name[16];

  PetscFunctionBeginUser;
  PetscCall(CheckpointTables(st, &t, &images));
  PetscCall(PetscSNPrintf(path, sizeof path, "%s/checkpoint.h5", st->run.o.dir));
  PetscCall(FieldReadState(&st->m.g, "-restart", path, "image_000", &t[0]));
  USER_CHECK(images == st->n, "-images: the run in %s has %d images, not %d", st->run.o.dir, (int)images, (int)st->n);
  for (PetscInt i = 0; i < st->n; i++) {
    PetscCall(PetscSNPrintf(name, sizeof name, "image_%03d", (int)i));
    PetscCall(FieldRead(&st->m.g, path, name, st->phi[i]));
    if (i) PetscCall(FieldReadState(&st->m.g, "-restart", path, name, &t[i]));
    st->im[i].con.A0 = st->im[0].con.A0, st->im[i].con.V0 = st->im[0].con.V0, st->im[i].con.M1 = st->im[0].con.M1, st->im[i].con.M2 = st->im[0].con.M2;
  }
  PetscCall(PetscFree(t));
  RunResume(&st->run);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Snapshot(void *ctx, Run *run, const char *stem)
{
  (void)run;
  return WriteImages((Str *)ctx, stem, NULL, PETSC_TRUE);
}

static PetscErrorCode Checkpoint(void *ctx, Run *run)
{
  (void)run;
  return WriteCheckpoint((Str *)ctx);
}

static PetscErrorCode ProgressText(void *ctx, Run *run, char *buf, size_t len)
{
  Str *st = (Str *)ctx;

  PetscFunctionBeginUser;
  (void)run;
  PetscCall(PetscSNPrintf(buf, len, "largest residual %.3e  motion %.3e  saddle %.8f at alpha %.3f%s", (double)st->sm.res_max, (double)st->sm.motion, (double)st->sm.E_saddle, (double)st->sm.a_saddle, st->sm.climber >= 0 ? " (climbing)" : ""));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* forces.h5 (force_NNN: the vector f, force_normal_NNN, and with walls force_wall_NNN) from group
 * 0, and string.xmf showing phi and those of every image, a series ParaView steps through. */
static PetscErrorCode WriteForces(Str *st)
{
  PetscInt       n = st->n, k = st->pa.fw ? 3 : 2; /* fields per image in forces.h5 */
  FieldData     *f;
  XdmfAttribute *a;
  char         (*names)[4][24];
  PetscReal     *t;
  PetscErrorCode ierr = PETSC_SUCCESS;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc4(k * n, &f, (k + 1) * n, &a, n, &names, n, &t));
  for (PetscInt i = 0; i < n; i++) {
    PetscCall(PetscSNPrintf(names[i][0], sizeof names[i][0], "image_%03d", (int)i));
    PetscCall(PetscSNPrintf(names[i][1], sizeof names[i][1], "force_%03d", (int)i));
    PetscCall(PetscSNPrintf(names[i][2], sizeof names[i][2], "force_normal_%03d", (int)i));
    PetscCall(PetscSNPrintf(names[i][3], sizeof names[i][3], "force_wall_%03d", (int)i));
    if (st->group == 0) f[k * i] = (FieldData){st->pa.f[i], names[i][1], NULL}, f[k * i + 1] = (FieldData){st->pa.fn[i], names[i][2], NULL};
    if (st->group == 0 && k == 3) f[k * i + 2] = (FieldData){st->pa.fw[i], names[i][3], NULL};
    a[(k + 1) * i]     = (XdmfAttribute){"string.h5", names[i][0], "phi", PETSC_FALSE};
    a[(k + 1) * i + 1] = (XdmfAttribute){"forces.h5", names[i][1], "force", PETSC_TRUE};
    a[(k + 1) * i + 2] = (XdmfAttribute){"forces.h5", names[i][2], "force_normal", PETSC_FALSE};
    if (k == 3) a[(k + 1) * i + 3] = (XdmfAttribute){"forces.h5", names[i][3], "force_wall", PETSC_TRUE};
    t[i] = (PetscReal)i;
  }
  if (st->group == 0) {
    char xmf[PETSC_MAX_PATH_LEN];
    ierr = OutputWriteFields(&st->run.out, &st->s, &st->m.g, "forces", k * n, f, PETSC_FALSE, 0);
    if (!ierr) ierr = OutputPath(&st->run.out, "string.xmf", xmf);
    if (!ierr) ierr = XdmfWriteCollection(&st->m.g, xmf, n, k + 1, a, t, PETSC_TRUE);
  }
  PetscCall(PetscFree4(f, a, names, t));
  PetscCall(Agree(st, ierr));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* A CSV field: the number, or nothing where there is none (no neck, no curve). */
static const char *Csv(char buf[32], PetscReal x)
{
  if (isfinite(x)) snprintf(buf, 32, "%.10g", (double)x);
  else buf[0] = 0;
  return buf;
}

/* forces.csv: the protein-force curve of the fission branch, from the saddle to the fused end. */
static PetscErrorCode WriteProteinCurve(Str *st)
{
  const ProteinCurve *pc = &st->pa.pc;
  size_t              len = 256 + 160 * (size_t)(pc->n + 1), k;
  char               *text, b[5][32];

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(len, &text));
  k = (size_t)snprintf(text, len, "image,alpha,neck_r_nm,dE_kT,slope_pN,f_p_pN\n");
  for (PetscInt j = 0; j < pc->n && k < len; j++) {
    PetscInt i = pc->image[j];
    k += (size_t)snprintf(text + k, len - k, "%d,%s,%s,%s,%s,%s\n", (int)i, Csv(b[0], st->sm.s[i] / st->sm.length), Csv(b[1], pc->r_nm[j]), Csv(b[2], pc->dE_kT[j]), Csv(b[3], pc->slope_pN[j]), Csv(b[4], pc->fp_pN[j]));
  }
  PetscCheck(k < len, st->comm, PETSC_ERR_PLIB, "forces.csv: buffer too small");
  PetscCall(OutputWriteText(&st->run.out, "forces.csv", text));
  PetscCall(PetscFree(text));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The saddle: the climbing image, or the spline's maximum through the final energies. */
static PetscErrorCode SaddleOf(Str *st, PetscReal *E, PetscReal *alpha, PetscInt *image, PetscReal *res)
{
  StringMethod *sm = &st->sm;
  PetscReal    *a, *e;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc2(st->n, &a, st->n, &e));
  for (PetscInt i = 0; i < st->n; i++) a[i] = sm->s[i] / sm->length, e[i] = st->im[i].e.E;
  *image = 0;
  for (PetscInt i = 1; i < st->n; i++)
    if (e[i] > e[*image]) *image = i;
  if (sm->climber >= 0) *image = sm->climber, *E = e[sm->climber], *alpha = a[sm->climber], *res = Fig(st, F_RESFULL, sm->climber);
  else {
    PetscCall(PathSplineMax(st->n, a, e, alpha, E));
    *res = (PetscReal)NAN;
  }
  PetscCall(PetscFree2(a, e));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode WriteMep(Str *st)
{
  size_t len = 256 + 768 * (size_t)st->n, k;
  char  *text, b[6][32];

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(len, &text));
  k = (size_t)snprintf(text, len, "image,alpha,E,E_B,E_G,A,V,v,euler,components,residual,residual_full,normal_gradient,neck_r,neck_z,neck_Z,E_G_neck,E_G_neck_sharp,force_max\n");
  for (PetscInt i = 0; i < st->n && k < len; i++) {
    const Neck *nk = &st->pa.neck[i];
    PetscReal   none = (PetscReal)NAN;
    k += (size_t)snprintf(text + k, len - k, "%d,%.10f,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.6f,%d,%.6e,%.6e,%.6e,%s,%s,%s,%s,%s,%s\n", (int)i, (double)(st->sm.s[i] / st->sm.length), (double)Fig(st, F_E, i), (double)Fig(st, F_EB, i), (double)Fig(st, F_EG, i), (double)Fig(st, F_A, i), (double)Fig(st, F_V, i),
                          (double)Fig(st, F_V_RED, i), (double)TopologyEuler(Fig(st, F_EGUNIT, i)), (int)Fig(st, F_COMPONENTS, i), (double)st->sm.res[i], (double)Fig(st, F_RESFULL, i), (double)Fig(st, F_NGRAD, i), Csv(b[0], nk->found ? nk->r : none), Csv(b[1], nk->found ? nk->z : none),
                          Csv(b[2], nk->found ? nk->Z[1] : none), Csv(b[3], nk->found ? nk->EG : none), Csv(b[4], nk->found ? nk->EGsharp : none), Csv(b[5], st->pa.fmax[i]));
  }
  PetscCheck(k < len, st->comm, PETSC_ERR_PLIB, "mep.csv: buffer too small");
  PetscCall(OutputWriteText(&st->run.out, "mep.csv", text));
  PetscCall(PetscFree(text));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode WriteSummary(Str *st, const char *status)
{
  const StringMethod *sm = &st->sm;
  PetscInt            n = st->n, img = 0;
  PetscReal           ng = 0, Es = 0, as = 0, rs = 0, dA, dV, dG, kT = 8 * PETSC_PI * st->str.units.kappa_kT;
  PetscReal           E0 = st->im[0].e.E, E1 = st->im[n - 1].e.E;
  char                text[8192], b[26][32], kappa[32], cells[64], lam[1536] = "", hold[256], dg[64] = "";
  const PathAnalysis *pa = &st->pa;
  PetscReal           none = (PetscReal)NAN, eps = st->str.units.eps_nm;
  /* the separated pair: a string's first image with -init_apart, a traced path's drawn pair */
  PetscReal Esep = st->tp.kind == STRING_PATH_TRACE ? st->E_separated : (st->str.napart ? E0 : none);

  PetscFunctionBeginUser;
  for (PetscInt k = 0; st->index_k && sm->climber >= 0 && k < st->ix.nconv; k++) {
    char num[40];
    PetscCall(PetscSNPrintf(num, sizeof num, "%s%s", k ? ", " : "", JsonNumber(b[21], 32, st->ix.lambda[k])));
    PetscCall(PetscStrlcat(lam, num, sizeof lam));
  }
  PetscCall(SaddleOf(st, &Es, &as, &img, &rs));
  PetscCall(PetscSNPrintf(cells, sizeof cells, st->s.dim == 3 ? "%d, %d, %d" : "%d, %d", (int)st->s.cells[0], (int)st->s.cells[1], (int)st->s.cells[2]));
  ConstraintErrors(st, PETSC_FALSE, &dA, &dV, &dG);
  if (st->im[0].con.centroid[0] || st->im[0].con.centroid[1] || st->im[0].con.centroid[2]) snprintf(dg, sizeof dg, " \"dG_rel\": %s,", JsonNumber(b[24], 32, dG));
  for (PetscInt i = 1; i < n - 1; i++) ng = PetscMax(ng, Fig(st, F_NGRAD, i));
  snprintf(text, sizeof text,
           "{\"status\": \"%s\", \"E_start\": %s, \"E_end\": %s, \"E_saddle\": %s, \"saddle_alpha\": %s, \"saddle_image\": %d, \"saddle_residual\": %s, \"climbing\": %s,\n"
           " \"barrier_forward\": %s, \"barrier_backward\": %s, \"kappa_kT\": %.17g, \"barrier_forward_kT\": %s, \"barrier_backward_kT\": %s,\n"
           " \"components_start\": %d, \"components_end\": %d, \"dA_rel\": %s, \"dV_rel\": %s, \"A0\": %.17g, \"V0\": %.17g,\n"
           "%s%s \"iterations\": %d, \"t\": %.17g, \"normal_gradient_max\": %s, \"residual\": %s, \"motion\": %s, \"length\": %s, \"wall_s\": %.3f, \"setup_s\": %.3f, \"projection_misses\": %d,\n"
           " \"images\": %d, \"rank_groups\": %d, \"reparam\": \"%s\", \"ends\": \"%s\", \"step\": \"%s\", \"constraint_method\": \"%s\", \"dt\": %.17g, \"mobility\": %.17g,\n"
           " \"geometry\": \"%s\", \"cells\": [%s], \"kG\": %s, \"kG_field\": \"%s\", \"m\": %.17g, \"solver\": \"%s\", \"model_s\": %.3f, \"solve_s\": %.3f,\n"
           " \"eps_nm\": %.17g, \"E_G_neck_max\": %s, \"neck_r0\": %s, \"neck_r_max\": %s, \"delta_r_nm\": %s, \"f_p_pN\": %s,\n"
           " \"saddle_index\": %s, \"saddle_eigenvalues\": [%s], \"path\": \"%s\", \"path_s\": %.3f, \"E_separated\": %s, \"barrier_forward_separated\": %s}\n",
           status, JsonNumber(b[0], 32, E0), JsonNumber(b[1], 32, E1), JsonNumber(b[2], 32, Es), JsonNumber(b[3], 32, as), (int)img, JsonNumber(b[4], 32, rs), sm->climber >= 0 ? "true" : "false", JsonNumber(b[5], 32, Es - E0), JsonNumber(b[6], 32, Es - E1), (double)st->str.units.kappa_kT,
           JsonNumber(b[7], 32, (Es - E0) * kT), JsonNumber(b[8], 32, (Es - E1) * kT), (int)Fig(st, F_COMPONENTS, 0), (int)Fig(st, F_COMPONENTS, n - 1), JsonNumber(b[9], 32, dA), JsonNumber(b[10], 32, dV), (double)st->im[0].con.A0, (double)st->im[0].con.V0, dg, JsonCentroid(hold, sizeof hold, &st->im[img].con, st->s.dim, st->im[img].con.f), (int)st->run.rs.step,
           (double)st->run.rs.t, JsonNumber(b[14], 32, ng), JsonNumber(b[11], 32, sm->res_max), JsonNumber(b[12], 32, sm->motion), JsonNumber(b[13], 32, sm->length), RunWall(&st->run), st->setup_s, (int)st->run.rs.misses, (int)n, (int)st->ngroups, PathInterpNames[st->str.interp], StringEndsNames[st->str.ends],
           st->so.method->name, ConstraintMethodNames[st->co.method], (double)st->so.dt, (double)st->so.M, GeometryNames[st->s.geometry], cells, JsonNumber(b[25], 32, GaussModulusConstant(&st->s.kG_field, st->s.kG)), GaussModulusKind(&st->s.kG_field), (double)st->s.m, HelmholtzSolverNames[st->ctx.opt.solver], st->ctx.t_model,
           st->ctx.t_solve, (double)eps, JsonNumber(b[15], 32, pa->neck ? pa->EGneck_max : none), JsonNumber(b[16], 32, pa->neck ? pa->pc.r0_nm / eps : none), JsonNumber(b[17], 32, pa->neck ? pa->pc.rmax_nm / eps : none), JsonNumber(b[18], 32, pa->neck ? pa->pc.delta_r_nm : none),
           JsonNumber(b[19], 32, pa->neck ? pa->pc.fp_mean_pN : none), st->index_k && sm->climber >= 0 && st->ix.nconv ? JsonNumber(b[20], 32, (PetscReal)st->ix.index) : "null", lam, StringPathNames[st->tp.kind], st->path_s, JsonNumber(b[22], 32, Esep), JsonNumber(b[23], 32, Es - Esep));
  PetscCall(OutputWriteText(&st->run.out, "summary.json", text));
  snprintf(kappa, sizeof kappa, "%g", (double)st->str.units.kappa_kT); /* PetscFPrintf writes %g of 20 as "20." */
  char what[64]; /* a traced path has no iterations of its own: its stages and points do */
  if (st->tp.kind == STRING_PATH_TRACE) PetscCall(PetscSNPrintf(what, sizeof what, "the traced path (%s)", status));
  else PetscCall(PetscSNPrintf(what, sizeof what, "%s after %d iterations", status, (int)st->run.rs.step));
  PetscCall(PetscFPrintf(st->comm, stderr, "string: %s: E_start %.8f, E_end %.8f, saddle %.8f at alpha %.4f (image %d%s); barriers %.6f forward, %.6f backward (%.1f and %.1f k_BT at k = %s k_BT); %.1f s (and %.1f s for %s); see %s\n", what, (double)E0, (double)E1, (double)Es, (double)as, (int)img,
                         sm->climber >= 0 ? (st->tp.kind == STRING_PATH_TRACE ? ", the traced path's saddle" : ", climbing") : ", spline", (double)(Es - E0), (double)(Es - E1), (double)((Es - E0) * kT), (double)((Es - E1) * kT), kappa, RunWall(&st->run), st->tp.kind == STRING_PATH_TRACE ? st->path_s : st->setup_s, st->tp.kind == STRING_PATH_TRACE ? "the saddle's ladder and the tracing" : "the first path and the ends", st->run.o.dir));
  if (st->tp.kind == STRING_PATH_TRACE && !PetscIsNanReal(Esep)) PetscCall(PetscFPrintf(st->comm, stderr, "string: from the pair drawn apart (E %.8f): the fusion barrier %.6f (%.1f k_BT)\n", (double)Esep, (double)(Es - Esep), (double)((Es - Esep) * kT)));
  if (pa->neck && pa->pc.n)
    PetscCall(PetscFPrintf(st->comm, stderr, "string: fission: the neck widens from r_0 = %.3f eps at the saddle to r_max = %.3f eps at the end, delta r = %.1f nm at eps = %.4g nm; f_p = barrier_backward / delta r = %.1f pN; the neck's Gaussian energy reaches %.4f (forces.csv, mep.csv)\n", (double)(pa->pc.r0_nm / eps),
                           (double)(pa->pc.rmax_nm / eps), (double)pa->pc.delta_r_nm, (double)eps, (double)pa->pc.fp_mean_pN, (double)pa->EGneck_max));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* saddle.h5 (dataset phi, with its multipliers, and saddle.xmf): the climbing image alone, so that
 * every command's -init reads the transition state (vesicle forces, relax -step newton). */
static PetscErrorCode WriteSaddle(Str *st)
{
  PetscInt       c = st->sm.climber, nf = 1;
  StateAttrs     t = {0}, tm = {0};
  FieldData      f[2];
  PetscErrorCode ierr = PETSC_SUCCESS;

  PetscFunctionBeginUser;
  if (c < 0) PetscFunctionReturn(PETSC_SUCCESS);
  StateAttrsReal(&t, "gamma", &st->im[c].con.gamma);
  StateAttrsReal(&t, "dp", &st->im[c].con.dp);
  ConstraintsCentroidAttrs(&st->im[c].con, st->m.g.axisymmetric, &t);
  f[0] = (FieldData){st->phi[c], "phi", &t};
  if (st->group == 0 && st->index_k && st->ix.nconv) {
    StateAttrsReal(&tm, "eigenvalue", &st->ix.lambda[0]);
    f[nf++] = (FieldData){st->ix.modes[0], "mode", &tm};
  }
  if (st->group == 0) ierr = OutputWriteFields(&st->run.out, &st->s, &st->m.g, "saddle", nf, f, PETSC_TRUE, (PetscReal)c);
  PetscCall(Agree(st, ierr));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* -index: the lowest eigenpairs of the constrained Hessian at the climbing image, on group 0
 * (which holds every image); the index and the eigenvalues are sent to every rank. */
static PetscErrorCode SaddleIndex(Str *st)
{
  PetscInt       c = st->sm.climber;
  PetscErrorCode ierr = PETSC_SUCCESS;
  PetscReal      buf[2 + INDEX_MAX_PAIRS];

  PetscFunctionBeginUser;
  if (!st->index_k || c < 0) PetscFunctionReturn(PETSC_SUCCESS);
  /* a traced path's saddle: Davidson started from its search's unstable mode */
  const IndexSolveOptions o = {st->mode, INDEX_MARGIN, 1e-8, 2000, NULL, PETSC_FALSE};
  if (st->group == 0) ierr = st->mode ? HessianIndexSolve(&st->ctx, &st->im[c], st->index_k, &o, &st->ix) : HessianIndex(&st->ctx, &st->im[c], st->index_k, &st->ix);
  PetscCall(Agree(st, ierr));
  buf[0] = (PetscReal)st->ix.index, buf[1] = (PetscReal)st->ix.nconv;
  for (PetscInt k = 0; k < INDEX_MAX_PAIRS; k++) buf[2 + k] = st->ix.lambda[k];
  PetscCallMPI(MPI_Bcast(buf, 2 + INDEX_MAX_PAIRS, MPIU_REAL, 0, st->comm));
  st->ix.index = (PetscInt)buf[0], st->ix.nconv = (PetscInt)buf[1];
  for (PetscInt k = 0; k < INDEX_MAX_PAIRS; k++) st->ix.lambda[k] = buf[2 + k];
  if (!st->ix.nconv) {
    PetscCall(PetscFPrintf(st->comm, stderr, "string: the saddle's (image %d) index is unknown: the eigensolver converged no pair (%.2f s)\n", (int)c, st->ix.wall));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  PetscCall(PetscFPrintf(st->comm, stderr, "string: the saddle (image %d) has index %d: lowest eigenvalues %.6g, %.6g (%s, %.2f s); its unstable mode in saddle.h5\n", (int)c, (int)st->ix.index, (double)st->ix.lambda[0], (double)(st->ix.nconv > 1 ? st->ix.lambda[1] : NAN),
                         st->group == 0 ? st->ix.method : "", st->ix.wall));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The final string's figures: every image measured where the last iteration left it, and the
 * check of the result: the constrained gradient's part normal to the final string (the central
 * tangent; at the ends all of it), with its own least-squares multipliers. Then what is read off
 * it: necks everywhere (every group, for its own mep.csv figures), forces where they are written. */
PetscErrorCode StringFinish(Str *st, const char *status)
{
  PetscReal *ng, Es, as, rs;
  PetscInt   img;

  PetscFunctionBeginUser;
  PetscCall(PetscCalloc1(st->n, &ng));
  for (PetscInt i = st->sm.lo; i < st->sm.hi; i++) {
    PetscBool interior = (PetscBool)(i > 0 && i < st->n - 1);
    if (interior) PetscCall(PathTangent(&st->pm, st->n, st->phi, i, st->sm.tau));
    PetscCall(StepNormalGradient(&st->ctx, &st->im[i], interior ? st->sm.tau : NULL, &ng[i]));
    PetscCall(StepMeasure(&st->ctx, &st->im[i]));
  }
  PetscCall(GatherFigures(st, PETSC_TRUE));
  PetscCall(StringGather(&st->sm, 1, ng));
  for (PetscInt i = 0; i < st->n; i++) st->fig[F_NGRAD * st->n + i] = ng[i];
  /* a traced path's images had no iteration: their residual is the normal gradient */
  if (st->tp.kind == STRING_PATH_TRACE)
    for (PetscInt i = 0; i < st->n; i++) st->sm.res[i] = ng[i];
  PetscCall(PetscFree(ng));
  for (PetscInt i = 0; i < st->n; i++) st->im[i].e.E = Fig(st, F_E, i);
  PetscCall(SaddleOf(st, &Es, &as, &img, &rs));
  PetscCall(Agree(st, PathAnalyse(&st->ctx, &st->s, st->n, st->im, (PetscBool)(st->group == 0), img, st->str.units, &st->pa)));
  st->run.rs.wall = RunWall(&st->run);
  PetscCall(WriteCheckpoint(st));
  PetscCall(WriteImages(st, "string", NULL, PETSC_FALSE));
  PetscCall(SaddleIndex(st));
  PetscCall(WriteSaddle(st));
  PetscCall(WriteForces(st));
  PetscCall(WriteMep(st));
  PetscCall(WriteProteinCurve(st));
  PetscCall(WriteSummary(st, status));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* One group per rank while there are images for them (the direct solve on each), more ranks than
 * images share each image's grid: the largest divisor of the rank count not above the images. */
static PetscErrorCode SplitRanks(Str *st)
{
  PetscMPIInt size, rank, per;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(st->comm, &size));
  PetscCallMPI(MPI_Comm_rank(st->comm, &rank));
  st->ngroups = 1;
  for (PetscMPIInt g = 1; g <= size; g++)
    if (size % g == 0 && g <= st->n) st->ngroups = g;
  per       = size / st->ngroups;
  st->group = rank / per;
  PetscCallMPI(MPI_Comm_split(st->comm, st->group, rank, &st->gcomm));
  PetscCallMPI(MPI_Comm_split(st->comm, rank % per, st->group, &st->cross));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode ReadInput(MPI_Comm comm, Str *st, RunOptions *ro)
{
  PetscFunctionBeginUser;
  PetscCall(OptionsRecord(comm, st->given, sizeof st->given));
  PetscCall(OptionsValidate(comm));
  PetscCall(SceneFromOptions(comm, &st->s));
  PetscCall(StepOptionsFromOptions(comm, &st->so));
  USER_CHECK(st->so.anderson == 0, "-anderson: not with string (the re-placement of the images between steps is no fixed-point iteration of one image); expected 0");
  PetscCall(ConstraintOptionsFromOptions(comm, &st->co));
  PetscCall(StepCheckConstraints(comm, &st->so, (PetscBool)(st->co.method == CONSTRAINT_PROJECTION)));
  PetscCall(RunOptionsFromOptions(comm, ro));
  PetscCall(StringOptionsFromOptions(comm, &st->s, &st->str));
  PetscCall(TracePathOptionsFromOptions(comm, &st->s, &st->tp));
  PetscBool trace = (PetscBool)(st->tp.kind == STRING_PATH_TRACE);
  PetscCall(IndexOptionsFromOptions(comm, (PetscInt64)st->s.cells[0] * st->s.cells[1] * st->s.cells[2], (PetscInt)st->co.area + (PetscInt)st->co.volume + 3 * (PetscInt)st->co.centroid, &st->index_k));
  USER_CHECK(!st->index_k || st->str.climb || trace, "-index: the index is the climbing image's; expected -climb");
  USER_CHECK(!st->str.ends_newton || st->co.method == CONSTRAINT_PROJECTION, "-string_ends_newton: Newton solves for the exact multipliers; expected -constraint_method projection");
  USER_CHECK(!trace || st->co.method == CONSTRAINT_PROJECTION, "-path trace: the saddle and the traced points are solved for the exact multipliers; expected -constraint_method projection");
  USER_CHECK(!trace || !st->s.kG_field.file[0], "-kG_file: not with -path trace (a file's field is on one grid, the ladder's stages on others); expected -kG_patch<N> keys, which the ladder keeps fixed in eps");
  USER_CHECK(!trace || !st->co.centroid || st->tp.from[0], "-constrain centroid: with -path trace only from -trace_from (a ladder rescales the scene, and the centroid's target would move with it: not built); expected area,volume");
  PetscCall(GridCheckLayout(comm, st->s.dim, st->s.cells, st->s.layout));
  /* a traced path restarts from its stages' folders, its run.opts the sign of a run */
  PetscCall(OutputCheckFolder(comm, ro->dir, ro->restart, trace ? "run.opts" : "checkpoint.h5", "string"));
  if (ro->restart && !trace) {
    char ck[PETSC_MAX_PATH_LEN];
    PetscCall(PetscSNPrintf(ck, sizeof ck, "%s/checkpoint.h5", ro->dir));
    PetscCall(FieldCheck(comm, &st->s, "-restart", ck, "image_000"));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Shared targets (image 0's A and V unless given) and penalties (augmented: from image 0). */
static PetscErrorCode SetUpConstraints(MPI_Comm comm, Str *st)
{
  const ConstraintOptions *o = &st->co;
  Image                   *im0 = &st->im[0];
  PetscReal                sA = 0, sV = 0;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < st->n; i++) {
    Constraints *c = &st->im[i].con;
    c->area = o->area, c->volume = o->volume, c->method = o->method;
  }
  if (st->run.o.restart) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(StepConstraintScale(&st->ctx, im0, &sA, &sV));
  const Energies *e    = &im0->e;
  PetscReal       tiny = 1e-8 * PetscPowReal(st->m.g.h[0], st->m.g.dim - 1);
  USER_CHECK(!(o->area || o->volume || o->centroid) || (e->A > tiny && e->V > 0), "-constrain: the first image has no membrane (A = %g, V = %g): nothing to constrain", (double)e->A, (double)e->V);
  for (PetscInt i = 0; i < st->n; i++) {
    Constraints *c = &st->im[i].con;
    c->A0 = o->setA0 ? o->A0 : e->A;
    c->V0 = o->setV0 ? o->V0 : e->V;
    c->M1 = o->setM1 ? o->M1 : (sA > 0 ? 0.5 / sA : 0);
    c->M2 = o->setM2 ? o->M2 : 1.0 / sV;
    if (o->method == CONSTRAINT_PROJECTION) c->M1 = c->M2 = 0;
    PetscCall(ConstraintsSetCentroid(comm, c, o, &st->s, e)); /* image 0's: one target for all */
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Field v as group root holds it, on every group (the same cells across groups: cross). */
PetscErrorCode StringShareField(Str *st, Vec v, PetscMPIInt root)
{
  PetscScalar *a;

  PetscFunctionBeginUser;
  if (st->ngroups == 1) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(VecGetArray(v, &a));
  PetscCallMPI(MPI_Bcast(a, (PetscMPIInt)st->m.g.nlocal, MPIU_SCALAR, root, st->cross));
  PetscCall(VecRestoreArray(v, &a));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Every group built the same first path, but FFTW's measured plans may differ in round-off
 * between processes: group 0's image i is everyone's, so all groups start from the same string. */
static PetscErrorCode ShareFromFirstGroup(Str *st, PetscInt i)
{
  PetscFunctionBeginUser;
  PetscCall(StringShareField(st, st->phi[i], 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode ShareEnds(Str *st)
{
  PetscFunctionBeginUser;
  PetscCall(ShareFromFirstGroup(st, 0));
  PetscCall(ShareFromFirstGroup(st, st->n - 1));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode ShareFirstPath(Str *st)
{
  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < st->n; i++) PetscCall(ShareFromFirstGroup(st, i));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The states an end's owner kept, on every group. */
static PetscErrorCode ShareKeep(Str *st, PetscInt i, StateKeep *k)
{
  PetscMPIInt root = StringOwner(st->n, st->ngroups, i);
  PetscInt    n    = k->n;

  PetscFunctionBeginUser;
  if (st->ngroups == 1) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCallMPI(MPI_Bcast(&n, 1, MPIU_INT, root, st->cross));
  k->n = n;
  for (PetscInt j = 0; j < n; j++) PetscCall(StringShareField(st, k->v[j], root));
  PetscFunctionReturn(PETSC_SUCCESS);
}

#define ENDS_KEEP 64 /* an end's relaxation: the states it passes through, kept for the first path */

/* One end relaxed alone, its states kept, until its residual is ends_rtol of its first. */
static PetscErrorCode RelaxEnd(Str *st, StepContext *ctx, Image *im, const char *which, StateKeep *keep)
{
  PetscInt  k, nc0, nc;
  PetscReal res0 = 0;
  double    t0 = MPI_Wtime(), last = t0;

  PetscFunctionBeginUser;
  PetscCall(TopologyComponents(&st->s, &st->m.g, im->phi, &nc0));
  PetscCall(StepPrepare(ctx, NULL)); /* an image alone: its method starts afresh */
  PetscCall(StateKeepAdd(keep, 0, im->phi));
  for (k = 0; k < st->str.ends_steps; k++) {
    PetscErrorCode ierr = StepTake(ctx, im, &(StepAsk){.role = STEP_FREE});
    if (!ierr && PetscIsInfOrNanReal(im->resnorm)) ierr = PETSC_ERR_NOT_CONVERGED;
    PetscCheck(ierr != PETSC_ERR_NOT_CONVERGED || !PetscIsInfOrNanReal(im->resnorm), st->gcomm, PETSC_ERR_NOT_CONVERGED, "-string_ends relax: the %s image became NaN or Inf at step %d (a smaller -dt?)", which, (int)k);
    PetscCall(ierr);
    PetscCall(StateKeepAdd(keep, k + 1, im->phi));
    if (!k) res0 = im->resnorm;
    if (im->resnorm <= st->str.ends_rtol * res0) break;
    if (st->run.o.progress > 0 && MPI_Wtime() - last > st->run.o.progress) {
      last = MPI_Wtime();
      PetscCall(PetscFPrintf(st->gcomm, stderr, "string: relaxing the %s image: step %d, E %.10f, residual %.2e of its first, %.0f s\n", which, (int)k, (double)im->e.E, (double)(im->resnorm / res0), MPI_Wtime() - t0));
    }
  }
  PetscCall(StateKeepEnd(keep, PetscMin(k + 1, st->str.ends_steps), im->phi));
  PetscCall(ImageResetState(im)); /* the string's steps of it start afresh */
  PetscCall(PetscFPrintf(st->gcomm, stderr, "string: the %s image relaxed in %d %s steps (%.1f s): E %.10f, residual %.2e of its first%s\n", which, (int)k, ctx->opt.method->name, MPI_Wtime() - t0, (double)im->e.E, (double)(im->resnorm / res0), k == st->str.ends_steps ? " (-string_ends_steps reached)" : ""));
  /* an end that changes topology as it relaxes has left the first path's state for another
   * basin: the scene has no minimum there (a fused state that splits again), and the path is not
   * the topology change the user asked for */
  PetscCall(TopologyComponents(&st->s, &st->m.g, im->phi, &nc));
  if (nc != nc0) PetscCall(PetscFPrintf(st->gcomm, stderr, "string: warning: the %s image changed topology as it relaxed (%d to %d components): no minimum near the first path's %s, or its relaxation left it; the path's barriers are not its topology change's\n", which, (int)nc0, (int)nc, which));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* -string_ends relax: every group relaxes the ends it owns, alone (one image per step, not the
 * string's n), by the string's step, or by Newton with -string_ends_newton; then they are
 * pinned. The states each end passes through go into keep[0] (start) and keep[1] (end), on every
 * group. */
static PetscErrorCode RelaxEnds(Str *st, StateKeep keep[2])
{
  StringMethod *sm       = &st->sm;
  const char   *which[2] = {"start", "end"};
  StepContext   newton   = {0}, *ctx = &st->ctx;

  PetscFunctionBeginUser;
  if (st->str.ends_newton && strcmp(st->so.method->name, "newton")) {
    StepOptions no = st->so;
    PetscCall(StepMethodFind(st->comm, "newton", &no.method));
    PetscCall(StepContextCreate(&st->m.em, &no, "string", &newton));
    ctx = &newton;
  }
  for (int e = 0; e < 2; e++) {
    PetscInt i = e ? st->n - 1 : 0;
    PetscCall(StateKeepCreate(st->im[i].phi, ENDS_KEEP, &keep[e]));
    if (i >= sm->lo && i < sm->hi) PetscCall(RelaxEnd(st, ctx, &st->im[i], which[e], &keep[e]));
  }
  st->ctx.t_model += newton.t_model, st->ctx.t_solve += newton.t_solve;
  if (newton.em) PetscCall(StepContextDestroy(&newton));
  for (int e = 0; e < 2; e++) PetscCall(ShareKeep(st, e ? st->n - 1 : 0, &keep[e]));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The first path's images: its states re-sampled, with the ends' relaxations joined on. */
static PetscErrorCode FirstPath(Str *st, StateKeep *first)
{
  StateKeep keep[2] = {{0}, {0}};
  PetscBool relax   = (PetscBool)(st->str.ends == STRING_ENDS_RELAX);

  PetscFunctionBeginUser;
  if (relax) PetscCall(RelaxEnds(st, keep));
  PetscCall(StringJoinPath(&st->pm, st->str.interp, relax ? &keep[0] : NULL, first, relax ? &keep[1] : NULL, st->n, st->phi));
  PetscCall(ShareFirstPath(st));
  PetscCall(PathArcLength(&st->pm, st->n, st->phi, st->sm.tau, st->sm.s));
  st->sm.length = st->sm.s[st->n - 1];
  for (int e = 0; e < 2; e++) PetscCall(StateKeepDestroy(&keep[e]));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* -path trace: the images' constraints, targets from the scene's drawn field (a string's first
 * image), and the run's folder; the path itself is StringTrace's. */
static PetscErrorCode SetUpTrace(MPI_Comm comm, Str *st, RunOptions *ro)
{
  PetscFunctionBeginUser;
  PetscCall(ShapesFillField(&st->s, &st->m.g, st->phi[0]));
  PetscCall(StepEvaluate(&st->ctx, &st->im[0]));
  st->run.o.restart = PETSC_FALSE; /* the targets are the drawn field's on a restart too */
  PetscCall(SetUpConstraints(comm, st));
  st->run.o.restart = ro->restart;
  PetscCall(OutputOpen(comm, ro->dir, ro->restart, &st->run.out));
  if (!ro->restart) {
    char opts[sizeof st->given + 128];
    PetscCall(PetscSNPrintf(opts, sizeof opts, "# the options of this run; vesicle string -restart reads them first\n%s", st->given));
    PetscCall(OutputWriteText(&st->run.out, "run.opts", opts));
  }
  st->run.rs.t0 = MPI_Wtime();
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode SetUp(MPI_Comm comm, Str *st)
{
  RunOptions ro;

  double t0 = MPI_Wtime();

  PetscFunctionBeginUser;
  st->comm = comm;
  PetscCall(ReadInput(comm, st, &ro));
  st->n = st->str.images;
  PetscCall(SplitRanks(st));
  /* the direct solve where an image's grid sits on one rank (-solver auto, on the group) */
  PetscCall(ModelCreate(st->gcomm, &st->s, &st->m));
  PetscCall(StepContextCreate(&st->m.em, &st->so, "string", &st->ctx));
  RunInit(&st->run, comm, &ro, StepTime(&st->ctx), PETSC_FALSE); /* a Newton run's t counts iterations */
  st->pm = ModelMetric(&st->m.em);
  PetscCall(PetscCalloc3(st->n, &st->im, st->n, &st->phi, NFIG * st->n, &st->fig));
  for (PetscInt i = 0; i < st->n; i++) {
    PetscCall(ImageCreate(st->ctx.R, 0, &st->im[i]));
    PetscCall(ConstraintsSetCentroid(comm, &st->im[i].con, &st->co, &st->s, &st->im[i].e)); /* the flags, for the checkpoint's names */
    st->phi[i] = st->im[i].phi;
  }
  StateKeep first = {0};
  if (st->tp.kind == STRING_PATH_TRACE) PetscFunctionReturn(SetUpTrace(comm, st, &ro));
  if (ro.restart) PetscCall(ReadCheckpoint(st));
  else { /* its ends first: the constraints' targets are the start's, the ends relax from them */
    st->str.progress = ro.progress;
    PetscCall(StringFirstStates(comm, &st->s, &st->str, &st->so, &st->m.g, &st->pm, st->phi[0], &first));
    PetscCall(VecCopy(first.v[0], st->phi[0]));
    PetscCall(VecCopy(first.v[first.n - 1], st->phi[st->n - 1]));
    PetscCall(ShareEnds(st));
  }
  /* before any output is opened (a restarted log is cut back to the checkpoint's step) */
  if ((st->done = RunAlreadyConverged(&st->run))) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(SetUpConstraints(comm, st));
  /* the time per iteration is the step's (Prepare, before every iteration) */
  PetscCall(StringMethodCreate(st->n, st->phi, &st->pm, st->str.interp, st->str.fix_ends, StepTime(&st->ctx), StepImage, st, st->cross, st->group, st->ngroups, &st->sm));
  st->sm.upwind = st->str.upwind, st->sm.tangent = (StringTangent)st->str.tangent;
  if (ro.restart) st->sm.climber = st->climber, st->sm.res_max = st->res_max;
  else PetscCall(FirstPath(st, &first));
  PetscCall(StateKeepDestroy(&first));
  PetscCall(Prepare(st)); /* from here the images are a path's (the step method's policy) */
  PetscCall(OutputOpen(comm, ro.dir, ro.restart, &st->run.out));
  if (!ro.restart) {
    char opts[sizeof st->given + 128];
    PetscCall(PetscSNPrintf(opts, sizeof opts, "# the options of this run; vesicle string -restart reads them first\n%s", st->given));
    PetscCall(OutputWriteText(&st->run.out, "run.opts", opts));
  }
  PetscCall(OutputLogOpen(&st->run.out, "log.csv", LogHeader, ro.restart, st->run.rs.step));
  st->run.rs.t0 = MPI_Wtime();
  st->setup_s    = st->run.rs.t0 - t0;
  if (!ro.restart) PetscCall(WriteCheckpoint(st));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode CleanUp(Str *st)
{
  PetscFunctionBeginUser;
  PetscCall(OutputClose(&st->run.out));
  PetscCall(RunDestroy(&st->run));
  PetscCall(StringMethodDestroy(&st->sm));
  PetscCall(StringOptionsDestroy(&st->str));
  for (PetscInt i = 0; st->im && i < st->n; i++) PetscCall(ImageDestroy(&st->im[i]));
  PetscCall(PetscFree3(st->im, st->phi, st->fig));
  PetscCall(PathAnalysisDestroy(&st->pa));
  PetscCall(VecDestroy(&st->mode));
  PetscCall(IndexResultDestroy(&st->ix));
  PetscCall(StepContextDestroy(&st->ctx));
  PetscCall(ModelDestroy(&st->m));
  if (st->gcomm) PetscCallMPI(MPI_Comm_free(&st->gcomm));
  if (st->cross) PetscCallMPI(MPI_Comm_free(&st->cross));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CommandString(MPI_Comm comm)
{
  Str        *st;
  const char *status = "steps";
  RunProblem  p;

  PetscFunctionBeginUser;
  PetscCall(PetscCalloc1(1, &st));
  p                   = (RunProblem){"string", st, Advance, Log, Snapshot, Checkpoint, ProgressText, PETSC_TRUE};
  PetscErrorCode ierr = SetUp(comm, st);
  if (!ierr && st->done) PetscCall(RunReportConverged(&st->run, p.name));
  else if (!ierr && st->tp.kind == STRING_PATH_TRACE) {
    ierr   = StringTrace(st);
    status = "converged";
  } else if (!ierr) ierr = RunLoop(&st->run, &p, &status);
  if (!ierr && !st->done) ierr = StringFinish(st, status);
  /* the NaN stop; the checkpoint stays (a traced path that fails has no path to sum up: its stages'
   * and branches' files are what it kept) */
  else if (ierr == PETSC_ERR_NOT_CONVERGED && st->run.rs.t0 > 0 && st->tp.kind != STRING_PATH_TRACE) PetscCall(WriteSummary(st, "diverged"));
  PetscCall(CleanUp(st));
  PetscCall(PetscFree(st));
  PetscFunctionReturn(ierr);
}
