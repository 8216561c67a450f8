/* `vesicle relax`: the constrained Allen-Cahn gradient flow of a scene's field, with a log, a
 * summary, HDF5 snapshots with XDMF side files, atomic checkpoints and restarts. */
#include "drivers.h"
#include "options.h"
#include "scene.h"
#include "grid.h"
#include "shapes.h"
#include "field_io.h"
#include "stepper.h"
#include "linearized_step.h"
#include "anderson.h"
#include "energy_to_go.h"
#include "topology.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

typedef struct {
  PetscReal       dt, M, beta, t_end, tol, ctol, rtol, solver_tol, progress;
  PetscInt        steps, every, ckpt_every, anderson;
  PetscBool       has_t_end, area, volume, setA0, setV0, setM1, setM2;
  PetscReal       A0, V0, M1, M2;
  HelmholtzSolver solver;
  PetscBool       linearized, projection;
  PetscReal       ksp_rtol;
  char            dir[PETSC_MAX_PATH_LEN];
  PetscBool       restart;
} RelaxOptions;

/* Everything a run carries from step to step, and what a checkpoint must restore. */
typedef struct {
  PetscInt  step, increases, its_total;
  PetscReal t, Eprev, wall_before, res0;
  double    t0;
} RunState;

typedef struct {
  Scene         s;
  RelaxOptions  o;
  Grid          g;
  Diff          D;
  EnergyModel   em;
  Constraints   con;
  Stepper       st;
  Linearized    lin;
  Anderson      acc;
  EnergyHistory hist; /* since this process began: not checkpointed */
  Vec           phi;
  RunState      rs;
  FILE         *log;
  PetscMPIInt   rank;
  char          given[16384]; /* the options as given, for run.opts */
} Relax;

#define USER_CHECK(cond, ...) PetscCheck(cond, comm, PETSC_ERR_USER_INPUT, __VA_ARGS__)

