/* The run loop and its stop tests. A flow is steady when its energy change per unit time, its
 * residual relative to the first and its constraint errors are all small and (-etol) the energy
 * still to come from the residual's rate is too; a path when its images' motion replaces the
 * energy change. */
#include "run/run.h"
#include "base/options.h"
#include <math.h>
#include <string.h>

#define USER_CHECK(cond, ...) PetscCheck(cond, comm, PETSC_ERR_USER_INPUT, __VA_ARGS__)

PetscErrorCode RunOptionsFromOptions(MPI_Comm comm, RunOptions *o)
{
  char      outdir[PETSC_MAX_PATH_LEN];
  PetscBool out;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(o, sizeof *o));
  PetscCall(OptGetInt(comm, "-steps", &o->steps, NULL));
  USER_CHECK(o->steps >= 0, "-steps: expected a number of steps >= 0, got %d", (int)o->steps);
  PetscCall(OptGetReal(comm, "-t_end", &o->t_end, &o->has_t_end));
  USER_CHECK(!o->has_t_end || o->t_end > 0, "-t_end: expected a positive time, got %g", (double)o->t_end);
  PetscCall(OptGetReal(comm, "-tol", &o->tol, NULL));
  USER_CHECK(o->tol >= 0, "-tol: expected a tolerance >= 0, got %g", (double)o->tol);
  PetscCall(OptGetReal(comm, "-ctol", &o->ctol, NULL));
  USER_CHECK(o->ctol > 0, "-ctol: expected a positive tolerance, got %g", (double)o->ctol);
  PetscCall(OptGetReal(comm, "-rtol", &o->rtol, NULL));
  USER_CHECK(o->rtol > 0, "-rtol: expected a positive tolerance, got %g", (double)o->rtol);
  PetscCall(OptGetReal(comm, "-etol", &o->etol, NULL));
  USER_CHECK(o->etol >= 0, "-etol: expected a tolerance >= 0 (0: off), got %g", (double)o->etol);
  PetscCall(OptGetInt(comm, "-every", &o->every, NULL));
  USER_CHECK(o->every >= 0, "-every: expected a snapshot interval >= 0, got %d", (int)o->every);
  PetscCall(OptGetInt(comm, "-checkpoint_every", &o->ckpt_every, NULL));
  USER_CHECK(o->ckpt_every >= 1, "-checkpoint_every: expected an interval >= 1, got %d", (int)o->ckpt_every);
  PetscCall(OptGetReal(comm, "-progress", &o->progress, NULL));
  PetscCall(OptGetString(comm, "-restart", o->dir, sizeof o->dir, &o->restart));
  PetscCall(OptGetString(comm, "-out", outdir, sizeof outdir, &out));
  if (out) PetscCall(PetscStrncpy(o->dir, outdir, sizeof o->dir));
  USER_CHECK(!(out && o->restart), "-out: give either -out DIR (a new run) or -restart DIR (continue one), not both");
  USER_CHECK(o->dir[0], "-out: expected the output folder of the run (-out DIR)");
  PetscFunctionReturn(PETSC_SUCCESS);
}

void RunInit(Run *run, MPI_Comm comm, const RunOptions *o, PetscReal dt, PetscBool time_history)
{
  run->comm = comm, run->o = *o, run->dt = dt, run->time_history = time_history;
  memset(&run->rs, 0, sizeof run->rs);
  EnergyHistoryInit(&run->hist);
  ResidualHistoryInit(&run->rhist);
}

void RunStateAttrs(Run *run, StateAttrs *t)
{
  RunState *rs = &run->rs;
  StateAttrsInt(t, "step", &rs->step);
  StateAttrsReal(t, "t", &rs->t);
  StateAttrsReal(t, "Eprev", &rs->Eprev);
  StateAttrsReal(t, "wall_s", &rs->wall);
  StateAttrsInt(t, "increases", &rs->increases);
  StateAttrsInt(t, "its_total", &rs->its_total);
  StateAttrsReal(t, "res0", &rs->res0);
  StateAttrsInt(t, "projection_misses", &rs->misses);
  StateAttrsBool(t, "converged", &rs->converged);
  StateAttrsReal(t, "converged_tol", &rs->tols[0]);
  StateAttrsReal(t, "converged_rtol", &rs->tols[1]);
  StateAttrsReal(t, "converged_ctol", &rs->tols[2]);
  StateAttrsReal(t, "converged_etol", &rs->tols[3]);
}

