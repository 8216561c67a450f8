/* Solid walls and substrates: the distance to them, and the wall energy every model term sees.
 * E_W = int K h(d) ((1 + phi)/2)^2 - W g(d) c_A (1 - phi^2)^2: h keeps the inside phase out of a
 * gap next to the wall, g is an adhesive well of width -adhesion_range just beyond it, d the
 * distance to the nearest wall; g is scaled so that a flat membrane bound in it gains W per area. */
#pragma once
#include "model/scene.h"
#include "base/grid.h"

/* The gap's edge: h is a tanh step of this half-width (eps). */
#define WALL_EDGE 0.5
/* The well's centre lies this far beyond the gap (eps). The exclusion's cost per bound area is
 * fixed in eps (the bound profile's tail, ((1 + phi)/2)^2 ~ exp(-2 sqrt(2) d)) while W at a fixed
 * reduced adhesion falls like 1/R^2: at 3 eps it took 19 % of W A_contact at R = 80 and pushed
 * the membrane out of the well; at 5, 0.6 % (tools/report/2026-12-24-walls.md). */
#define WALL_OFFSET 5.0
/* c_A (1 - phi^2)^2 integrates to 1 across a flat tanh profile: its area density. */
#define WALL_AREA_C (3 / (4 * PETSC_SQRT2))

/* Read -wall, -substrate<N>_*, -adhesion*, -wall_gap, -wall_stiffness into s->walls and check
 * them against the scene's geometry, grid and symmetry planes (after its grid and shapes). */
PetscErrorCode WallsFromOptions(MPI_Comm comm, Scene *s);
/* The distance from x (r-z: (r, z, 0)) to the nearest solid face or substrate, negative inside a
 * substrate; PETSC_MAX_REAL without walls. */
PetscReal WallsDistance(const Scene *s, const PetscReal x[3]);

/* The wall's profiles on a grid, made once per model; h = NULL when the scene has no walls. */
typedef struct {
  Vec       h, g; /* exclusion and adhesive well at each cell */
  PetscReal W, K;
} WallField;

PetscErrorCode WallFieldCreate(const Scene *s, Grid *grid, WallField *wf);
PetscErrorCode WallFieldDestroy(WallField *wf);

/* Pointwise at a cell with profiles h, g: the energy density, and the contact area density. */
static inline PetscReal WallEnergyDensity(const WallField *wf, PetscReal h, PetscReal g, PetscReal p, PetscReal *area)
{
  PetscReal b = 1 - p * p, q = 1 + p;
  *area = g * WALL_AREA_C * b * b;
  return 0.25 * wf->K * h * q * q - wf->W * *area;
}
/* d/dphi of the density, and its second derivative (Newton's and the index's operator). */
static inline PetscReal WallGradient(const WallField *wf, PetscReal h, PetscReal g, PetscReal p)
{
  return 0.5 * wf->K * h * (1 + p) + 4 * wf->W * g * WALL_AREA_C * p * (1 - p * p);
}
static inline PetscReal WallCurvature(const WallField *wf, PetscReal h, PetscReal g, PetscReal p)
{
  return 0.5 * wf->K * h + 4 * wf->W * g * WALL_AREA_C * (1 - 3 * p * p);
}
