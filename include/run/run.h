/* One run loop for every driver: steps until a step limit, an end time or the steady state, with
 * the NaN stop, the count of energy rises, snapshots, atomic checkpoints, progress lines and the
 * estimate of the energy still to come. A driver supplies its problem as a RunProblem: how to
 * take one step, log it, write a snapshot and a checkpoint. */
#pragma once
#include "run/output.h"
#include "run/energy_to_go.h"

/* Run control, read from -steps, -t_end, -tol, -rtol, -ctol, -etol, -every, -checkpoint_every,
 * -progress, -out and -restart. */
typedef struct {
  PetscInt  steps, every, ckpt_every;
  PetscReal t_end, tol, rtol, ctol, etol, progress;
  PetscBool has_t_end;
  char      dir[PETSC_MAX_PATH_LEN];
  PetscBool restart;
} RunOptions;

/* What a run carries from step to step, and what a checkpoint restores (RunStateAttrs). */
typedef struct {
  PetscInt  step, increases, its_total;
  PetscInt  misses; /* steps whose constraint projection could not reach the targets */
  PetscReal t, Eprev, res0;
  PetscReal wall;        /* wall seconds of the whole run, as of the last checkpoint written or read */
  PetscBool converged;   /* the run stopped steady, under the tolerances tols (-tol, -rtol, -ctol, -etol) */
  PetscReal tols[4];
  double    wall_before; /* wall seconds before this process took over */
  double    t0;          /* when this process took over (0: not yet) */
} RunState;

/* The figures of one step that the stop tests read. */
typedef struct {
  PetscReal E;               /* what a gradient flow must not raise (E_aug) */
  PetscReal residual;        /* volume-weighted L2 norm of the residual */
  PetscBool constraints_met; /* within -ctol */
  PetscInt  its;             /* linear-solver work of the step */
  PetscReal miss;            /* the constraint error a projection could not remove (0: none) */
  PetscReal motion;          /* a path's largest image displacement per unit time over its length */
} RunStep;

typedef struct Run Run;

typedef struct {
  const char *name; /* the command, for messages */
  void       *ctx;
  PetscErrorCode (*advance)(void *ctx, Run *run, RunStep *st);
  PetscErrorCode (*log)(void *ctx, Run *run, const RunStep *st);
  PetscErrorCode (*snapshot)(void *ctx, Run *run, const char *stem);
  PetscErrorCode (*checkpoint)(void *ctx, Run *run);
  /* the problem's part of the progress line (energies, residual) */
  PetscErrorCode (*progress)(void *ctx, Run *run, char *buf, size_t len);
  /* a path of images (the string method), not one gradient flow: E (the highest image) may rise,
   * and the steady test reads the images' motion against -tol instead of E's change, with no
   * energy-to-come test (a path whose images still slide is not steady, whatever its energy) */
  PetscBool path;
} RunProblem;

struct Run {
  MPI_Comm      comm;
  RunOptions    o;
  RunState      rs;
  Output        out;
  PetscReal     dt;           /* time per step */
  PetscBool     time_history; /* the steps follow a time history (not Anderson's iterates) */
  EnergyHistory   hist;       /* the histories the steady test and E_to_go read: checkpointed */
  ResidualHistory rhist;      /* (RunHistoryPack), so a restart continues the run exactly */
  Vec             packed;     /* the histories as a vector on rank 0, for the checkpoint file */
};

PetscErrorCode RunOptionsFromOptions(MPI_Comm comm, RunOptions *o);
/* A new run (state zero) or a restarted one (state from its checkpoint, by the caller). */
void RunInit(Run *run, MPI_Comm comm, const RunOptions *o, PetscReal dt, PetscBool time_history);
/* The run state's checkpoint attributes, added to t (the same table writes and reads them). */
void RunStateAttrs(Run *run, StateAttrs *t);
/* After a checkpoint was read into the state: the clock goes on from its wall time. */
void RunResume(Run *run);
/* The histories as a vector on comm (all of it on rank 0: they are the same on every rank), to
 * write as one more dataset of a checkpoint; RunHistoryUnpack restores them from it after a
 * read. The vector is the run's own (destroyed by RunDestroy). */
PetscErrorCode RunHistoryPack(Run *run, Vec *v);
PetscErrorCode RunHistoryUnpack(Run *run);
PetscErrorCode RunDestroy(Run *run);
double RunWall(const Run *run);
/* A restarted run that converged under tolerances no looser than this one's: nothing to do. */
PetscBool RunAlreadyConverged(const Run *run);
/* Its one line on stderr. */
PetscErrorCode RunReportConverged(const Run *run, const char *name);
/* Steps until the step limit, the end time or the steady state; *status is steps, t_end or
 * converged. A NaN or Inf is a PETSC_ERR_NOT_CONVERGED error naming the step. */
PetscErrorCode RunLoop(Run *run, const RunProblem *p, const char **status);
/* Aitken's estimate of the decrease still to come, relative to |E|, and its time scale;
 * PETSC_FALSE when there is none (no time history, or no geometric decay yet). */
PetscBool RunEnergyToGo(const Run *run, PetscReal *togo, PetscReal *tau);
/* A warning on stderr when more than 1e-6 of E is still to come. */
PetscErrorCode RunReportEnergyToGo(Run *run, const char *name, const char *status);