static PetscErrorCode ReadOptions(MPI_Comm comm, RelaxOptions *o)
{
  char      buf[256];
  PetscInt  idx;
  PetscBool out;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(o, sizeof *o));
  PetscCall(OptGetReal("-dt", 1.0, &o->dt, NULL));
  USER_CHECK(o->dt > 0, "-dt: expected a positive time step, got %g", (double)o->dt);
  PetscCall(OptGetReal("-mobility", 1.0, &o->M, NULL));
  USER_CHECK(o->M > 0, "-mobility: expected a positive mobility, got %g", (double)o->M);
  PetscCall(OptGetReal("-beta", 1.5, &o->beta, NULL));
  USER_CHECK(o->beta > 0, "-beta: expected a positive stabilization (9/8 or more is stable), got %g", (double)o->beta);
  PetscCall(OptGetInt("-steps", 1000, &o->steps, NULL));
  USER_CHECK(o->steps >= 0, "-steps: expected a number of steps >= 0, got %d", (int)o->steps);
  PetscCall(OptGetReal("-t_end", 0, &o->t_end, &o->has_t_end));
  USER_CHECK(!o->has_t_end || o->t_end > 0, "-t_end: expected a positive time, got %g", (double)o->t_end);
  PetscCall(OptGetReal("-tol", 1e-9, &o->tol, NULL));
  USER_CHECK(o->tol >= 0, "-tol: expected a tolerance >= 0, got %g", (double)o->tol);
  PetscCall(OptGetReal("-ctol", 1e-8, &o->ctol, NULL));
  PetscCall(OptGetReal("-rtol", 1e-3, &o->rtol, NULL));
  USER_CHECK(o->rtol > 0, "-rtol: expected a positive tolerance, got %g", (double)o->rtol);
  USER_CHECK(o->ctol > 0, "-ctol: expected a positive tolerance, got %g", (double)o->ctol);
  PetscCall(OptGetInt("-every", 100, &o->every, NULL));
  USER_CHECK(o->every >= 0, "-every: expected a snapshot interval >= 0, got %d", (int)o->every);
  PetscCall(OptGetInt("-checkpoint_every", 100, &o->ckpt_every, NULL));
  USER_CHECK(o->ckpt_every >= 1, "-checkpoint_every: expected an interval >= 1, got %d", (int)o->ckpt_every);
  PetscCall(OptGetReal("-progress", 5, &o->progress, NULL));
  /* auto: one rank needs no multigrid, the cosine-transform solve is exact and 16-24x faster */
  const char *const solvers[] = {"auto", "pfmg", "smg", "jacobi", "fft", NULL};
  PetscMPIInt       size;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(OptGetChoice("-solver", solvers, 0, &idx, NULL));
  o->solver = idx ? (HelmholtzSolver)(idx - 1) : size == 1 ? SOLVER_FFT : SOLVER_PFMG;
  PetscCall(OptGetReal("-solver_tol", 1e-4, &o->solver_tol, NULL));
  const char *const steps[] = {"stabilized", "linearized", NULL};
  PetscCall(OptGetChoice("-step", steps, 0, &idx, NULL));
  o->linearized = (PetscBool)(idx == 1);
  PetscCall(OptGetReal("-ksp_step_rtol", 1e-3, &o->ksp_rtol, NULL));
  PetscCall(OptGetInt("-anderson", 0, &o->anderson, NULL));
  USER_CHECK(o->anderson >= 0 && o->anderson <= 20, "-anderson: expected a mixing depth from 0 (off) to 20, got %d", (int)o->anderson);
  const char *const methods[] = {"augmented", "projection", NULL};
  PetscCall(OptGetChoice("-constraint_method", methods, 0, &idx, NULL));
  o->projection = (PetscBool)(idx == 1);
  USER_CHECK(o->ksp_rtol > 0 && o->ksp_rtol < 1, "-ksp_step_rtol: expected a relative tolerance in (0, 1), got %g", (double)o->ksp_rtol);
  USER_CHECK(o->solver_tol > 0 && o->solver_tol < 1, "-solver_tol: expected a relative tolerance in (0, 1), got %g", (double)o->solver_tol);
  PetscCall(OptGetString("-constrain", "area,volume", buf, sizeof buf, NULL));
  if (strcmp(buf, "none")) {
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
      if (!strcmp(tok, "area")) o->area = PETSC_TRUE;
      else if (!strcmp(tok, "volume")) o->volume = PETSC_TRUE;
      else SETERRQ(comm, PETSC_ERR_USER_INPUT, "-constrain: expected area, volume, area,volume or none, got '%s'", tok);
    }
  }
  PetscCall(OptGetReal("-A0", 0, &o->A0, &o->setA0));
  PetscCall(OptGetReal("-V0", 0, &o->V0, &o->setV0));
  USER_CHECK(!o->setA0 || o->A0 > 0, "-A0: expected a positive area, got %g", (double)o->A0);
  USER_CHECK(!o->setV0 || o->V0 > 0, "-V0: expected a positive volume, got %g", (double)o->V0);
  USER_CHECK(!o->setA0 || o->area, "-A0: the area is not constrained (see -constrain)");
  USER_CHECK(!o->setV0 || o->volume, "-V0: the volume is not constrained (see -constrain)");
  PetscCall(OptGetReal("-M1", 0, &o->M1, &o->setM1));
  PetscCall(OptGetReal("-M2", 0, &o->M2, &o->setM2));
  USER_CHECK(!o->setM1 || o->M1 > 0, "-M1: expected a positive penalty, got %g", (double)o->M1);
  USER_CHECK(!o->setM2 || o->M2 > 0, "-M2: expected a positive penalty, got %g", (double)o->M2);
  char outdir[PETSC_MAX_PATH_LEN];
  PetscCall(OptGetString("-restart", "", o->dir, sizeof o->dir, &o->restart));
  PetscCall(OptGetString("-out", "", outdir, sizeof outdir, &out));
  if (out) PetscCall(PetscStrncpy(o->dir, outdir, sizeof o->dir));
  USER_CHECK(!(out && o->restart), "-out: give either -out DIR (a new run) or -restart DIR (continue one), not both");
  USER_CHECK(o->dir[0], "-out: expected the output folder of the run (-out DIR)");
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode PathIn(const char *dir, const char *name, char *path)
{
  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(path, PETSC_MAX_PATH_LEN, "%s/%s", dir, name));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* A new run's folder must not exist; a restarted one must hold a checkpoint. */