PetscErrorCode RunReportConverged(const Run *run, const char *name)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFPrintf(run->comm, stderr, "%s: the run in %s converged at step %d under these tolerances already: nothing to do (a smaller -tol, -rtol or -ctol goes on)\n", name, run->o.dir, (int)run->rs.step));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscBool RunAlreadyConverged(const Run *run)
{
  const RunOptions *o  = &run->o;
  const PetscReal  *tl = run->rs.tols;
  /* -etol 0 is off: the loosest */
  PetscReal etol = o->etol > 0 ? o->etol : PETSC_MAX_REAL, etol_then = tl[3] > 0 ? tl[3] : PETSC_MAX_REAL;
  return (PetscBool)(o->restart && run->rs.converged && o->tol >= tl[0] && o->rtol >= tl[1] && o->ctol >= tl[2] && etol >= etol_then);
}

void RunResume(Run *run)
{
  run->rs.wall_before = run->rs.wall;
}

/* The histories' layout in the packed vector: E, res, dEmax, then their counters. */
#define PACKED_LEN (ENERGY_HISTORY + 2 * RESIDUAL_HISTORY + 7)

PetscErrorCode RunHistoryPack(Run *run, Vec *v)
{
  PetscMPIInt  rank;
  PetscScalar *a;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(run->comm, &rank));
  if (!run->packed) PetscCall(VecCreateMPI(run->comm, rank ? 0 : PACKED_LEN, PACKED_LEN, &run->packed));
  PetscCall(VecGetArray(run->packed, &a));
  if (!rank) {
    const EnergyHistory *e = &run->hist;
    const ResidualHistory *r = &run->rhist;
    for (PetscInt i = 0; i < ENERGY_HISTORY; i++) a[i] = e->E[i];
    for (PetscInt i = 0; i < RESIDUAL_HISTORY; i++) a[ENERGY_HISTORY + i] = r->res[i], a[ENERGY_HISTORY + RESIDUAL_HISTORY + i] = r->dEmax[i];
    PetscScalar *c = a + ENERGY_HISTORY + 2 * RESIDUAL_HISTORY;
    c[0] = e->n, c[1] = e->stride, c[2] = e->seen, c[3] = r->n, c[4] = r->stride, c[5] = r->seen, c[6] = r->pending;
  }
  PetscCall(VecRestoreArray(run->packed, &a));
  *v = run->packed;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode RunHistoryUnpack(Run *run)
{
  PetscMPIInt        rank;
  const PetscScalar *a;
  PetscReal         *buf;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(run->comm, &rank));
  PetscCall(PetscMalloc1(PACKED_LEN, &buf));
  PetscCall(VecGetArrayRead(run->packed, &a));
  if (!rank)
    for (PetscInt i = 0; i < PACKED_LEN; i++) buf[i] = a[i];
  PetscCall(VecRestoreArrayRead(run->packed, &a));
  PetscCallMPI(MPI_Bcast(buf, PACKED_LEN, MPIU_REAL, 0, run->comm));
  EnergyHistory   *e = &run->hist;
  ResidualHistory *r = &run->rhist;
  for (PetscInt i = 0; i < ENERGY_HISTORY; i++) e->E[i] = buf[i];
  for (PetscInt i = 0; i < RESIDUAL_HISTORY; i++) r->res[i] = buf[ENERGY_HISTORY + i], r->dEmax[i] = buf[ENERGY_HISTORY + RESIDUAL_HISTORY + i];
  const PetscReal *c = buf + ENERGY_HISTORY + 2 * RESIDUAL_HISTORY;
  e->n = (PetscInt)c[0], e->stride = (PetscInt)c[1], e->seen = (PetscInt)c[2];
  r->n = (PetscInt)c[3], r->stride = (PetscInt)c[4], r->seen = (PetscInt)c[5], r->pending = c[6];
  PetscCall(PetscFree(buf));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode RunDestroy(Run *run)
{
  PetscFunctionBeginUser;
  PetscCall(VecDestroy(&run->packed));
  PetscFunctionReturn(PETSC_SUCCESS);
}

