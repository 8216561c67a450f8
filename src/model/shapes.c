/* Shapes of the initial field. An axisymmetric point (r, z) is treated as the 3D point
 * (r, z - c_z) about the z axis, so one set of distance formulas serves both geometries. */
#include "model/shapes.h"
#include "model/noise.h"
#include "model/walls.h"
#include <stdio.h>

/* The radius at axial position t: a modulation seeds pearling (the distance is then the radial
 * one, exact only without modulation; a seed needs no more). */
static PetscReal Radius(const Shape *s, PetscReal t)
{
  if (s->modulation[0] == 0) return s->radius[0];
  return s->radius[0] * (1 + s->modulation[0] * PetscCosReal(2 * PETSC_PI * t / s->modulation[1]));
}

PetscReal ShapeDistance(const Shape *s, PetscBool axisymmetric, const PetscReal x[3])
{
  PetscReal p[3], pp = 0, t, rho;
  PetscInt  a = s->axis;

  for (int d = 0; d < 3; d++) p[d] = x[d] - s->center[d];
  if (axisymmetric) p[0] = x[0], p[2] = 0; /* r >= 0 is the distance from the axis */
  for (int d = 0; d < 3; d++) pp += p[d] * p[d];
  t   = p[a];
  rho = PetscSqrtReal(PetscMax(pp - t * t, 0));
  switch (s->type) {
  case SHAPE_SPHERE:
    return s->radius[0] - PetscSqrtReal(pp);
  case SHAPE_TORUS:
    return s->radius[1] - PetscSqrtReal((rho - s->radius[0]) * (rho - s->radius[0]) + t * t);
  case SHAPE_CYLINDER:
    return Radius(s, t) - rho;
  case SHAPE_PLANE: /* the half-space below: a flat membrane that meets the side walls square */
    return -t;
  case SHAPE_CAPSULE: {
    PetscReal dz = PetscMax(PetscAbsReal(t) - 0.5 * s->length, 0);
    return Radius(s, PetscMax(PetscMin(t, 0.5 * s->length), -0.5 * s->length)) - PetscSqrtReal(rho * rho + dz * dz);
  }
  }
  return 0;
}

/* How far shape s stays from the wall of direction d (its upper one if hi): minus its largest
 * signed distance over the face's cell-centre points (<= 0: it reaches the wall). */
static PetscReal WallGap(const Scene *sc, const Shape *s, int d, PetscBool hi)
{
  PetscInt  dim = sc->dim, a = (d + 1) % dim, b = (d + 2) % dim, na = sc->cells[a], nb = dim == 3 ? sc->cells[b] : 1;
  PetscReal best = -PETSC_MAX_REAL;

  for (PetscInt j = 0; j < nb; j++)
    for (PetscInt i = 0; i < na; i++) {
      PetscReal x[3] = {0, 0, 0};
      x[d] = hi ? sc->domain[d] : 0;
      x[a] = (i + 0.5) * sc->domain[a] / na;
      if (dim == 3) x[b] = (j + 0.5) * sc->domain[b] / nb;
      best = PetscMax(best, ShapeDistance(s, (PetscBool)(sc->geometry == GEOM_AXISYMMETRIC), x));
    }
  return -best;
}

#define WALL_GAP_WARN 3.0 /* eps: closer, a shape's tail meets its mirror image's */

/* A shape near a wall (not a symmetry plane, not the axis) without reaching it: the Neumann wall
 * mirrors the field, so the shape meets its mirror image across twice the gap (measured: a sphere
 * 2 eps from the wall fused with its image in a k_G = 0 merge, input/fusion_unequal.opts as first
 * written). Warned, since a wall may be meant. */
static PetscErrorCode WarnNearWalls(MPI_Comm comm, const Scene *sc)
{
  const char *axes[2][3] = {{"x", "y", "z"}, {"r", "z", ""}};
  PetscBool   rz = (PetscBool)(sc->geometry == GEOM_AXISYMMETRIC);

  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < sc->nshapes; k++)
    for (int d = 0; d < sc->dim; d++)
      for (int hi = 0; hi < 2; hi++) {
        if ((!hi && (sc->symmetry[d] || (rz && d == 0))) || sc->walls.solid[d][hi]) continue;
        PetscReal gap = WallGap(sc, &sc->shapes[k], d, (PetscBool)hi);
        if (gap > 0 && gap < WALL_GAP_WARN) {
          char msg[512]; /* snprintf: PETSc's printf writes %g of 3 as "3." */
          snprintf(msg, sizeof msg, "warning: -shape%d_center: this %s is %.2g eps from the wall %s = %g, which mirrors the field: it meets its mirror image %.2g eps away and may fuse with it (move it %g eps or more off the wall, or make the plane a symmetry plane with -symmetry)\n", (int)sc->shapes[k].key, ShapeTypeNames[sc->shapes[k].type], (double)gap, axes[rz][d], (double)(hi ? sc->domain[d] : 0), (double)(2 * gap), WALL_GAP_WARN);
          PetscCall(PetscFPrintf(comm, stderr, "%s", msg));
        }
      }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The union of the shapes: the largest signed distance, or with a blend k the smooth maximum
 * max(a, b) + max(k - |a - b|, 0)^2 / (4 k), which fills a neck where two come within k. */
static PetscReal Union(PetscReal a, PetscReal b, PetscReal k)
{
  PetscReal m = PetscMax(a, b), t = PetscMax(k - PetscAbsReal(a - b), 0);
  return k > 0 ? m + t * t / (4 * k) : m;
}