static PetscErrorCode CheckFolder(MPI_Comm comm, Relax *R)
{
  struct stat sb;
  char        ck[PETSC_MAX_PATH_LEN];
  int         state = 0;

  PetscFunctionBeginUser;
  PetscCall(PathIn(R->o.dir, "checkpoint.h5", ck));
  if (!R->rank) state = R->o.restart ? (stat(ck, &sb) ? 2 : 0) : (stat(R->o.dir, &sb) ? 0 : 1);
  PetscCallMPI(MPI_Bcast(&state, 1, MPI_INT, 0, comm));
  USER_CHECK(state != 1, "-out: '%s' exists; use -restart %s to continue that run, or another folder", R->o.dir, R->o.dir);
  USER_CHECK(state != 2, "-restart: '%s' has no checkpoint.h5 (not a vesicle relax folder, or no checkpoint yet)", R->o.dir);
  if (R->o.restart) PetscCall(FieldCheck(comm, &R->s, "-restart", ck));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The options as given (before any is read, since reading marks them used), minus the run's
 * folder, as the lines of an options file. */
static PetscErrorCode TakeOptions(MPI_Comm comm, Relax *R)
{
  PetscInt n;
  char   **names, **values;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsLeftGet(NULL, &n, &names, &values));
  R->given[0] = 0;
  for (PetscInt i = 0; i < n; i++) {
    char line[1024];
    if (!strcmp(names[i], "out") || !strcmp(names[i], "restart") || !strncmp(names[i], "options_file", 12)) continue;
    PetscCall(PetscSNPrintf(line, sizeof line, "-%s %s\n", names[i], values[i] ? values[i] : ""));
    PetscCall(PetscStrlcat(R->given, line, sizeof R->given));
  }
  PetscCall(PetscOptionsLeftRestore(NULL, &n, &names, &values));
  PetscCheck(strlen(R->given) < sizeof R->given - 1, comm, PETSC_ERR_USER_INPUT, "too many options to record in run.opts (%d bytes)", (int)sizeof R->given);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The options of a new run, so -restart reproduces it (main reads DIR/run.opts first). */
static PetscErrorCode SaveOptions(Relax *R)
{
  char  path[PETSC_MAX_PATH_LEN];
  FILE *fp;

  PetscFunctionBeginUser;
  if (R->rank) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(PathIn(R->o.dir, "run.opts", path));
  fp = fopen(path, "w");
  PetscCheck(fp, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot write %s", path);
  fprintf(fp, "# the options of this run; vesicle relax -restart reads them first\n%s", R->given);
  fclose(fp);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static const char *LogHeader = "step,t,E,E_aug,E_B,E_G,A,V,gamma,dp,residual,mg_its,wall_s,euler\n";

/* Open log.csv: new, or for a restart cut back to the rows up to the checkpoint's step. */
static PetscErrorCode OpenLog(Relax *R)
{
  char path[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  if (R->rank) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(PathIn(R->o.dir, "log.csv", path));
  if (R->o.restart) {
    FILE  *in = fopen(path, "r");
    char   tmp[PETSC_MAX_PATH_LEN + 8], line[4096];
    FILE  *out;
    PetscCall(PetscSNPrintf(tmp, sizeof tmp, "%s.tmp", path));
    out = fopen(tmp, "w");
    PetscCheck(in && out, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot rewrite %s", path);
    while (fgets(line, sizeof line, in)) {
      long step = -1;
      if (line[0] != 's' && (sscanf(line, "%ld,", &step) != 1 || step >= R->rs.step)) continue;
      fputs(line, out);
    }
    fclose(in), fclose(out);
    PetscCheck(!rename(tmp, path), PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot rename %s", tmp);
    R->log = fopen(path, "a");
  } else {
    R->log = fopen(path, "w");
    if (R->log) fputs(LogHeader, R->log);
  }
  PetscCheck(R->log, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot write %s", path);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static double Wall(const Relax *R)
{
  return R->rs.wall_before + (MPI_Wtime() - R->rs.t0);
}

static void LogRow(Relax *R, PetscInt its)
{
  const Energies *e = &R->st.e;
  if (R->rank) return;
  fprintf(R->log, "%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.6e,%d,%.3f,%.6f\n", (int)R->rs.step, (double)R->rs.t, (double)e->E, (double)R->st.Eaug, (double)e->EB, (double)e->EG, (double)e->A, (double)e->V, (double)R->con.gamma,
          (double)R->con.dp, (double)R->st.resnorm, (int)its, Wall(R), (double)TopologyEuler(e->EGunit));
  fflush(R->log);
}

/* The run state as checkpoint attributes; the order is the same for writing and reading. */
#define NSTATE 14
static void StateAttrs(Relax *R, FieldAttr a[NSTATE])
{
  const char *names[NSTATE] = {"step", "t", "gamma", "dp", "A0", "V0", "M1", "M2", "started", "Eprev", "wall_s", "increases", "its_total", "res0"};
  PetscReal   vals[NSTATE]  = {(PetscReal)R->rs.step, R->rs.t, R->con.gamma, R->con.dp, R->con.A0, R->con.V0, R->con.M1, R->con.M2, (PetscReal)R->con.started, R->rs.Eprev, Wall(R), (PetscReal)R->rs.increases, (PetscReal)R->rs.its_total, R->rs.res0};
  for (int i = 0; i < NSTATE; i++) a[i].name = names[i], a[i].value = vals[i];
}

static PetscErrorCode WriteCheckpoint(Relax *R)
{
  FieldAttr a[NSTATE];
  char      path[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  StateAttrs(R, a);
  PetscCall(PathIn(R->o.dir, "checkpoint.h5", path));
  PetscCall(FieldWriteWithState(&R->s, &R->g, R->phi, path, NSTATE, a));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode ReadCheckpoint(Relax *R)
{
  FieldAttr a[NSTATE];
  char      path[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  StateAttrs(R, a);
  PetscCall(PathIn(R->o.dir, "checkpoint.h5", path));
  PetscCall(FieldRead(&R->g, path, R->phi));
  PetscCall(FieldReadState(&R->g, path, NSTATE, a));
  R->rs.step = (PetscInt)a[0].value, R->rs.t = a[1].value;
  R->con.gamma = a[2].value, R->con.dp = a[3].value, R->con.A0 = a[4].value, R->con.V0 = a[5].value;
  R->con.M1 = a[6].value, R->con.M2 = a[7].value, R->con.started = (PetscBool)(a[8].value != 0);
  R->rs.Eprev = a[9].value, R->rs.wall_before = a[10].value, R->rs.increases = (PetscInt)a[11].value, R->rs.its_total = (PetscInt)a[12].value;
  R->rs.res0 = a[13].value;
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode WriteSnapshot(Relax *R, const char *stem)
{
  char h5[64], xmf[64], p5[PETSC_MAX_PATH_LEN], px[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(h5, sizeof h5, "%s.h5", stem));
  PetscCall(PetscSNPrintf(xmf, sizeof xmf, "%s.xmf", stem));
  PetscCall(PathIn(R->o.dir, h5, p5));
  PetscCall(PathIn(R->o.dir, xmf, px));
  PetscCall(FieldWrite(&R->s, &R->g, R->phi, p5));
  PetscCall(XdmfWrite(&R->g, px, h5, R->rs.t));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Targets and penalties of a new run: the initial field's A and V unless given, and penalties
 * that remove a constraint error in about one step unless given. */
static PetscErrorCode SetUpConstraints(MPI_Comm comm, Relax *R)
{
  PetscReal sA, sV;

  PetscFunctionBeginUser;
  R->con.area = R->o.area, R->con.volume = R->o.volume;
  R->con.method = R->o.projection ? CONSTRAINT_PROJECTION : CONSTRAINT_AUGMENTED;
  if (R->o.restart) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(StepperConstraintScale(&R->st, R->phi, &sA, &sV));
  const Energies *e = &R->st.e;
  PetscReal       tiny = 1e-8 * PetscPowReal(R->g.h[0], R->g.dim - 1);
  USER_CHECK(!(R->o.area || R->o.volume) || (e->A > tiny && e->V > 0), "-constrain: the initial field has no membrane (A = %g, V = %g): nothing to constrain", (double)e->A, (double)e->V);
  R->con.A0 = R->o.setA0 ? R->o.A0 : e->A;
  R->con.V0 = R->o.setV0 ? R->o.V0 : e->V;
  R->con.M1 = R->o.setM1 ? R->o.M1 : (sA > 0 ? 0.5 / sA : 0);
  R->con.M2 = R->o.setM2 ? R->o.M2 : 1.0 / sV;
  if (R->o.projection) R->con.M1 = R->con.M2 = 0; /* exact multipliers: no penalty */
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Progress(Relax *R, double *last, PetscInt first_step, PetscInt target)
{
  double now = MPI_Wtime();

  PetscFunctionBeginUser;
  if (R->o.progress <= 0 || now - *last < R->o.progress) PetscFunctionReturn(PETSC_SUCCESS);
  *last       = now;
  double rate = (R->rs.step - first_step) / (now - R->rs.t0);
  PetscCall(PetscFPrintf(R->g.comm, stderr, "relax: step %d/%d  t %.4g  E %.10f  residual %.3e  %.3g steps/s  about %.0f s left\n", (int)R->rs.step, (int)target, (double)R->rs.t, (double)R->st.e.E, (double)R->st.resnorm, rate,
                         rate > 0 ? (target - R->rs.step) / rate : 0.0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* A JSON number, or null for inf and nan (JSON has neither). */
static const char *Num(char *buf, size_t len, PetscReal x)
{
  if (isfinite((double)x)) snprintf(buf, len, "%.17g", (double)x);
  else snprintf(buf, len, "null");
  return buf;
}

/* Anderson's iterates are not a time history: no extrapolation of them. */
static PetscBool EnergyToGoOf(const Relax *R, PetscReal *togo, PetscReal *tau)
{
  if (R->o.anderson > 0) return PETSC_FALSE;
  return EnergyToGo(&R->hist, R->o.dt, togo, tau);
}

static PetscErrorCode WriteSummary(Relax *R, const char *status)
{
  const Energies *e = &R->st.e;
  PetscInt        ncomp;
  char            path[PETSC_MAX_PATH_LEN], tmp[PETSC_MAX_PATH_LEN + 8];

  PetscFunctionBeginUser;
  PetscCall(TopologyComponents(&R->s, &R->g, R->phi, &ncomp));
  if (R->rank) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(PathIn(R->o.dir, "summary.json", path));
  PetscCall(PetscSNPrintf(tmp, sizeof tmp, "%s.tmp", path));
  FILE *fp = fopen(tmp, "w");
  PetscCheck(fp, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot write %s", tmp);
  PetscInt nst = R->rs.step;
  char     cells[64], b[15][32];
  PetscReal togo, tau;
  if (!EnergyToGoOf(R, &togo, &tau)) togo = tau = (PetscReal)NAN;
  PetscCall(PetscSNPrintf(cells, sizeof cells, R->s.dim == 3 ? "%d, %d, %d" : "%d, %d", (int)R->s.cells[0], (int)R->s.cells[1], (int)R->s.cells[2]));
  fprintf(fp,
          "{\"status\": \"%s\", \"E\": %s, \"E_aug\": %s, \"E_B\": %s, \"E_G\": %s, \"A\": %s, \"V\": %s, \"v\": %s,\n"
          " \"A0\": %.17g, \"V0\": %.17g, \"dA_rel\": %s, \"dV_rel\": %s, \"gamma\": %s, \"dp\": %s,\n"
          " \"euler\": %s, \"components\": %d, \"residual\": %s, \"steps\": %d, \"t\": %.17g, \"wall_s\": %.3f,\n"
          " \"mg_its_per_step\": %.3f, \"energy_increases\": %d, \"dt\": %.17g, \"mobility\": %.17g, \"beta\": %.17g, \"M1\": %.17g, \"M2\": %.17g,\n"
          " \"geometry\": \"%s\", \"cells\": [%s], \"fd\": \"%s\", \"kG\": %.17g, \"m\": %.17g, \"solver\": \"%s\",\n"
          " \"anderson\": %d, \"anderson_restarts\": %d, \"model_s\": %.3f, \"solve_s\": %.3f, \"E_to_go\": %s, \"tau_to_go\": %s}\n",
          status, Num(b[0], 32, e->E), Num(b[1], 32, R->st.Eaug), Num(b[2], 32, e->EB), Num(b[3], 32, e->EG), Num(b[4], 32, e->A), Num(b[5], 32, e->V), Num(b[6], 32, e->v), (double)R->con.A0, (double)R->con.V0,
          Num(b[7], 32, R->con.area ? e->A / R->con.A0 - 1 : 0), Num(b[8], 32, R->con.volume ? e->V / R->con.V0 - 1 : 0), Num(b[9], 32, R->con.gamma), Num(b[10], 32, R->con.dp), Num(b[11], 32, TopologyEuler(e->EGunit)), (int)ncomp,
          Num(b[12], 32, R->st.resnorm), (int)nst, (double)R->rs.t, Wall(R),
          nst ? (double)R->rs.its_total / nst : 0.0, (int)R->rs.increases, (double)R->o.dt, (double)R->o.M, (double)R->o.beta, (double)R->con.M1, (double)R->con.M2, GeometryNames[R->s.geometry], cells, FDSchemeNames[R->s.fd], (double)R->s.kG, (double)R->s.m, HelmholtzSolverNames[R->o.solver], (int)R->o.anderson, (int)R->acc.restarts, R->st.t_model, R->st.t_solve, Num(b[13], 32, togo), Num(b[14], 32, tau));
  fclose(fp);
  PetscCheck(!rename(tmp, path), PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot rename %s", tmp);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscBool Finite(PetscReal x)
{
  return (PetscBool)(isfinite((double)x) != 0);
}

/* Steps until -steps, -t_end or steady state; returns the status word of the summary. */
static PetscErrorCode Run(Relax *R, const char **status)
{
  PetscInt first = R->rs.step, target = R->o.steps;
  double   last  = MPI_Wtime();

  PetscFunctionBeginUser;
  if (R->o.has_t_end) target = (PetscInt)ceil((double)(R->o.t_end / R->o.dt) - 1e-9);
  *status = "steps";
  while (R->rs.step < target) {
    PetscCall(AndersonBegin(&R->acc, R->phi));
    PetscCall(StepperStep(&R->st, R->phi));
    R->rs.its_total += R->st.its;
    LogRow(R, R->st.its);
    PetscCheck(Finite(R->st.Eaug) && Finite(R->st.resnorm), R->g.comm, PETSC_ERR_NOT_CONVERGED, "step %d: the field became NaN or Inf (dt = %.6g too large for this scene? try a smaller -dt or a larger -beta); the last good state is %s/checkpoint.h5", (int)R->rs.step, (double)R->o.dt, R->o.dir);
    PetscCall(AndersonMix(&R->acc, R->phi));
    EnergyHistoryAdd(&R->hist, R->st.Eaug);
    PetscReal dE = R->st.Eaug - R->rs.Eprev;
    if (R->rs.step > 0 && dE > 1e-13 * PetscAbsReal(R->st.Eaug)) {
      if (!R->rs.increases) PetscCall(PetscFPrintf(R->g.comm, stderr, "relax: warning: E_aug rose by %.3e at step %d (counted in summary.json as energy_increases)\n", (double)dE, (int)R->rs.step));
      R->rs.increases++;
    }
    if (R->rs.step == 0) R->rs.res0 = R->st.resnorm;
    PetscBool converged = (PetscBool)(R->rs.step > 0 && PetscAbsReal(dE) < R->o.tol * R->o.dt * PetscAbsReal(R->st.Eaug) && R->st.resnorm <= R->o.rtol * R->rs.res0);
    if (R->con.area && PetscAbsReal(R->st.e.A / R->con.A0 - 1) > R->o.ctol) converged = PETSC_FALSE;
    if (R->con.volume && PetscAbsReal(R->st.e.V / R->con.V0 - 1) > R->o.ctol) converged = PETSC_FALSE;
    R->rs.Eprev = R->st.Eaug;
    R->rs.step++;
    R->rs.t = R->rs.step * R->o.dt;
    if (R->o.every && R->rs.step % R->o.every == 0) {
      char stem[32];
      PetscCall(PetscSNPrintf(stem, sizeof stem, "snap_%06d", (int)R->rs.step));
      PetscCall(WriteSnapshot(R, stem));
    }
    if (R->rs.step % R->o.ckpt_every == 0) PetscCall(WriteCheckpoint(R));
    PetscCall(Progress(R, &last, first, target));
    if (converged) {
      *status = "converged";
      break;
    }
  }
  if (*status[0] == 's' && R->o.has_t_end) *status = "t_end";
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* A slow mode passes the local steady test long before its end (a torus: E_G 6 % off), and a run
 * stopped by -steps may be far from it: say how far, when it is more than 1e-6 of E. */
static PetscErrorCode ReportEnergyToGo(Relax *R, const char *status)
{
  PetscReal togo, tau;

  PetscFunctionBeginUser;
  if (!EnergyToGoOf(R, &togo, &tau) || togo < 1e-6) PetscFunctionReturn(PETSC_SUCCESS);
  if (!strcmp(status, "converged"))
    PetscCall(PetscFPrintf(R->g.comm, stderr, "relax: warning: steady by -tol and -rtol, but E_aug still falls: about %.1e of it to go over a time scale of %.3g (summary.json E_to_go); a smaller -rtol goes on\n", (double)togo, (double)tau));
  else PetscCall(PetscFPrintf(R->g.comm, stderr, "relax: E_aug still falls: about %.1e of it to go over a time scale of %.3g (summary.json E_to_go)\n", (double)togo, (double)tau));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode Finish(Relax *R, const char *status)
{
  PetscFunctionBeginUser;
  /* the final state's row: its energies, no step taken from it (and no multiplier update: a
   * restart from this checkpoint does that first) */
  PetscCall(StepperEvaluate(&R->st, R->phi));
  PetscCall(ConstraintsResidual(&R->con, &R->st.e, &R->st.dv, R->st.R));
  PetscCall(ModelInner(R->st.em, R->st.R, R->st.R, &R->st.resnorm));
  R->st.resnorm = PetscSqrtReal(R->st.resnorm);
  LogRow(R, 0);
  PetscCall(WriteCheckpoint(R));
  PetscCall(WriteSnapshot(R, "final"));
  PetscCall(WriteSummary(R, status));
  PetscCall(ReportEnergyToGo(R, status));
  PetscCall(PetscFPrintf(R->g.comm, stderr, "relax: %s after %d steps, t = %.6g: E = %.10f (E_B %.10f, E_G %.10f), dA/A0 = %.2e, dV/V0 = %.2e, %.1f s; see %s\n", status, (int)R->rs.step, (double)R->rs.t, (double)R->st.e.E, (double)R->st.e.EB, (double)R->st.e.EG,
                         R->con.area ? (double)(R->st.e.A / R->con.A0 - 1) : 0.0, R->con.volume ? (double)(R->st.e.V / R->con.V0 - 1) : 0.0, Wall(R), R->o.dir));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* mkdir -p: the run's folder and any missing parents; 0 or errno. */
static int MakeDirs(const char *dir)
{
  char path[PETSC_MAX_PATH_LEN];
  snprintf(path, sizeof path, "%s", dir);
  for (char *p = path + 1; *p; p++)
    if (*p == '/') {
      *p = 0;
      if (mkdir(path, 0777) && errno != EEXIST) return errno;
      *p = '/';
    }
  return mkdir(path, 0777) ? errno : 0;
}

/* Everything before the first step; user-input errors all come before the folder is made. */
static PetscErrorCode SetUp(MPI_Comm comm, Relax *R)
{
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &R->rank));
  PetscCall(TakeOptions(comm, R));
  PetscCall(OptionsValidate(comm));
  PetscCall(SceneFromOptions(comm, &R->s));
  PetscCall(ReadOptions(comm, &R->o));
  PetscCall(GridCheckLayout(comm, R->s.dim, R->s.cells));
  if (R->s.init[0]) PetscCall(FieldCheck(comm, &R->s, "-init", R->s.init));
  else PetscCall(ShapesCheckInside(comm, &R->s));
  PetscCall(CheckFolder(comm, R));
  PetscCall(GridCreate(comm, R->s.dim, (PetscBool)(R->s.geometry == GEOM_AXISYMMETRIC), R->s.cells, R->s.domain, &R->g));
  PetscCall(DiffCreate(&R->g, R->s.fd, &R->D));
  PetscCall(DiffSetSkipBulk(&R->D, R->s.skip_bulk));
  PetscCall(EnergyModelCreate(&R->g, &R->D, &R->s, &R->em));
  PetscCall(DMCreateGlobalVector(R->g.da, &R->phi));
  PetscCall(StepperCreate(&R->em, &R->con, R->o.dt, R->o.M, R->o.beta, R->o.solver, R->o.solver_tol, &R->st));
  if (R->o.linearized) PetscCall(LinearizedCreate(&R->st, R->o.ksp_rtol, &R->lin));
  PetscCall(AndersonCreate(R->phi, R->o.anderson, &R->acc));
  EnergyHistoryInit(&R->hist);
  if (R->o.restart) PetscCall(ReadCheckpoint(R));
  else if (R->s.init[0]) PetscCall(FieldRead(&R->g, R->s.init, R->phi));
  else PetscCall(ShapesFillField(&R->s, &R->g, R->phi));
  PetscCall(SetUpConstraints(comm, R));
  if (!R->o.restart) {
    int err = 0;
    if (!R->rank) err = MakeDirs(R->o.dir);
    PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, comm));
    PetscCheck(!err, comm, PETSC_ERR_USER_INPUT, "-out: cannot create '%s': %s", R->o.dir, strerror(err));
    PetscCall(SaveOptions(R));
  }
  PetscCall(OpenLog(R));
  R->rs.t0 = MPI_Wtime();
  if (!R->o.restart) PetscCall(WriteCheckpoint(R));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Frees what SetUp made, also after an error part-way (every destroy accepts what is not there). */
static PetscErrorCode CleanUp(Relax *R)
{
  PetscFunctionBeginUser;
  if (R->log) fclose(R->log);
  R->log = NULL;
  PetscCall(LinearizedDestroy(&R->lin));
  PetscCall(AndersonDestroy(&R->acc));
  PetscCall(StepperDestroy(&R->st));
  PetscCall(VecDestroy(&R->phi));
  PetscCall(EnergyModelDestroy(&R->em));
  PetscCall(DiffDestroy(&R->D));
  PetscCall(GridDestroy(&R->g));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode DriverRelax(MPI_Comm comm)
{
  Relax       run;
  Relax      *R = &run;
  const char *status = "steps";

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(R, sizeof *R));
  PetscErrorCode ierr = SetUp(comm, R);
  if (!ierr) ierr = Run(R, &status);
  if (!ierr) ierr = Finish(R, status);
  else if (ierr == PETSC_ERR_NOT_CONVERGED && R->rs.t0 > 0) PetscCall(WriteSummary(R, "diverged")); /* the NaN stop; the checkpoint stays */
  PetscCall(CleanUp(R));
  PetscFunctionReturn(ierr);
}