double RunWall(const Run *run)
{
  return run->rs.wall_before + (run->rs.t0 > 0 ? MPI_Wtime() - run->rs.t0 : 0);
}

static PetscBool Finite(PetscReal x)
{
  return (PetscBool)(isfinite((double)x) != 0);
}

/* The progress line. What is left is estimated from the rates since the last line of what the
 * stop test reads, the residual towards -rtol of its first and a path's motion towards -tol,
 * each at its own geometric rate (the slower binds), not from the step cap, which a converging
 * run never reaches; none while one of them does not fall. */
typedef struct {
  double    last;      /* when the last line was printed */
  PetscInt  step;      /* and at which step, */
  PetscReal value[2];  /* with which residual and motion */
} ProgressState;

/* Steps for value to fall from now to goal at its rate since then over steps (0: there already;
 * -1: not falling). */
static double StepsTo(PetscReal then, PetscReal now, PetscReal goal, PetscInt steps)
{
  if (now <= goal) return 0;
  if (steps <= 0 || !(then > now) || now <= 0) return -1;
  return log((double)(goal / now)) / (log((double)(now / then)) / (double)steps);
}

static PetscErrorCode Progress(Run *run, const RunProblem *p, ProgressState *ps, PetscInt first, PetscInt target, const RunStep *st)
{
  double    now = MPI_Wtime();
  char      mid[512] = "", left[96] = "";
  PetscReal value[2] = {st->residual, p->path ? st->motion : 0}, goal[2] = {run->o.rtol * run->rs.res0, run->o.tol};

  PetscFunctionBeginUser;
  if (run->o.progress <= 0 || now - ps->last < run->o.progress) PetscFunctionReturn(PETSC_SUCCESS);
  double rate = (run->rs.step - first) / (now - run->rs.t0), more = 0;
  for (int k = 0; k < (p->path ? 2 : 1) && more >= 0; k++) {
    double n = StepsTo(ps->value[k], value[k], goal[k], run->rs.step - ps->step);
    more     = n < 0 ? -1 : PetscMax(more, n);
  }
  if (more > 0 && rate > 0) PetscCall(PetscSNPrintf(left, sizeof left, "  about %.0f s left at the current rates", PetscMin(more, (double)(target - run->rs.step)) / rate));
  else if (more < 0) PetscCall(PetscSNPrintf(left, sizeof left, "  not yet falling steadily: no estimate of what is left"));
  ps->last = now, ps->step = run->rs.step, ps->value[0] = value[0], ps->value[1] = value[1];
  PetscCall(p->progress(p->ctx, run, mid, sizeof mid));
  PetscCall(PetscFPrintf(run->comm, stderr, "%s: step %d/%d  t %.4g  %s  %.3g steps/s%s\n", p->name, (int)run->rs.step, (int)target, (double)run->rs.t, mid, rate, left));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The local test passes a slow mode long before its end (a torus: E_G 6 % off): the run goes on
 * while the energy still to come, from the residual's rate, exceeds etol, or cannot be told yet. */
static PetscBool SlowModeLeft(const Run *run, PetscReal E)
{
  PetscReal est;

  return (PetscBool)(!ResidualToGo(&run->rhist, E, &est) || est > run->o.etol);
}

/* The energy-rise count and the steady test of a step just taken. */
static PetscErrorCode Judge(Run *run, const RunProblem *p, const RunStep *st, PetscBool *converged)
{
  RunState *rs = &run->rs;
  PetscReal dE = st->E - rs->Eprev;

  PetscFunctionBeginUser;
  if (run->time_history && !p->path) EnergyHistoryAdd(&run->hist, st->E);
  if (!p->path) ResidualHistoryAdd(&run->rhist, st->residual, rs->step > 0 ? dE : 0);
  if (rs->step > 0 && dE > 1e-13 * PetscAbsReal(st->E) && !p->path) {
    if (!rs->increases) PetscCall(PetscFPrintf(run->comm, stderr, "%s: warning: E_aug rose by %.3e at step %d (counted in summary.json as energy_increases)\n", p->name, (double)dE, (int)rs->step));
    rs->increases++;
  }
  if (st->miss > 0) {
    if (!rs->misses) PetscCall(PetscFPrintf(run->comm, stderr, "%s: warning: step %d: the constraint projection could not reach the targets in one step (constraint error %.2e left; counted in summary.json as projection_misses)\n", p->name, (int)rs->step, (double)st->miss));
    rs->misses++;
  }
  if (rs->step == 0) rs->res0 = st->residual;
  if (p->path) *converged = (PetscBool)(rs->step > 0 && st->motion < run->o.tol && st->residual <= run->o.rtol * rs->res0 && st->constraints_met);
  else {
    *converged = (PetscBool)(rs->step > 0 && PetscAbsReal(dE) < run->o.tol * run->dt * PetscAbsReal(st->E) && st->residual <= run->o.rtol * rs->res0 && st->constraints_met);
    if (*converged && run->o.etol > 0) *converged = (PetscBool)!SlowModeLeft(run, st->E);
  }
  rs->Eprev = st->E;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode RunLoop(Run *run, const RunProblem *p, const char **status)
{
  RunState *rs     = &run->rs;
  PetscInt      first = rs->step, target = run->o.steps;
  ProgressState ps    = {MPI_Wtime(), rs->step, {0, 0}};

  PetscFunctionBeginUser;
  if (run->o.has_t_end) target = (PetscInt)ceil((double)(run->o.t_end / run->dt) - 1e-9);
  *status       = "steps";
  rs->converged = PETSC_FALSE; /* it goes on: steady again only by this run's tests */
  while (rs->step < target) {
    RunStep   st = {0, 0, PETSC_FALSE, 0, 0, 0};
    PetscBool converged = PETSC_FALSE;
    PetscCall(p->advance(p->ctx, run, &st));
    rs->its_total += st.its;
    PetscCall(p->log(p->ctx, run, &st));
    PetscCheck(Finite(st.E) && Finite(st.residual), run->comm, PETSC_ERR_NOT_CONVERGED, "step %d: the field became NaN or Inf (dt = %.6g too large for this scene? try a smaller -dt or a larger -beta); the last good state is %s/checkpoint.h5", (int)rs->step, (double)run->dt, run->o.dir);
    PetscCall(Judge(run, p, &st, &converged));
    rs->step++;
    rs->t = rs->step * run->dt;
    if (run->o.every && rs->step % run->o.every == 0) {
      char stem[32];
      PetscCall(PetscSNPrintf(stem, sizeof stem, "snap_%06d", (int)rs->step));
      PetscCall(p->snapshot(p->ctx, run, stem));
    }
    if (rs->step % run->o.ckpt_every == 0) {
      rs->wall = RunWall(run);
      PetscCall(p->checkpoint(p->ctx, run));
    }
    PetscCall(Progress(run, p, &ps, first, target, &st));
    if (converged) {
      *status       = "converged";
      rs->converged = PETSC_TRUE;
      rs->tols[0] = run->o.tol, rs->tols[1] = run->o.rtol, rs->tols[2] = run->o.ctol, rs->tols[3] = run->o.etol;
      break;
    }
  }
  if (*status[0] == 's' && run->o.has_t_end) *status = "t_end";
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscBool RunEnergyToGo(const Run *run, PetscReal *togo, PetscReal *tau)
{
  *togo = *tau = 0;
  if (!run->time_history) return PETSC_FALSE;
  return EnergyToGo(&run->hist, run->dt, togo, tau);
}

PetscErrorCode RunReportEnergyToGo(Run *run, const char *name, const char *status)
{
  PetscReal togo, tau;

  PetscFunctionBeginUser;
  if (!RunEnergyToGo(run, &togo, &tau) || togo < 1e-6) PetscFunctionReturn(PETSC_SUCCESS);
  if (!strcmp(status, "converged"))
    PetscCall(PetscFPrintf(run->comm, stderr, "%s: warning: steady by -tol and -rtol, but E_aug still falls: about %.1e of it to go over a time scale of %.3g (summary.json E_to_go); a smaller -rtol goes on\n", name, (double)togo, (double)tau));
  else PetscCall(PetscFPrintf(run->comm, stderr, "%s: E_aug still falls: about %.1e of it to go over a time scale of %.3g (summary.json E_to_go)\n", name, (double)togo, (double)tau));
  PetscFunctionReturn(PETSC_SUCCESS);
}