static PetscReal UnionDistance(const Scene *sc, PetscBool axi, const PetscReal x[3])
{
  PetscReal dmax = PETSC_MIN_REAL;
  for (PetscInt s = 0; s < sc->nshapes; s++) {
    PetscReal d = ShapeDistance(&sc->shapes[s], axi, x);
    dmax        = s ? Union(dmax, d, sc->blend) : d;
  }
  return dmax;
}

/* A blend fills a neck no single shape covers, so the neck is checked against the walls' gaps
 * apart from the shapes (each shape's own check names it first). */
static PetscErrorCode CheckBlendOffWalls(MPI_Comm comm, const Scene *sc, const PetscReal h[3])
{
  PetscMPIInt rank, size;
  int         flag = 0;
  PetscBool   axi  = (PetscBool)(sc->geometry == GEOM_AXISYMMETRIC);

  PetscFunctionBeginUser;
  if (sc->blend <= 0 || !sc->walls.on || sc->nshapes < 2) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  for (PetscInt k = rank; k < sc->cells[sc->dim - 1] && !flag; k += size)
    for (PetscInt j = 0; j < (sc->dim == 3 ? sc->cells[1] : 1); j++)
      for (PetscInt i = 0; i < sc->cells[0]; i++) {
        PetscReal x[3] = {(i + 0.5) * h[0], (j + 0.5) * h[1], (k + 0.5) * h[2]};
        if (sc->dim == 2) x[1] = (k + 0.5) * h[1], x[2] = 0;
        if (UnionDistance(sc, axi, x) > 0 && WallsDistance(sc, x) < sc->walls.gap) flag = 1;
      }
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &flag, 1, MPI_INT, MPI_MAX, comm));
  char gap[32]; /* snprintf: PETSc's printf writes %g of 1 as "1." */
  snprintf(gap, sizeof gap, "%g", (double)sc->walls.gap);
  PetscCheck(!flag, comm, PETSC_ERR_USER_INPUT, "-shapes_blend: the neck it draws between the shapes reaches a wall or its gap (-wall_gap %s eps): lower the blend or move the shapes off the wall", gap);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ShapesCheckInside(MPI_Comm comm, const Scene *sc)
{
  PetscMPIInt rank, size;
  PetscReal   h[3];

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  for (int d = 0; d < 3; d++) h[d] = sc->domain[d] / sc->cells[d];
  for (PetscInt s = 0; s < sc->nshapes; s++) {
    int flag[2] = {0, 0}; /* a cell centre inside the shape; one inside it and a wall's gap */
    /* the ranks share the scan by planes; it stops once both are known */
    for (PetscInt k = rank; k < sc->cells[sc->dim - 1] && !(flag[0] && (flag[1] || !sc->walls.on)); k += size)
      for (PetscInt j = 0; j < (sc->dim == 3 ? sc->cells[1] : 1); j++)
        for (PetscInt i = 0; i < sc->cells[0]; i++) {
          PetscReal x[3] = {(i + 0.5) * h[0], (j + 0.5) * h[1], (k + 0.5) * h[2]};
          if (sc->dim == 2) x[1] = (k + 0.5) * h[1], x[2] = 0; /* planes of constant z */
          if (ShapeDistance(&sc->shapes[s], (PetscBool)(sc->geometry == GEOM_AXISYMMETRIC), x) <= 0) continue;
          flag[0] = 1;
          if (sc->walls.on && WallsDistance(sc, x) < sc->walls.gap) flag[1] = 1;
        }
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, flag, 2, MPI_INT, MPI_MAX, comm));
    PetscCheck(flag[0], comm, PETSC_ERR_USER_INPUT, "-shape%" PetscInt_FMT "_type: this %s has no cell centre inside the domain (check its centre and radius)", sc->shapes[s].key, ShapeTypeNames[sc->shapes[s].type]);
    char gap[32]; /* snprintf: PETSc's printf writes %g of 1 as "1." */
    snprintf(gap, sizeof gap, "%g", (double)sc->walls.gap);
    PetscCheck(!flag[1], comm, PETSC_ERR_USER_INPUT, "-shape%" PetscInt_FMT "_center: this %s starts inside a wall or within its gap (-wall_gap %s eps): move it off the wall", sc->shapes[s].key, ShapeTypeNames[sc->shapes[s].type], gap);
  }
  PetscCall(CheckBlendOffWalls(comm, sc, h));
  PetscCall(WarnNearWalls(comm, sc));
  PetscFunctionReturn(PETSC_SUCCESS);
}


PetscErrorCode ShapesFillField(const Scene *sc, Grid *g, Vec phi)
{
  PetscScalar *f;
  PetscBool    axi = g->axisymmetric;

  PetscFunctionBeginUser;
  PetscCall(VecGetArray(phi, &f));
  for (PetscInt k = 0; k < g->xm[2]; k++)
    for (PetscInt j = 0; j < g->xm[1]; j++)
      for (PetscInt i = 0; i < g->xm[0]; i++) {
        PetscReal x[3] = {g->x[0][i], g->x[1][j], g->dim == 3 ? g->x[2][k] : 0};
        f[i + g->xm[0] * (j + g->xm[1] * k)] = PetscTanhReal(UnionDistance(sc, axi, x) / PETSC_SQRT2);
      }
  PetscCall(VecRestoreArray(phi, &f));
  PetscCall(NoiseAdd(sc, g, phi));
  PetscFunctionReturn(PETSC_SUCCESS);
}
