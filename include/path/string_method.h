/* The simplified string method (E, Ren, Vanden-Eijnden 2007) over any images and any step: one
 * step of every image (normal to the path, climbing, or free at an end), the images shared
 * between the rank groups that own them, re-placement at equal arc length, and the figures the
 * stop test reads (largest residual, largest displacement). No phase field here: the driver
 * supplies the step, the tests a 2D potential. */
#pragma once
#include "path/path_geometry.h"

/* How an image is stepped in one iteration. */
typedef enum {
  STRING_FREE,    /* an end relaxing to its minimum: the whole gradient */
  STRING_NORMAL,  /* an interior image: the gradient's part normal to the path */
  STRING_CLIMB,   /* the climbing image: the gradient reflected along the path */
  STRING_MEASURE, /* a pinned end: no step, its energy and residual only */
} StringMode;

/* Where an interior image's tangent comes from: both from the string as it was before the
 * iteration's steps.
 *   CENTRAL: phi_{i+1} - phi_{i-1} (PathTangent), second order.
 *   SPLINE:  the not-a-knot cubic spline through all the images (PathSplineTangent), fourth
 *            order: n vector updates per image (the spline's slope weights formed once per
 *            iteration), as the cubic re-placement. Its fixed point is the same minimum energy path,
 *            discretized closer; alone it is the less stable of the two, with upwind steps
 *            both run to the explicit limit (tools/report/2026-12-16-string-geometry.md). */
typedef enum { STRING_TANGENT_CENTRAL, STRING_TANGENT_SPLINE } StringTangent;
extern const char *const StringTangentNames[];

/* Step image i in place (tau: its unit tangent, NULL for STRING_FREE and STRING_MEASURE) and
 * return the energy of the state it started from and the norm of the residual it stepped with
 * (normal for STRING_NORMAL, whole otherwise). Collective on the images' communicator. */
typedef PetscErrorCode (*StringStepFn)(void *ctx, PetscInt i, StringMode mode, Vec tau, PetscReal *E, PetscReal *res);

typedef struct {
  PetscInt     n;   /* images */
  Vec         *phi; /* all n images, held by every group: the owner's copy is sent after each step */
  Metric       pm;
  PathInterp   interp;
  PetscBool    fix_ends;
  PetscReal    dt; /* time per iteration */
  /* Both zero (central tangent, own steps: the behaviour before them) unless set after
   * StringMethodCreate; the recommended setting is upwind on.
   * upwind: each interior image's step d_i is corrected for the step its uphill neighbour u takes
   * in the same iteration. The normal step reads its tangent from the neighbours as they were, so
   * a sideways move e of a neighbour tilts it by about e / 2 ds, and the projection of the
   * tangential gradient g_t along the tilted tangent moves image i by mu g_t e / 2 ds (mu: the
   * step's mobility, dt for an explicit step): the string's shape is carried along it, downhill,
   * by a central difference, which has no damping. Past dt ~ 2 k ds^2 / g_t^2 (k: the curvature
   * across the path) the string wrinkles, and a linearized (implicit) step does not help, since
   * the carrying stays explicit. The correction makes it implicit and upwind:
   *   D_i = (d_i + sigma_i D_u) / (1 + sigma_i),  sigma_i = mu_i |dE/ds| / ds,
   * swept from the highest image down so that D_u is final when read, with mu_i measured from the
   * step itself (its displacement normal to the tangent over its residual) and dE/ds from the
   * images' energies, so that any step and preconditioner are covered. It vanishes with the
   * steps (D = 0 iff every d_i = 0), so the fixed point is unchanged: the zero of the normal
   * residual along the tangent above, not the K path of a preconditioned step. Measured on
   * Mueller-Brown: tools/report/2026-12-16-string-geometry.md. Costs n - 2
   * vector copies per iteration (every group keeps the string before the steps in work), two
   * inner products per image and three vector updates per corrected image. */
  StringTangent tangent;
  PetscBool     upwind;
  StringStepFn step;
  void        *ctx;
  /* images over ranks: the group of ranks that shares one grid owns images lo .. hi-1; cross
   * joins the ranks that hold the same cells in every group (its rank is the group's index) */
  MPI_Comm    cross;
  PetscMPIInt group, ngroups;
  PetscInt    lo, hi;
  /* the climbing image: none (-1) until StringStartClimbing */
  PetscInt climber;
  /* what the last iteration measured, for every image (the same on every rank) */
  PetscReal *E, *res, *disp, *s;  /* energy before the step, residual, displacement, arc length */
  PetscReal  res_max;             /* largest residual over the images stepped */
  PetscReal  motion;              /* largest displacement per unit time over the path's length */
  PetscReal  length;              /* the path's arc length after the iteration */
  PetscReal  E_saddle, a_saddle;  /* the spline's maximum of E against alpha = s / length */
  PetscInt   highest;             /* the highest image */
  PetscBool  measured;            /* the figures above are this process's (not before the first
                                     iteration after a restart) */
  PetscBool  ends_measured;       /* pinned ends: measured once */
  Vec       *old, *work, tau, hold; /* old: this group's images before the step; hold: scratch */
  Vec       *pre;                   /* n handles: the string before the steps, as Tangent reads it */
} StringMethod;

/* Image i's group: blocks of consecutive images, as even as they go. */
PetscMPIInt StringOwner(PetscInt n, PetscMPIInt ngroups, PetscInt i);
/* phi: n vectors laid out as pm says (the string keeps the array, not the vectors); cross, group
 * and ngroups as above (MPI_COMM_SELF, 0, 1 on one group). */
PetscErrorCode StringMethodCreate(PetscInt n, Vec *phi, const Metric *pm, PathInterp interp, PetscBool fix_ends, PetscReal dt, StringStepFn step, void *ctx, MPI_Comm cross, PetscMPIInt group, PetscMPIInt ngroups, StringMethod *sm);
PetscErrorCode StringMethodDestroy(StringMethod *sm);
/* One iteration: every image of this group stepped, the images shared, re-placed at equal arc
 * length (on either side of the climbing image separately, which stays where its step took it),
 * and the figures above measured. */
PetscErrorCode StringIterate(StringMethod *sm);
/* The highest interior image becomes the climbing image (the highest of the last iteration). */
PetscErrorCode StringStartClimbing(StringMethod *sm);
/* Send every image from its owner to every group (after a step, or a restart that read them). */
PetscErrorCode StringShare(StringMethod *sm);
/* Sum over the groups of n * k numbers each owner filled for its images (zeros elsewhere): what
 * each image's owner knows, on every rank. */
PetscErrorCode StringGather(StringMethod *sm, PetscInt k, PetscReal *x);
