/* `vesicle relax`: the constrained Allen-Cahn gradient flow of a scene's field: one image stepped
 * through the shared step context by the shared run loop, with its log, summary, snapshots and
 * checkpoints in the run's folder. */
#include "commands/commands.h"
#include "base/options.h"
#include "model/scene.h"
#include "model/model.h"
#include "model/shapes.h"
#include "step/step.h"
#include "run/run.h"
#include "model/topology.h"
#include "analysis/index.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

typedef struct {
  Scene             s;
  StepOptions       so;
  ConstraintOptions co;
  Model              m; /* grid, differences, energy model */
  StepContext       ctx;
  Image             im;
  Run               run;
  PetscInt          index_k; /* -index: the lowest eigenpairs at the final state (0: none) */
  IndexResult       ix;
  PetscBool         done;         /* a restart of a run converged already: nothing to do */
  char              given[16384]; /* the options as given, for run.opts */
} Relax;

#define USER_CHECK(cond, ...) PetscCheck(cond, comm, PETSC_ERR_USER_INPUT, __VA_ARGS__)

static const char *LogHeader      = "step,t,E,E_aug,E_B,E_G,A,V,gamma,dp,residual,solver_its,wall_s,euler\n";
static const char *LogHeaderWalls = "step,t,E,E_aug,E_B,E_G,A,V,gamma,dp,residual,solver_its,wall_s,euler,E_W,A_contact\n";

