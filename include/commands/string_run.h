/* The string command's state, shared by its two ways to a path: the string method
 * (command_string.c) and the saddle by continuation with the path traced down from it
 * (command_trace.c); both end in StringFinish's analysis and output. */
#pragma once
#include "model/scene.h"
#include "model/model.h"
#include "step/step.h"
#include "run/run.h"
#include "path/string_method.h"
#include "path/first_path.h"
#include "analysis/path_analysis.h"
#include "analysis/index.h"
#include "path/trace.h"

/* -path: the string method, or the saddle by continuation and the path traced down from it */
typedef enum { STRING_PATH_STRING, STRING_PATH_TRACE } StringPathKind;
extern const char *const StringPathNames[];

#define LADDER_MAX 32

/* -path trace's keys: the ladder of the saddle's continuation and the tracing. */
typedef struct {
  StringPathKind kind;
  char           start[PETSC_MAX_PATH_LEN]; /* -ladder_start: the scene file of the first rung's string */
  char           from[PETSC_MAX_PATH_LEN];  /* -trace_from: a near-saddle field and mode instead of a ladder */
  PetscInt       nladder;                    /* -ladder: the radii of the stages between it and the scene */
  PetscReal      ladder[LADDER_MAX];
  PetscInt       nbox;                       /* -ladder_box: the stages' box in multiples of their radius */
  PetscReal      box[3];
  PetscReal      saddle_dt;                  /* -saddle_dt: a stage's first pseudo-time step */
  PetscInt       saddle_its;                 /* -saddle_its: a stage's iterations at most */
  TraceOptions   to;
  PetscBool      ell_auto;                   /* -trace_ell not given: from the vesicle's size */
} TracePathOptions;

/* The keys of -path (the trace's only with -path trace), checked: the start scene file exists. */
PetscErrorCode TracePathOptionsFromOptions(MPI_Comm comm, const Scene *s, TracePathOptions *o);

/* per-image figures gathered from the images' owners every iteration */
enum { F_E, F_EB, F_EG, F_A, F_V, F_V_RED, F_EGUNIT, F_GAMMA, F_DP, F_F0, F_F1, F_F2, F_X0, F_X1, F_X2, F_STARTED, F_SOLVES, F_MISS, F_COMPONENTS, F_RESFULL, F_NGRAD, NFIG };

typedef struct {
  Scene             s;
  StepOptions       so;
  ConstraintOptions co;
  StringOptions     str;
  MPI_Comm          comm, gcomm, cross; /* all ranks; this rank's group; the same cells across groups */
  PetscMPIInt       group, ngroups;
  Model              m; /* grid, differences, energy model */
  StepContext       ctx;
  Metric        pm;
  PetscInt          n;
  Image            *im;
  Vec              *phi; /* the images' fields, as the string method sees them */
  StringMethod      sm;
  PetscReal        *fig; /* fig[k * n + i]: figure k of image i */
  Run               run;
  PetscInt          climber; /* the string method's state as the checkpoint holds it */
  PetscReal         res_max;
  double            setup_s; /* the first path and the ends' relaxation: before the iterations */
  PathAnalysis      pa;      /* what the final string says: necks, forces, the protein curve */
  PetscInt          index_k;  /* -index: the lowest eigenpairs at the climbing image (0: none) */
  IndexResult       ix;       /* group 0's; index and eigenvalues on every rank */
  PetscBool         done; /* a restart of a run converged already: nothing to do */
  TracePathOptions  tp;
  Vec               mode;     /* -path trace: the saddle's unstable mode (the index's start) */
  double            path_s;   /* -path trace: the saddle's continuation and the tracing */
  PetscReal         E_separated; /* -path trace with -init_apart: the pair drawn apart, relaxed (NaN: none) */
  char              given[16384];
} Str;

/* The final path's figures, its analysis and every output file (mep.csv, string.h5, forces,
 * saddle.h5, summary.json). */
PetscErrorCode StringFinish(Str *st, const char *status);
/* Field v as group root holds it, on every group. */
PetscErrorCode StringShareField(Str *st, Vec v, PetscMPIInt root);
/* -path trace: the saddle by continuation (the ladder), then the path traced down from it into
 * the string's images (command_trace.c). */
PetscErrorCode StringTrace(Str *st);
