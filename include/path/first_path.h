/* What a string run is asked for (-images, -reparam, -string_ends, -climb, -climb_rtol,
 * -init_path, -init_merge_steps, -init_merge_rtol, -kappa_kT, -eps_nm) and where its first path
 * comes from: field files written by vesicle (a relax run's snapshots, picked at equal arc
 * length), or, built in, the k_G = 0 merge of the scene's shapes (two spheres grow a neck into
 * a dumbbell), which needs no earlier run. */
#pragma once
#include "analysis/protein_force.h"
#include "step/step.h"
#include "path/path_geometry.h"

#define STRING_MAX_APART 64

/* The end images: relaxed alone to their minima first and then pinned (the same ends as the
 * paper's free ones, at one image's cost instead of the string's), relaxed within the string (the
 * paper's), or pinned as given. */
typedef enum { STRING_ENDS_RELAX, STRING_ENDS_FREE, STRING_ENDS_FIXED } StringEnds;
extern const char *const StringEndsNames[];

typedef struct {
  PetscInt   images;
  PathInterp interp;
  StringEnds ends;
  PetscBool  fix_ends; /* the string method pins them: relaxed first or fixed */
  PetscBool  climb;
  PetscBool  upwind;     /* the string method's upwind correction of the steps */
  PetscInt   tangent;    /* StringTangent */
  PetscReal  ends_rtol; /* relax: the ends' residual relative to its first */
  PetscInt   ends_steps;
  PetscBool  ends_newton; /* relax: the ends by Newton-Krylov (relax -step newton's solver) */
  PetscReal  climb_rtol;
  ProteinUnits units;                       /* -kappa_kT, -eps_nm: the barriers in k_BT, the neck in nm */
  PetscInt   merge_steps;                   /* the built-in path's merge: largest number of steps */
  PetscReal  merge_rtol;                    /* and its residual, relative to its peak after the merge */
  PetscReal  progress;                      /* seconds between the merge's progress lines (the caller's -progress; 0: none) */
  PetscInt   napart;                        /* -init_apart: separated pairs before the path, */
  PetscReal  apart[STRING_MAX_APART];        /* moved apart by these distances, largest first */
  PetscInt   nfiles;                        /* -init_path: the files, in path order (0: built in) */
  char     (*files)[PETSC_MAX_PATH_LEN];
} StringOptions;

/* Every key checked, and every -init_path file (a folder: its snap_*.h5 in order, then final.h5)
 * accepted by FieldCheck on the scene's grid, before anything is built. */
PetscErrorCode StringOptionsFromOptions(MPI_Comm comm, const Scene *s, StringOptions *o);
PetscErrorCode StringOptionsDestroy(StringOptions *o);
/* The scene's pair drawn apart by distance (eps) into v: two shapes along the line between their
 * centres, one shape away from the symmetry plane its centre is off. */
PetscErrorCode StringApartState(const Scene *s, PetscReal distance, Grid *g, Vec v);
/* States of a run kept for a path: every stride-th (the first at step 0), the stride doubling
 * whenever cap are held, and the last; or any list of states (n of them, room for cap). */
typedef struct {
  Vec     *v;
  PetscInt n, cap, stride, last;
} StateKeep;
PetscErrorCode StateKeepCreate(Vec like, PetscInt cap, StateKeep *k);
PetscErrorCode StateKeepAdd(StateKeep *k, PetscInt step, Vec phi);
PetscErrorCode StateKeepEnd(StateKeep *k, PetscInt step, Vec phi); /* the last state, if not kept */
PetscErrorCode StateKeepDestroy(StateKeep *k);

/* The first path's states on grid g (every group builds the same), repeats dropped: the
 * separated pairs of -init_apart if any, then the files' fields or the built-in merge's states.
 * comm: every rank, for messages. like: a field of g. */
PetscErrorCode StringFirstStates(MPI_Comm comm, const Scene *s, const StringOptions *o, const StepOptions *so, Grid *g, const Metric *pm, Vec like, StateKeep *first);
/* The n images at equal arc length in pm along: the start's relaxation backwards (its minimum
 * first), the first path's states between its ends, the end's relaxation. A NULL start or end:
 * that end of the first path as it is. Joined so, no image interpolates across the jump from a
 * first path's end to its relaxed minimum (at R* = 12 the end's Newton iterates step 10.9
 * in the path's norm, against 26 between images: an image there would be a blend of two
 * interfaces). */
PetscErrorCode StringJoinPath(const Metric *pm, PathInterp interp, const StateKeep *start, const StateKeep *first, const StateKeep *end, PetscInt n, Vec *phi);