static PetscErrorCode LogRow(Relax *rx, PetscInt its)
{
  const Energies *e = &rx->im.e;
  char            row[1024], walls[96] = "";

  PetscFunctionBeginUser;
  if (rx->s.walls.on) PetscCall(PetscSNPrintf(walls, sizeof walls, ",%.17g,%.17g", (double)e->EW, (double)e->Acontact));
  PetscCall(PetscSNPrintf(row, sizeof row, "%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.6e,%d,%.3f,%.6f%s\n", (int)rx->run.rs.step, (double)rx->run.rs.t, (double)e->E, (double)rx->im.Eaug, (double)e->EB, (double)e->EG, (double)e->A, (double)e->V,
                          (double)rx->im.con.gamma, (double)rx->im.con.dp, (double)rx->im.resnorm, (int)its, RunWall(&rx->run), (double)TopologyEuler(e->EGunit), walls));
  PetscCall(OutputLogRow(&rx->run.out, row));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The image's constraint state as checkpoint attributes, after the run's. */
static PetscErrorCode CheckpointAttrs(Relax *rx, StateAttrs *t)
{
  Constraints *c = &rx->im.con;

  PetscFunctionBeginUser;
  t->n           = 0;
  RunStateAttrs(&rx->run, t);
  StateAttrsReal(t, "gamma", &c->gamma);
  StateAttrsReal(t, "dp", &c->dp);
  StateAttrsReal(t, "A0", &c->A0);
  StateAttrsReal(t, "V0", &c->V0);
  StateAttrsReal(t, "M1", &c->M1);
  StateAttrsReal(t, "M2", &c->M2);
  StateAttrsBool(t, "started", &c->started);
  ConstraintsCentroidAttrs(c, rx->m.g.axisymmetric, t);
  PetscCall(StepAttrs(&rx->ctx, t));
  PetscCall(StepImageAttrs(&rx->ctx, &rx->im, t));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The field with the run's and the image's state, and the run's histories (so that a restart
 * goes on exactly where the run was, the steady test included). */
static PetscErrorCode WriteCheckpoint(Relax *rx)
{
  StateAttrs t;
  Vec        hist;
  FieldData  f[2];

  PetscFunctionBeginUser;
  PetscCall(CheckpointAttrs(rx, &t));
  PetscCall(RunHistoryPack(&rx->run, &hist));
  f[0] = (FieldData){rx->im.phi, "phi", &t};
  f[1] = (FieldData){hist, "run_history", NULL};
  PetscCall(OutputWriteFields(&rx->run.out, &rx->s, &rx->m.g, "checkpoint", 2, f, PETSC_FALSE, rx->run.rs.t));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode ReadCheckpoint(Relax *rx)
{
  StateAttrs t;
  Vec        hist;
  char       path[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  PetscCall(CheckpointAttrs(rx, &t));
  PetscCall(PetscSNPrintf(path, sizeof path, "%s/checkpoint.h5", rx->run.o.dir));
  PetscCall(FieldRead(&rx->m.g, path, "phi", rx->im.phi));
  PetscCall(FieldReadState(&rx->m.g, "-restart", path, "phi", &t));
  PetscCall(RunHistoryPack(&rx->run, &hist)); /* the vector to read into */
  PetscCall(FieldRead(&rx->m.g, path, "run_history", hist));
  PetscCall(RunHistoryUnpack(&rx->run));
  RunResume(&rx->run);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode WriteSnapshot(Relax *rx, const char *stem)
{
  FieldData f = {rx->im.phi, "phi", NULL};

  PetscFunctionBeginUser;
  PetscCall(OutputWriteFields(&rx->run.out, &rx->s, &rx->m.g, stem, 1, &f, PETSC_TRUE, rx->run.rs.t));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The run loop's view of the problem. */
static PetscErrorCode Advance(void *ctx, Run *run, RunStep *st)
{
  Relax *rx = (Relax *)ctx;

  PetscFunctionBeginUser;
  PetscCall(StepTake(&rx->ctx, &rx->im, &(StepAsk){.role = STEP_FREE}));
  st->E = rx->im.Eaug, st->residual = rx->im.resnorm, st->its = rx->im.solves, st->miss = rx->im.miss;
  st->constraints_met = ConstraintsMet(&rx->im.con, &rx->im.e, run->o.ctol);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Log(void *ctx, Run *run, const RunStep *st)
{
  (void)run;
  return LogRow((Relax *)ctx, st->its);
}

static PetscErrorCode Snapshot(void *ctx, Run *run, const char *stem)
{
  (void)run;
  return WriteSnapshot((Relax *)ctx, stem);
}

static PetscErrorCode Checkpoint(void *ctx, Run *run)
{
  (void)run;
  return WriteCheckpoint((Relax *)ctx);
}

static PetscErrorCode ProgressText(void *ctx, Run *run, char *buf, size_t len)
{
  Relax *rx = (Relax *)ctx;

  PetscFunctionBeginUser;
  (void)run;
  PetscCall(PetscSNPrintf(buf, len, "E %.10f  residual %.3e", (double)rx->im.e.E, (double)rx->im.resnorm));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* A JSON list of the first n values. */
static void JsonList(char *buf, size_t len, PetscInt n, const PetscReal *x)
{
  size_t used = 0;
  char   num[32];

  buf[0] = 0;
  for (PetscInt i = 0; i < n && used < len; i++) used += (size_t)snprintf(buf + used, len - used, "%s%s", i ? ", " : "", JsonNumber(num, sizeof num, x[i]));
}

/* The index's part of summary.json (empty without -index), starting with its comma. */
static PetscErrorCode IndexSummary(Relax *rx, char *buf, size_t len)
{
  const IndexResult *r = &rx->ix;
  char               lam[640], rq[640], res[640], b[3][32], idx[16] = "null";

  PetscFunctionBeginUser;
  buf[0] = 0;
  if (!rx->index_k) PetscFunctionReturn(PETSC_SUCCESS);
  if (r->all) PetscCall(PetscSNPrintf(idx, sizeof idx, "%d", (int)r->index)); /* null: no pair converged */
  JsonList(lam, sizeof lam, r->nconv, r->lambda);
  JsonList(rq, sizeof rq, r->nconv, r->rayleigh);
  JsonList(res, sizeof res, r->nconv, r->residual);
  PetscCall(PetscSNPrintf(buf, len,
                          ",\n \"index\": %s, \"index_lower_bound\": %s, \"index_complete\": %s, \"eigenvalues\": [%s], \"rayleigh_quotients\": [%s], \"eigen_residuals\": [%s],\n"
                          " \"eigen_imag_max\": %.3g, \"index_threshold\": %s, \"index_gamma\": %s, \"index_dp\": %s, \"index_method\": \"%s\", \"index_its\": %d, \"index_products\": %d, \"index_s\": %.3f",
                          idx, r->lower_bound ? "true" : "false", r->complete ? "true" : "false", lam, rq, res, (double)r->imag, JsonNumber(b[0], 32, -INDEX_TOL * INDEX_SCALE), JsonNumber(b[1], 32, r->gamma), JsonNumber(b[2], 32, r->dp), r->method, (int)r->its, (int)r->applies, r->wall));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* DIR/modes.h5 (mode_000, ... with its eigenvalue as an attribute) and modes.xmf, which ParaView
 * steps through as a series (the time is the mode's number). */
static PetscErrorCode WriteModes(Relax *rx)
{
  const IndexResult *r = &rx->ix;
  PetscInt           n = r->nconv;
  FieldData         *f;
  StateAttrs        *t;
  char             (*names)[16], xmf[PETSC_MAX_PATH_LEN];
  const char       **np;
  PetscReal         *time, *lam;

  PetscFunctionBeginUser;
  if (!n) PetscFunctionReturn(PETSC_SUCCESS); /* no pair converged: no file (an empty series is no XDMF) */
  PetscCall(PetscMalloc6(n, &f, n, &t, n, &names, n, &np, n, &time, n, &lam));
  for (PetscInt i = 0; i < n; i++) {
    PetscCall(PetscSNPrintf(names[i], sizeof names[i], "mode_%03d", (int)i));
    lam[i] = r->lambda[i], t[i].n = 0, np[i] = names[i], time[i] = (PetscReal)i;
    StateAttrsReal(&t[i], "eigenvalue", &lam[i]);
    f[i] = (FieldData){r->modes[i], names[i], &t[i]};
  }
  PetscErrorCode ierr = OutputWriteFields(&rx->run.out, &rx->s, &rx->m.g, "modes", n, f, PETSC_FALSE, 0);
  if (!ierr) ierr = OutputPath(&rx->run.out, "modes.xmf", xmf);
  if (!ierr) ierr = XdmfWriteSeries(&rx->m.g, xmf, "modes.h5", n, np, "mode", time);
  PetscCall(PetscFree6(f, t, names, np, time, lam));
  PetscCall(ierr);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* -index: the lowest eigenpairs of the constrained Hessian at the final state, their modes and
 * one line on stderr. */
static PetscErrorCode FinalIndex(Relax *rx)
{
  const IndexResult *r = &rx->ix;
  char               lam[640] = "";
  double             relax_s  = RunWall(&rx->run);

  PetscFunctionBeginUser;
  if (!rx->index_k) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(HessianIndex(&rx->ctx, &rx->im, rx->index_k, &rx->ix));
  PetscCall(WriteModes(rx));
  for (PetscInt i = 0; i < r->nconv; i++) {
    char num[32];
    PetscCall(PetscSNPrintf(num, sizeof num, "%s%.6g", i ? ", " : "", (double)r->lambda[i]));
    PetscCall(PetscStrlcat(lam, num, sizeof lam));
  }
  if (!r->complete)
    PetscCall(PetscFPrintf(rx->m.g.comm, stderr, "relax: warning: -index: the eigensolver stopped at its iteration cap with %d of the %d pairs it computes (K and a margin) converged: the index counts those, and a slower, lower one may be missing (a zero mode, such as a free translation: README, The index)\n", (int)r->all, (int)(r->k + INDEX_MARGIN)));
  if (!r->all) {
    PetscCall(PetscFPrintf(rx->m.g.comm, stderr, "relax: index unknown at the final state: the eigensolver (%s) converged no pair in %d products, %.2f s; no modes.h5\n", r->method, (int)r->applies, r->wall));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  PetscCall(PetscFPrintf(rx->m.g.comm, stderr, "relax: index %d%s at the final state (eigenvalues %s; negative below %.2g): %s, %d iterations, %d products, %.2f s (the relax %.2f s); modes in %s/modes.h5\n", (int)r->index, r->lower_bound ? " or more" : "", lam, (double)(-INDEX_TOL * INDEX_SCALE), r->method, (int)r->its, (int)r->applies, r->wall, relax_s,
                         rx->run.o.dir));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode WriteSummary(Relax *rx, const char *status)
{
  const Energies    *e = &rx->im.e;
  const Constraints *c = &rx->im.con;
  const RunState    *rs = &rx->run.rs;
  PetscInt           ncomp;
  char               text[8192], cells[64], b[18][32], index[2048], walls[256] = "", hold[256];
  PetscReal          togo, tau;

  PetscFunctionBeginUser;
  PetscCall(TopologyComponents(&rx->s, &rx->m.g, rx->im.phi, &ncomp));
  PetscCall(IndexSummary(rx, index, sizeof index));
  if (!RunEnergyToGo(&rx->run, &togo, &tau)) togo = tau = (PetscReal)NAN;
  if (rx->s.walls.on) snprintf(walls, sizeof walls, " \"E_W\": %s, \"A_contact\": %s, \"adhesion\": %.17g,\n", JsonNumber(b[15], 32, e->EW), JsonNumber(b[16], 32, e->Acontact), (double)rx->s.walls.W);
  PetscCall(PetscSNPrintf(cells, sizeof cells, rx->s.dim == 3 ? "%d, %d, %d" : "%d, %d", (int)rx->s.cells[0], (int)rx->s.cells[1], (int)rx->s.cells[2]));
  snprintf(text, sizeof text,
           "{\"status\": \"%s\", \"E\": %s, \"E_aug\": %s, \"E_B\": %s, \"E_G\": %s, \"A\": %s, \"V\": %s, \"v\": %s,\n"
           "%s%s \"A0\": %.17g, \"V0\": %.17g, \"dA_rel\": %s, \"dV_rel\": %s, \"gamma\": %s, \"dp\": %s,\n"
           " \"euler\": %s, \"components\": %d, \"residual\": %s, \"steps\": %d, \"t\": %.17g, \"wall_s\": %.3f,\n"
           " \"solver_its_per_step\": %.3f, \"energy_increases\": %d, \"projection_misses\": %d, \"step\": \"%s\", \"constraint_method\": \"%s\", \"dt\": %.17g, \"mobility\": %.17g, \"beta\": %.17g, \"M1\": %.17g, \"M2\": %.17g,\n"
           " \"geometry\": \"%s\", \"cells\": [%s], \"fd\": \"%s\", \"kG\": %s, \"kG_field\": \"%s\", \"m\": %.17g, \"solver\": \"%s\",\n"
           " \"anderson\": %d, \"anderson_restarts\": %d, \"model_s\": %.3f, \"solve_s\": %.3f, \"E_to_go\": %s, \"tau_to_go\": %s%s}\n",
           status, JsonNumber(b[0], 32, e->E), JsonNumber(b[1], 32, rx->im.Eaug), JsonNumber(b[2], 32, e->EB), JsonNumber(b[3], 32, e->EG), JsonNumber(b[4], 32, e->A), JsonNumber(b[5], 32, e->V), JsonNumber(b[6], 32, e->v), walls, JsonCentroid(hold, sizeof hold, c, rx->s.dim, c->f), (double)c->A0, (double)c->V0, JsonNumber(b[7], 32, c->area ? e->A / c->A0 - 1 : 0),
           JsonNumber(b[8], 32, c->volume ? e->V / c->V0 - 1 : 0), JsonNumber(b[9], 32, c->gamma), JsonNumber(b[10], 32, c->dp), JsonNumber(b[11], 32, TopologyEuler(e->EGunit)), (int)ncomp, JsonNumber(b[12], 32, rx->im.resnorm), (int)rs->step, (double)rs->t, RunWall(&rx->run),
           rs->step ? (double)rs->its_total / rs->step : 0.0, (int)rs->increases, (int)rs->misses, rx->so.method->name, ConstraintMethodNames[c->method], (double)rx->so.dt, (double)rx->so.M, (double)rx->so.beta, (double)c->M1, (double)c->M2, GeometryNames[rx->s.geometry], cells,
           FDSchemeNames[rx->s.fd], JsonNumber(b[17], 32, GaussModulusConstant(&rx->s.kG_field, rx->s.kG)), GaussModulusKind(&rx->s.kG_field), (double)rx->s.m, HelmholtzSolverNames[rx->ctx.opt.solver], (int)rx->so.anderson, (int)rx->im.acc.restarts, rx->ctx.t_model, rx->ctx.t_solve, JsonNumber(b[13], 32, togo), JsonNumber(b[14], 32, tau), index);
  PetscCall(OutputWriteText(&rx->run.out, "summary.json", text));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Targets and penalties of a new run: the initial field's A and V unless given, and penalties
 * that remove a constraint error in about one step unless given. */
static PetscErrorCode SetUpConstraints(MPI_Comm comm, Relax *rx)
{
  const ConstraintOptions *o = &rx->co;
  Constraints             *c = &rx->im.con;
  PetscReal                sA, sV;

  PetscFunctionBeginUser;
  c->area = o->area, c->volume = o->volume, c->method = o->method;
  if (rx->run.o.restart) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(StepConstraintScale(&rx->ctx, &rx->im, &sA, &sV));
  const Energies *e    = &rx->im.e;
  PetscReal       tiny = 1e-8 * PetscPowReal(rx->m.g.h[0], rx->m.g.dim - 1);
  USER_CHECK(!(o->area || o->volume || o->centroid) || (e->A > tiny && e->V > 0), "-constrain: the initial field has no membrane (A = %g, V = %g): nothing to constrain", (double)e->A, (double)e->V);
  c->A0 = o->setA0 ? o->A0 : e->A;
  c->V0 = o->setV0 ? o->V0 : e->V;
  c->M1 = o->setM1 ? o->M1 : (sA > 0 ? 0.5 / sA : 0);
  c->M2 = o->setM2 ? o->M2 : 1.0 / sV;
  if (o->method == CONSTRAINT_PROJECTION) c->M1 = c->M2 = 0; /* exact multipliers: no penalty */
  PetscCall(ConstraintsSetCentroid(comm, c, o, &rx->s, e));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Finish(Relax *rx, const char *status)
{
  const Energies    *e = &rx->im.e;
  const Constraints *c = &rx->im.con;

  PetscFunctionBeginUser;
  /* the final state's row: its energies, no step taken from it (and no multiplier update: a
   * restart from this checkpoint does that first) */
  PetscCall(StepMeasure(&rx->ctx, &rx->im));
  PetscCall(LogRow(rx, 0));
  rx->run.rs.wall = RunWall(&rx->run);
  PetscCall(WriteCheckpoint(rx));
  PetscCall(WriteSnapshot(rx, "final"));
  PetscCall(FinalIndex(rx));
  PetscCall(WriteSummary(rx, status));
  PetscCall(RunReportEnergyToGo(&rx->run, "relax", status));
  char walls[96] = "";
  if (rx->s.walls.on) PetscCall(PetscSNPrintf(walls, sizeof walls, ", E_W %.10f; A_contact %.6g", (double)e->EW, (double)e->Acontact));
  PetscCall(PetscFPrintf(rx->m.g.comm, stderr, "relax: %s after %d steps, t = %.6g: E = %.10f (E_B %.10f, E_G %.10f%s), dA/A0 = %.2e, dV/V0 = %.2e, %.1f s; see %s\n", status, (int)rx->run.rs.step, (double)rx->run.rs.t, (double)e->E, (double)e->EB, (double)e->EG, walls,
                         c->area ? (double)(e->A / c->A0 - 1) : 0.0, c->volume ? (double)(e->V / c->V0 - 1) : 0.0, RunWall(&rx->run), rx->run.o.dir));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Every key, and the folder, is checked before anything is built or written. */
static PetscErrorCode ReadInput(MPI_Comm comm, Relax *rx, RunOptions *ro)
{
  PetscFunctionBeginUser;
  PetscCall(OptionsRecord(comm, rx->given, sizeof rx->given));
  PetscCall(OptionsValidate(comm));
  PetscCall(SceneFromOptions(comm, &rx->s));
  PetscCall(StepOptionsFromOptions(comm, &rx->so));
  PetscCall(ConstraintOptionsFromOptions(comm, &rx->co));
  PetscCall(StepCheckConstraints(comm, &rx->so, (PetscBool)(rx->co.method == CONSTRAINT_PROJECTION)));
  PetscCall(IndexOptionsFromOptions(comm, (PetscInt64)rx->s.cells[0] * rx->s.cells[1] * rx->s.cells[2], (PetscInt)rx->co.area + (PetscInt)rx->co.volume + 3 * (PetscInt)rx->co.centroid, &rx->index_k));
  PetscCall(RunOptionsFromOptions(comm, ro));
  PetscCall(GridCheckLayout(comm, rx->s.dim, rx->s.cells, rx->s.layout));
  if (rx->s.init[0]) PetscCall(FieldCheck(comm, &rx->s, "-init", rx->s.init, "phi"));
  else PetscCall(ShapesCheckInside(comm, &rx->s));
  PetscCall(OutputCheckFolder(comm, ro->dir, ro->restart, "checkpoint.h5", "relax"));
  if (ro->restart) {
    char ck[PETSC_MAX_PATH_LEN];
    PetscCall(PetscSNPrintf(ck, sizeof ck, "%s/checkpoint.h5", ro->dir));
    PetscCall(FieldCheck(comm, &rx->s, "-restart", ck, "phi"));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Everything before the first step; user-input errors all come before the folder is made. */
static PetscErrorCode SetUp(MPI_Comm comm, Relax *rx)
{
  RunOptions ro;

  PetscFunctionBeginUser;
  PetscCall(ReadInput(comm, rx, &ro));
  PetscCall(ModelCreate(comm, &rx->s, &rx->m));
  PetscCall(StepContextCreate(&rx->m.em, &rx->so, "relax", &rx->ctx));
  /* a Newton iteration is one unit of run time: no time history, -t_end counts iterations */
  RunInit(&rx->run, comm, &ro, StepTime(&rx->ctx), StepTimeHistory(&rx->ctx));
  PetscCall(ImageCreate(rx->ctx.R, rx->so.anderson, &rx->im));
  PetscCall(ConstraintsSetCentroid(comm, &rx->im.con, &rx->co, &rx->s, &rx->im.e)); /* the flags, for the checkpoint's names */
  if (ro.restart) PetscCall(ReadCheckpoint(rx));
  else if (rx->s.init[0]) PetscCall(FieldRead(&rx->m.g, rx->s.init, "phi", rx->im.phi));
  else PetscCall(ShapesFillField(&rx->s, &rx->m.g, rx->im.phi));
  /* before any output is opened (a restarted log is cut back to the checkpoint's step) */
  if ((rx->done = RunAlreadyConverged(&rx->run))) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(SetUpConstraints(comm, rx));
  PetscCall(OutputOpen(comm, ro.dir, ro.restart, &rx->run.out));
  if (!ro.restart) {
    char opts[sizeof rx->given + 128];
    PetscCall(PetscSNPrintf(opts, sizeof opts, "# the options of this run; vesicle relax -restart reads them first\n%s", rx->given));
    PetscCall(OutputWriteText(&rx->run.out, "run.opts", opts));
  }
  PetscCall(OutputLogOpen(&rx->run.out, "log.csv", rx->s.walls.on ? LogHeaderWalls : LogHeader, ro.restart, rx->run.rs.step));
  rx->run.rs.t0 = MPI_Wtime();
  if (!ro.restart) PetscCall(WriteCheckpoint(rx));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Frees what SetUp made, also after an error part-way (every destroy accepts what is not there). */
static PetscErrorCode CleanUp(Relax *rx)
{
  PetscFunctionBeginUser;
  PetscCall(OutputClose(&rx->run.out));
  PetscCall(RunDestroy(&rx->run));
  PetscCall(IndexResultDestroy(&rx->ix));
  PetscCall(ImageDestroy(&rx->im));
  PetscCall(StepContextDestroy(&rx->ctx));
  PetscCall(ModelDestroy(&rx->m));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CommandRelax(MPI_Comm comm)
{
  Relax      *rx;
  const char *status = "steps";
  RunProblem  p;

  PetscFunctionBeginUser;
  PetscCall(PetscCalloc1(1, &rx));
  p                   = (RunProblem){"relax", rx, Advance, Log, Snapshot, Checkpoint, ProgressText, PETSC_FALSE};
  PetscErrorCode ierr = SetUp(comm, rx);
  if (!ierr && rx->done) PetscCall(RunReportConverged(&rx->run, p.name));
  else if (!ierr) ierr = RunLoop(&rx->run, &p, &status);
  if (!ierr && !rx->done) ierr = Finish(rx, status);
  else if (ierr == PETSC_ERR_NOT_CONVERGED && rx->run.rs.t0 > 0) {
    /* a failed Newton iteration leaves the state as it was: worth a checkpoint, unlike a NaN */
    if (rx->so.method->failure_keeps_state) PetscCall(WriteCheckpoint(rx));
    PetscCall(WriteSummary(rx, "diverged")); /* the NaN stop; the checkpoint stays */
  }
  PetscCall(CleanUp(rx));
  PetscCall(PetscFree(rx));
  PetscFunctionReturn(ierr);
}
